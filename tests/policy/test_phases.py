"""The phases of a grasp alone: the phase machine and the screw step (no pydrake)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from drake_grasp.fields import ConfigError
from drake_grasp.policy import GraspPhases, Phase, SequencerConfig, screw_step


def pose(xyz, rpy=(0.0, 0.0, 0.0)):
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("xyz", rpy).as_matrix()
    T[:3, 3] = xyz
    return T


START = pose([0.0, 0.15, 0.45], [np.pi, 0, 0])
PREGRASP = pose([0.02, 0.15, 0.30], [np.pi, 0, 0.5])
TARGET = pose([0.02, 0.15, 0.22], [np.pi, 0, 0.5])


def walk(config, found=lambda t: True, duration=8.0, test_time=0.0):
    """Step the phases every 10 ms with fixed targets; the states at every tick."""
    phases = GraspPhases(config, 0.01, test_time)
    state, states = phases.start(START), []
    for k in range(1, int(duration / 0.01) + 1):
        state = phases.step(state, k * 0.01, found(k * 0.01), PREGRASP, TARGET)
        states.append(state)
    return states


def test_the_phases_follow_in_order_within_the_speed_limits():
    config = SequencerConfig(close_time=0.3, hold_time=0.3)
    states = walk(config)
    phases = [s.phase for s in states]
    assert [p for k, p in enumerate(phases) if k == 0 or p != phases[k - 1]] == [
        p for p in list(Phase)[1:] if p != Phase.TEST]          # no hold test: no test phase
    poses = np.array([START] + [s.T_WH for s in states])
    speeds = np.linalg.norm(np.diff(poses[:, :3, 3], axis=0), axis=1) / 0.01
    assert speeds.max() <= config.approach_speed + 1e-9
    turns = [Rotation.from_matrix(a[:3, :3].T @ b[:3, :3]).magnitude()
             for a, b in zip(poses[:-1], poses[1:])]
    assert max(turns) <= config.turn_speed * 0.01 + 1e-12
    reaching = [s for s in states if s.phase == Phase.REACH]
    assert np.linalg.norm(np.diff([s.T_WH[:3, 3] for s in reaching], axis=0), axis=1).max() \
        <= config.reach_speed * 0.01 + 1e-12


def test_the_grasp_is_latched_where_the_hand_reached_the_target_and_lifted_from_there():
    config = SequencerConfig(close_time=0.3, hold_time=0.3, lift_height=0.1)
    states = walk(config)
    closing = [s for s in states if s.phase == Phase.CLOSE]
    assert all(s.latched for s in states if s.phase >= Phase.CLOSE)
    assert not any(s.latched for s in states if s.phase < Phase.CLOSE)
    np.testing.assert_allclose(closing[0].T_WH_latched, TARGET, atol=1e-12)
    # The hand holds still while the fingers close, then lifts straight up.
    assert np.ptp([s.T_WH[:3, 3] for s in closing], axis=0).max() == 0.0
    done = states[-1]
    assert done.phase == Phase.DONE
    np.testing.assert_allclose(done.T_WH[:3, 3], TARGET[:3, 3] + [0, 0, 0.1], atol=0.002)
    # The close phase lasts close_time: it ends the first tick at or after it.
    lift = next(s for s in states if s.phase == Phase.LIFT)
    assert lift.since - closing[0].since == pytest.approx(0.3, abs=0.01 + 1e-9)


def test_the_approach_waits_for_the_object_to_be_found():
    states = walk(SequencerConfig(), found=lambda t: t >= 0.5, duration=1.0)
    waiting = [s for s in states if s.phase == Phase.WAIT]
    assert len(waiting) == 49 and all(np.array_equal(s.T_WH, START) for s in waiting)
    assert states[49].phase == Phase.APPROACH and states[49].since == pytest.approx(0.5)


def test_a_target_moved_off_the_reach_sends_the_hand_back_to_its_pre_grasp():
    """The object moved 3 cm mid-reach: the hand does not cut across to the new target
    (through where the object may be); it approaches the new pre-grasp, then reaches."""
    config = SequencerConfig(close_time=0.3, hold_time=0.3)
    phases = GraspPhases(config, 0.01)
    shift = np.eye(4)
    state, trace = phases.start(START), []
    for k in range(1, 1000):
        if state.phase == Phase.REACH and state.T_WH[2, 3] < 0.26:
            shift[0, 3] = 0.03                   # moved halfway down; it stays moved
        state = phases.step(state, k * 0.01, True, shift @ PREGRASP, shift @ TARGET)
        trace.append(state)
        if state.phase == Phase.CLOSE:
            break
    labels = [s.phase for k, s in enumerate(trace) if k == 0 or s.phase != trace[k - 1].phase]
    assert labels == [Phase.APPROACH, Phase.REACH, Phase.APPROACH, Phase.REACH, Phase.CLOSE]
    back = next(k for k, s in enumerate(trace) if k and s.phase == Phase.APPROACH
                and trace[k - 1].phase == Phase.REACH)
    # Until it turned back the palm kept to the first reach's line; it closes at the
    # moved target.
    assert all(abs(s.T_WH[0, 3] - PREGRASP[0, 3]) < 1e-9 for s in trace[:back]
               if s.phase == Phase.REACH)
    np.testing.assert_allclose(trace[-1].T_WH_latched[:3, 3], TARGET[:3, 3] + [0.03, 0, 0],
                               atol=0.002)


def test_the_reach_corridor():
    phases = GraspPhases(SequencerConfig(corridor=0.01, corridor_angle=np.radians(5)), 0.01)
    on_line = 0.5 * (PREGRASP + TARGET)
    on_line[:3, :3] = TARGET[:3, :3]
    assert phases.in_corridor(on_line, PREGRASP, TARGET)
    for offset, inside in ((0.009, True), (0.011, False)):
        off = on_line.copy()
        off[0, 3] += offset
        assert phases.in_corridor(off, PREGRASP, TARGET) == inside
    above = PREGRASP.copy()
    above[2, 3] += 0.009                        # past the pre-grasp end, within the corridor
    assert phases.in_corridor(above, PREGRASP, TARGET)
    turned = on_line.copy()
    turned[:3, :3] = TARGET[:3, :3] @ Rotation.from_euler("z", 6, degrees=True).as_matrix()
    assert not phases.in_corridor(turned, PREGRASP, TARGET)


def test_the_screw_step_moves_straight_and_stops_at_the_goal():
    T, reached = screw_step(START, TARGET, 0.01, 10.0, (0.002, np.radians(1)))
    distance = np.linalg.norm(TARGET[:3, 3] - START[:3, 3])
    direction = (TARGET[:3, 3] - START[:3, 3]) / distance
    np.testing.assert_allclose(T[:3, 3] - START[:3, 3], 0.01 * direction, atol=1e-15)
    # Both parts are scaled alike: a third of the rotation for a third of the way.
    turned = Rotation.from_matrix(START[:3, :3].T @ T[:3, :3]).magnitude()
    total = Rotation.from_matrix(START[:3, :3].T @ TARGET[:3, :3]).magnitude()
    assert turned == pytest.approx(total * 0.01 / distance) and not reached
    T, reached = screw_step(START, TARGET, 1.0, 10.0, (0.002, np.radians(1)))
    np.testing.assert_allclose(T, TARGET, atol=1e-12)
    assert not reached                  # reached from where it started: the next tick
    assert screw_step(T, TARGET, 1.0, 10.0, (0.002, np.radians(1)))[1]


def test_phase_labels_and_bad_values():
    assert Phase.APPROACH.label == "approach" and int(Phase.DONE) == 7
    with pytest.raises(ConfigError, match="sequencer.approach_speed must be in"):
        GraspPhases(SequencerConfig(approach_speed=-1.0), 0.01)
    with pytest.raises(ValueError, match="period must be > 0"):
        GraspPhases(SequencerConfig(), 0.0)


def test_a_hold_test_adds_its_test_phase_after_the_hold_with_the_grasp_still_latched():
    states = walk(SequencerConfig(close_time=0.3, hold_time=0.3), test_time=0.6)
    testing = [s for s in states if s.phase == Phase.TEST]
    assert 0.59 <= len(testing) * 0.01 <= 0.62 and states[-1].phase == Phase.DONE
    held = next(s for s in states if s.phase == Phase.HOLD)
    assert all(s.latched for s in testing)
    # The palm stays at the lift's goal (within the distance a goal counts as reached).
    np.testing.assert_allclose(testing[-1].T_WH, held.T_WH_latched, atol=0.002)
    with pytest.raises(ValueError, match="test_time"):
        GraspPhases(SequencerConfig(), 0.01, test_time=-1.0)


def test_a_mover_takes_the_approach_and_the_reach_and_the_latched_goal_follows_the_object():
    config = SequencerConfig(close_time=0.3, hold_time=0.3)
    phases = GraspPhases(config, 0.01)
    moves = []

    def halfway(phase, T_from, goal, distance, angle):       # half the straight step
        moves.append(phase)
        T, _ = screw_step(T_from, goal, distance / 2, angle / 2, (0.0, 0.0))
        return T

    state, velocity = phases.start(START), np.array([0.03, 0.0, 0.0])
    latched_at = palm_at = None
    for k in range(1, 1500):
        before = state
        state = phases.step(state, k * 0.01, True, PREGRASP, TARGET, velocity, halfway)
        if state.phase == Phase.CLOSE and latched_at is None:
            latched_at, palm_at = state.T_WH_latched.copy(), state.T_WH.copy()
        if state.phase == Phase.LIFT:
            break
    assert np.allclose(before.T_WH, palm_at)                 # the palm waits for the lift
    assert set(moves) == {Phase.APPROACH, Phase.REACH}      # never once latched
    assert state.phase == Phase.LIFT
    # The close carried the latched goal at the object's 3 cm/s for its 0.3 s.
    carried = state.T_WH_latched[:3, 3] - latched_at[:3, 3]
    assert np.allclose(carried, [0.03 * 0.3, 0.0, 0.0], atol=0.03 * 0.011)
