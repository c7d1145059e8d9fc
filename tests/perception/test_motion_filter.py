"""The object's motion filter (drake_grasp.perception.motion_filter): a constant
velocity is recovered from noisy estimates and predicted ahead, a still object stays
still, a jump restarts it, and a less confident estimate moves it less."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from drake_grasp.config import ConfigError
from drake_grasp.perception import MotionFilterConfig, ObjectMotionFilter

RATE = 15.0


def pose(position, rotvec=(0.0, 0.0, 0.0)):
    T = np.eye(4)
    T[:3, :3] = Rotation.from_rotvec(rotvec).as_matrix()
    T[:3, 3] = position
    return T


def track(velocity, turn_rate, seconds, noise=(0.0, 0.0), seed=0):
    rng = np.random.default_rng(seed)
    motion = ObjectMotionFilter(MotionFilterConfig())
    for k in range(int(seconds * RATE)):
        t = k / RATE
        position = np.array([0.0, 0.15, 0.05]) + velocity * t + rng.normal(0, noise[0], 3)
        rotvec = np.array([0.0, 0.0, turn_rate * t]) + rng.normal(0, noise[1], 3)
        motion.update(t, pose(position, rotvec), confidence=1.0)
    return motion, t


def test_a_conveyor_speed_is_recovered_from_noisy_estimates_and_predicted_ahead():
    velocity = np.array([0.03, -0.01, 0.0])
    motion, t = track(velocity, 0.2, 4.0, noise=(0.0005, np.radians(0.2)))
    v, w = motion.velocity()[:3], motion.velocity()[3:]
    assert np.linalg.norm(v - velocity) < 0.003            # within 3 mm/s
    assert abs(w[2] - 0.2) < 0.05 and np.abs(w[:2]).max() < 0.05
    ahead = motion.predict(t + 0.1)
    truth = np.array([0.0, 0.15, 0.05]) + velocity * (t + 0.1)
    assert np.linalg.norm(ahead[:3, 3] - truth) < 0.0015
    turn = Rotation.from_matrix(ahead[:3, :3]).as_rotvec()[2]
    assert abs(turn - 0.2 * (t + 0.1)) < np.radians(1.0)


def test_a_still_object_stays_still():
    # Estimates 1 mm apart (white, twice the estimator's): predicted a frame ahead it is
    # nearer the truth than the estimates are, and moves less than a millimetre a frame.
    rng = np.random.default_rng(3)
    motion = ObjectMotionFilter(MotionFilterConfig())
    truth = np.array([0.0, 0.15, 0.05])
    raw, predicted = [], []
    for k in range(60):
        measured = truth + rng.normal(0.0, 0.001, 3)
        if k >= 15:                                   # once settled
            predicted.append(np.linalg.norm(motion.predict(k / RATE)[:3, 3] - truth))
            raw.append(np.linalg.norm(measured - truth))
        motion.update(k / RATE, pose(measured), confidence=1.0)
    assert np.mean(predicted) < 0.8 * np.mean(raw)
    assert np.linalg.norm(motion.velocity()[:3]) / RATE < 0.001


def test_a_jump_restarts_the_filter_at_rest():
    motion, t = track(np.array([0.03, 0.0, 0.0]), 0.0, 2.0)
    assert motion.velocity()[0] > 0.02
    jumped = pose([0.1, 0.2, 0.05])                         # 4 cm or more off its path
    assert not motion.update(t + 1 / RATE, jumped, 1.0)
    assert np.allclose(motion.velocity(), 0.0)
    assert np.allclose(motion.predict(t + 1.0), jumped)


def test_a_less_confident_estimate_moves_it_less():
    moved = []
    for confidence in (1.0, 0.2):
        motion, t = track(np.zeros(3), 0.0, 2.0)
        motion.update(t + 1 / RATE, pose([0.005, 0.15, 0.05]), confidence)
        moved.append(motion.predict(t + 1 / RATE)[0, 3])
    assert moved[0] > 2 * moved[1] > 0.0


def test_before_any_estimate_it_predicts_nothing():
    motion = ObjectMotionFilter(MotionFilterConfig())
    assert not motion.started
    assert np.allclose(motion.predict(1.0), np.eye(4))
    assert np.allclose(motion.velocity(), 0.0)


def test_a_bad_value_names_the_field():
    with pytest.raises(ConfigError, match=r"prediction.position_noise must be in \(0, 0.1\] m"):
        ObjectMotionFilter(MotionFilterConfig(position_noise=0.0))
