"""GraspTargetLookup alone: fixed inputs, evaluated outputs."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from drake_grasp.grasping import build_target_table
from drake_grasp.objects import make_object
from drake_grasp.systems import GraspTargetLookup, pose_error


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    return build_target_table(make_object("cylinder"),
                              cache_dir=tmp_path_factory.mktemp("targets"))


def evaluate(system, context, X_WO, X_WH, update=True):
    system.GetInputPort("X_WO").FixValue(context, X_WO)
    system.GetInputPort("X_WH").FixValue(context, X_WH)
    system.GetInputPort("q").FixValue(context, np.zeros(4))
    if update:
        system.ExecuteForcedEvents(context)
    return {name: system.GetOutputPort(name).Eval(context) for name in
            ("style", "X_WH_target", "X_WH_pregrasp", "q_target", "error")}


def pose(xyz, rpy_deg=(0, 0, 0)):
    return RigidTransform(RollPitchYaw(np.radians(rpy_deg)), xyz)


@pytest.mark.parametrize("X_WO", [pose([0.5, 0.0, 0.0]), pose([0.3, -0.2, 0.1], (0, 0, 70)),
                                  pose([-0.1, 0.4, 0.05], (20, -10, 135))])
def test_targets_move_rigidly_with_the_object(table, X_WO):
    system = GraspTargetLookup(table)
    context = system.CreateDefaultContext()
    for index, target in enumerate(table.targets):
        X_WH = RigidTransform(X_WO.GetAsMatrix4() @ target.T_OH)
        out = evaluate(system, context, X_WO, X_WH)
        assert system.choice(context) == index
        np.testing.assert_allclose(out["X_WH_target"].GetAsMatrix4(), X_WH.GetAsMatrix4(),
                                   atol=1e-12)
        np.testing.assert_allclose(out["X_WH_pregrasp"].GetAsMatrix4(),
                                   X_WO.GetAsMatrix4() @ target.X_OH_pregrasp.GetAsMatrix4(),
                                   atol=1e-12)
        assert out["style"][0] == target.grasp.style
        np.testing.assert_allclose(out["q_target"], target.q)
        assert out["error"][0] == pytest.approx(0.0, abs=1e-6)


def test_the_choice_follows_the_closest_target(table):
    system = GraspTargetLookup(table)
    X_WO = pose([0.4, 0.1, 0.0], (0, 0, 30))
    for index, target in enumerate(table.targets):
        context = system.CreateDefaultContext()
        # 3 cm and 5° away from this target: still closest to it.
        X_WH = RigidTransform(X_WO.GetAsMatrix4() @ target.T_OH @ pose(
            [0.02, -0.02, 0.01], (3, 0, 4)).GetAsMatrix4())
        out = evaluate(system, context, X_WO, X_WH)
        assert system.choice(context) == index
        assert 0.5 < out["error"][0] < 1.5        # e^(-ε²) between 0.1 and 0.8 here
        far = evaluate(system, context, X_WO, pose([3.0, 3.0, 3.0]))["error"][0]
        assert np.exp(-far**2) < 1e-6


def test_hysteresis_holds_the_choice_under_noise_and_replans_when_the_object_moves(table):
    system = GraspTargetLookup(table)
    context = system.CreateDefaultContext()
    X_WO = pose([0.5, 0.0, 0.0])
    T_WO = X_WO.GetAsMatrix4()
    # A hand pose halfway (in position) between the first two targets.
    a, b = (T_WO @ t.T_OH for t in table.targets[:2])
    halfway = a.copy()
    halfway[:3, 3] = 0.5 * (a[:3, 3] + b[:3, 3])
    X_WH = RigidTransform(halfway)
    evaluate(system, context, X_WO, X_WH)
    chosen = system.choice(context)
    rng = np.random.default_rng(4)
    for _ in range(50):
        noisy = pose(np.array([0.5, 0, 0]) + rng.uniform(-1e-3, 1e-3, 3),
                     rng.uniform(-0.5, 0.5, 3))
        evaluate(system, context, noisy, X_WH)
        assert system.choice(context) == chosen
    # Move the object 10 cm and put the hand at another target there: it re-chooses.
    moved = pose([0.6, 0.05, 0.0], (0, 0, 40))
    other = (chosen + 3) % len(table.targets)
    X_WH_other = RigidTransform(moved.GetAsMatrix4() @ table.targets[other].T_OH)
    evaluate(system, context, moved, X_WH_other)
    assert system.choice(context) == other


def test_pose_error_scales():
    identity = np.eye(4)
    shifted = np.eye(4)
    shifted[0, 3] = 0.05
    assert pose_error(identity, shifted) == pytest.approx(1.0)
    turned = pose([0, 0, 0], (0, 0, np.degrees(0.5))).GetAsMatrix4()
    assert pose_error(identity, turned) == pytest.approx(1.0)


def test_an_empty_table_is_refused(table):
    from drake_grasp.grasping import TargetTable

    with pytest.raises(ValueError, match="no feasible target"):
        GraspTargetLookup(TargetTable("nothing", [], {1: "why"}, 0.0))
