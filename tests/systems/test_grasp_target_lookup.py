"""GraspTargetLookup alone: fixed inputs, evaluated outputs."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from drake_grasp.grasping import build_target_table
from drake_grasp.objects import make_object
from drake_grasp.systems import GraspTargetLookup, pose_error


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    return build_target_table(make_object("box"),
                              cache_dir=tmp_path_factory.mktemp("targets"))


def evaluate(system, context, X_WO, X_WH):
    system.GetInputPort("X_WO").FixValue(context, X_WO)
    system.GetInputPort("X_WH").FixValue(context, X_WH)
    system.GetInputPort("q").FixValue(context, np.zeros(4))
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


def near_tie(T_a, T_b, margin):
    """A hand pose on the way from T_a to T_b where ε to T_a is ``margin`` below ε to T_b."""
    from scipy.spatial.transform import Rotation, Slerp

    slerp = Slerp([0, 1], Rotation.from_matrix([T_a[:3, :3], T_b[:3, :3]]))

    def at(l):
        T = np.eye(4)
        T[:3, :3] = slerp(l).as_matrix()
        T[:3, 3] = (1 - l) * T_a[:3, 3] + l * T_b[:3, 3]
        return T
    low, high = 0.0, 1.0
    for _ in range(60):   # ε_b - ε_a falls from ε(a, b) to -ε(a, b) along the way
        middle = 0.5 * (low + high)
        gap = pose_error(T_b, at(middle)) - pose_error(T_a, at(middle))
        low, high = (middle, high) if gap > margin else (low, middle)
    return at(low)


@pytest.mark.parametrize("hysteresis", [0.25, 0.0])
def test_hysteresis_holds_the_choice_under_noise(table, hysteresis):
    system = GraspTargetLookup(table, hysteresis=hysteresis)
    context = system.CreateDefaultContext()
    X_WO = pose([0.5, 0.0, 0.0])
    a, b = (X_WO.GetAsMatrix4() @ t.T_OH for t in table.targets[:2])
    X_WH = RigidTransform(near_tie(a, b, margin=0.02))   # a closer, by 0.02 in ε
    evaluate(system, context, X_WO, X_WH)
    assert system.choice(context) == 0
    rng = np.random.default_rng(4)
    choices = set()
    for _ in range(60):
        noisy = pose(np.array([0.5, 0, 0]) + rng.uniform(-1e-3, 1e-3, 3),
                     rng.uniform(-0.5, 0.5, 3))
        evaluate(system, context, noisy, X_WH)
        choices.add(system.choice(context))
    # ±1 mm / ±0.5° noise moves ε by more than 0.02: without hysteresis the choice flips.
    assert choices == ({0} if hysteresis else {0, 1})


@pytest.mark.parametrize("replan_distance, switches", [(0.02, True), (10.0, False)])
def test_a_moved_object_is_planned_afresh(table, replan_distance, switches):
    system = GraspTargetLookup(table, replan_distance=replan_distance,
                               replan_angle=np.radians(10) if switches else 10.0)
    context = system.CreateDefaultContext()
    X_WO = pose([0.5, 0.0, 0.0])
    a, b = (X_WO.GetAsMatrix4() @ t.T_OH for t in table.targets[:2])
    evaluate(system, context, X_WO, RigidTransform(a))
    assert system.choice(context) == 0
    # The object moves 10 cm; the hand is where target 1 is now closer, but by less than
    # the hysteresis: only a fresh plan takes it.
    moved = pose([0.6, 0.0, 0.0])
    a2, b2 = (moved.GetAsMatrix4() @ t.T_OH for t in table.targets[:2])
    evaluate(system, context, moved, RigidTransform(near_tie(b2, a2, margin=0.1)))
    assert system.choice(context) == (1 if switches else 0)


def test_outputs_before_a_choice_raise(table):
    system = GraspTargetLookup(table)
    context = system.CreateDefaultContext()
    system.GetInputPort("X_WO").FixValue(context, pose([0.5, 0, 0]))
    system.GetInputPort("X_WH").FixValue(context, pose([0.5, 0, 0.2]))
    system.GetInputPort("q").FixValue(context, np.zeros(4))
    with pytest.raises(RuntimeError, match="has not chosen a target yet"):
        system.GetOutputPort("style").Eval(context)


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
