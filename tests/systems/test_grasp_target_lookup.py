"""GraspTargetLookup alone: fixed poses on its ports, evaluated outputs."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from drake_grasp.grasping import build_target_catalog
from drake_grasp.objects import make_object
from drake_grasp.policy import LookupConfig
from drake_grasp.systems import GraspTargetLookup

from ..policy.test_target_choice import near_tie


#: Every target of the catalogue, not only the palm's: the tests take each in turn.
EVERY_TARGET = LookupConfig(palm_first=False)


@pytest.fixture(scope="module")
def catalog(tmp_path_factory):
    return build_target_catalog(make_object("box"), cache_dir=tmp_path_factory.mktemp("targets"))


def evaluate(system, context, X_WO, X_WH):
    system.X_WO_input.FixValue(context, X_WO)
    system.X_WH_input.FixValue(context, X_WH)
    system.ExecuteForcedEvents(context)
    return {name: system.GetOutputPort(name).Eval(context) for name in
            ("style", "X_WH_target", "X_WH_pregrasp", "q_target", "q_preshape", "epsilon")}


def pose(xyz, rpy_deg=(0, 0, 0)):
    return RigidTransform(RollPitchYaw(np.radians(rpy_deg)), xyz)


@pytest.mark.parametrize("X_WO", [pose([0.5, 0.0, 0.0]), pose([0.3, -0.2, 0.1], (0, 0, 70)),
                                  pose([-0.1, 0.4, 0.05], (20, -10, 135))])
def test_targets_move_rigidly_with_the_object(catalog, X_WO):
    system = GraspTargetLookup(catalog, EVERY_TARGET)
    context = system.CreateDefaultContext()
    for index, target in enumerate(catalog.targets):
        X_WH = RigidTransform(X_WO.GetAsMatrix4() @ target.T_OH)
        out = evaluate(system, context, X_WO, X_WH)
        assert system.choice(context).index == index
        np.testing.assert_allclose(out["X_WH_target"].GetAsMatrix4(), X_WH.GetAsMatrix4(),
                                   atol=1e-12)
        np.testing.assert_allclose(out["X_WH_pregrasp"].GetAsMatrix4(),
                                   X_WO.GetAsMatrix4() @ target.X_OH_pregrasp.GetAsMatrix4(),
                                   atol=1e-12)
        assert out["style"][0] == target.style
        np.testing.assert_allclose(out["q_target"], target.q)
        np.testing.assert_allclose(out["q_preshape"], target.q_preshape)
        assert out["epsilon"][0] == pytest.approx(0.0, abs=1e-6)


def test_the_choice_is_kept_in_the_state_between_ticks(catalog):
    """Near a tie, the state's choice is what the hysteresis keeps: a fresh context
    takes the nearer target, the one that chose the other before keeps it."""
    X_WO = pose([0.4, 0.1, 0.0], (0, 0, 30))
    a, b = (X_WO.GetAsMatrix4() @ t.T_OH for t in catalog.targets[:2])
    tie = RigidTransform(near_tie(a, b, margin=0.1))       # target 0 nearer by 0.1 in ε
    system = GraspTargetLookup(catalog, EVERY_TARGET)
    fresh = system.CreateDefaultContext()
    evaluate(system, fresh, X_WO, tie)
    assert system.choice(fresh).index == 0
    kept = system.CreateDefaultContext()
    evaluate(system, kept, X_WO, RigidTransform(b))
    assert system.choice(kept).index == 1
    out = evaluate(system, kept, X_WO, tie)
    assert system.choice(kept).index == 1
    np.testing.assert_allclose(out["X_WH_target"].GetAsMatrix4(), b, atol=1e-12)


def test_outputs_before_a_choice_raise(catalog):
    system = GraspTargetLookup(catalog)
    context = system.CreateDefaultContext()
    system.X_WO_input.FixValue(context, pose([0.5, 0, 0]))
    system.X_WH_input.FixValue(context, pose([0.5, 0, 0.2]))
    with pytest.raises(RuntimeError, match="has not chosen a target yet"):
        system.style_output.Eval(context)
