"""CGA kinematics of the hand (eqs. 21-40) against the D-H table and finite differences."""

import numpy as np
import pytest

from drake_grasp.cga import up
from drake_grasp.hand import BarrettKinematics, BarrettParams

from . import dh

KINEMATICS = BarrettKinematics()
PARAMS = KINEMATICS.params


def random_configurations(n, seed=0, params=PARAMS):
    return np.random.default_rng(seed).uniform(params.lower_limits, params.upper_limits, (n, 4))


def test_home_pose_matches_the_dh_table():
    """At q = 0 the chain of eqs. 27-31 gives the D-H fingertips with Θ = 0."""
    np.testing.assert_allclose(KINEMATICS.fingertip_positions(np.zeros(4)),
                               dh.fingertips(PARAMS, np.zeros(4)), atol=1e-15)
    home = KINEMATICS.forward(np.zeros(4))
    for k in range(3):
        T1, T2, T3, _ = dh.finger_frames(PARAMS, k, 0.0, 0.0, 0.0)
        np.testing.assert_allclose(home.joint_points[k, 0], T2[:3, 3], atol=1e-15)
        np.testing.assert_allclose(home.joint_points[k, 1], T3[:3, 3], atol=1e-15)


@pytest.mark.parametrize("params", [PARAMS, BarrettParams(A2=0.08, D3=0.012, Phi3=0.7,
                                                          Aw=0.03, pad_thickness=0.004)])
def test_random_configurations_match_the_dh_table(params):
    kinematics = BarrettKinematics(params)
    q = random_configurations(200, seed=1, params=params)
    expected = np.array([dh.fingertips(params, qi) for qi in q])
    np.testing.assert_allclose(kinematics.fingertip_positions(q), expected, atol=1e-12)
    np.testing.assert_allclose(kinematics.forward(q).fingertips, expected, atol=1e-12)


def test_joint_points_and_axes_are_consistent():
    q = random_configurations(20, seed=2)
    hand = KINEMATICS.forward(q)
    assert hand.fingertips.shape == (20, 3, 3)
    assert hand.joint_points.shape == (20, 3, 3, 3)
    assert hand.axes.shape == (20, 3, 3)
    # The inner axis passes through x1', the outer axis through x2'.
    for joint, point in ((1, 0), (2, 1)):
        X = up(hand.joint_points[:, :, point])
        assert np.abs((X | hand.axes[:, :, joint]).values).max() < 1e-12
    # Inner and outer axes stay parallel; the spread axis is vertical.
    np.testing.assert_allclose(hand.axes.direction[:, :, 1], hand.axes.direction[:, :, 2],
                               atol=1e-12)
    np.testing.assert_allclose(np.abs(hand.axes.direction[:, :, 0, 2]), 1.0)
    # Link lengths are kept.
    x1, x2, x3 = np.moveaxis(hand.joint_points, -2, 0)
    np.testing.assert_allclose(np.linalg.norm(x2 - x1, axis=-1), PARAMS.A2)
    np.testing.assert_allclose(np.linalg.norm(x3 - x2, axis=-1), PARAMS.A3)
    np.testing.assert_allclose(np.linalg.norm(hand.fingertips - x3, axis=-1), PARAMS.D3)


def test_spread_mirrors_fingers_1_and_2():
    q = np.array([0.7, 1.1, 1.1, 0.3])
    tips = KINEMATICS.fingertip_positions(q)
    np.testing.assert_allclose(tips[0] * [-1, 1, 1], tips[1], atol=1e-15)
    # Positive angles close the fingers towards +z; at spread π/2 F1 and F2 point along ∓x.
    assert np.all(KINEMATICS.fingertip_positions([0, 0.5, 0.5, 0.5])[:, 2] >
                  KINEMATICS.fingertip_positions(np.zeros(4))[:, 2])
    side = KINEMATICS.forward([np.pi / 2, 0, 0, 0]).joint_points[:2, 0]
    np.testing.assert_allclose(side[:, 1], 0.0, atol=1e-15)
    assert side[0, 0] < -PARAMS.Aw and side[1, 0] > PARAMS.Aw


def central_jacobian(q, step=1e-7):
    """d(fingertip)/dq (..., 3, 3, n) by central differences of fingertip_positions."""
    return np.stack([(KINEMATICS.fingertip_positions(q + step * e)
                      - KINEMATICS.fingertip_positions(q - step * e)) / (2 * step)
                     for e in np.eye(q.shape[-1])], axis=-1)


def test_jacobian_matches_central_differences():
    q = random_configurations(30, seed=3)
    q = np.clip(q, PARAMS.lower_limits + 1e-6, PARAMS.upper_limits - 1e-6)
    J = KINEMATICS.fingertip_jacobian(q)
    assert J.shape == (30, 3, 3, 4)
    np.testing.assert_allclose(J, central_jacobian(q), atol=1e-8)
    # F3 does not spread; a finger does not move with another finger's joint.
    np.testing.assert_array_equal(J[:, 2, :, 0], 0.0)
    for k in range(3):
        for other in set(range(3)) - {k}:
            np.testing.assert_array_equal(J[:, k, :, 1 + other], 0.0)


def test_velocities_are_the_dh_tips_rate_of_change():
    """Eq. (40) against the D-H table's tips moved along q + t qdot (central differences)."""
    q = np.array([0.4, 0.9, 1.3, 0.2])
    qdot = np.array([0.5, -1.0, 2.0, 0.3])
    step = 1e-6
    numeric = (dh.fingertips(PARAMS, q + step * qdot)
               - dh.fingertips(PARAMS, q - step * qdot)) / (2 * step)
    assert np.abs(numeric).max() > 0.05                       # the tips do move, m/s
    # Central differences of step 1e-6 are exact to about 1e-10 m/s here.
    np.testing.assert_allclose(KINEMATICS.fingertip_velocities(q, qdot), numeric, atol=1e-8)
    with pytest.raises(ValueError, match="qdot must be"):
        KINEMATICS.fingertip_velocities(q, [np.nan, 0, 0, 0])


def test_kinematics_reject_bad_configurations():
    with pytest.raises(ValueError, match="outside its range"):
        KINEMATICS.fingertip_positions([0, 0, 3.0, 0])
    with pytest.raises(ValueError, match="non-finite"):
        KINEMATICS.forward([0, np.nan, 0, 0])
    with pytest.raises(ValueError, match="shape"):
        KINEMATICS.fingertip_jacobian([0, 0, 0])


def test_fast_tip_frames_match_the_dense_chain():
    q = random_configurations(50, seed=9)
    hand = KINEMATICS.forward(q)
    tips, pads = KINEMATICS.fingertip_frames(q)
    np.testing.assert_allclose(tips, hand.fingertips, atol=1e-12)
    np.testing.assert_allclose(KINEMATICS.tip_centres(q), hand.joint_points[..., 2, :],
                               atol=1e-12)
    np.testing.assert_allclose(pads, (hand.fingertips - hand.joint_points[..., 2, :])
                               / PARAMS.D3, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(pads, axis=-1), 1.0, atol=1e-9)


def random_decoupled(n, seed=0, params=PARAMS):
    """Decoupled configurations (n, 7): each outer joint anywhere in its own range."""
    return np.random.default_rng(seed).uniform(params.decoupled_lower_limits,
                                               params.decoupled_upper_limits, (n, 7))


@pytest.mark.parametrize("params", [PARAMS, BarrettParams(A2=0.08, D3=0.012, Phi3=0.7,
                                                          outer_range=(0.0, 1.4))])
def test_decoupled_configurations_match_the_dh_table(params):
    """With the TorqueSwitch broken away each outer joint has its own angle: the CGA
    chain (dense and fast) against the D-H table at outer angles off inner / 3."""
    kinematics = BarrettKinematics(params)
    q = random_decoupled(200, seed=4, params=params)
    expected = np.array([[dh.finger_frames(params, k, qi[0], qi[1 + k], qi[4 + k])[3][:3, 3]
                          for k in range(3)] for qi in q])
    assert np.abs(q[:, 4:] - q[:, 1:4] / 3).max() > 0.3          # far from the coupling
    np.testing.assert_allclose(kinematics.fingertip_positions(q), expected, atol=1e-12)
    np.testing.assert_allclose(kinematics.forward(q).fingertips, expected, atol=1e-12)
    tips, normals = kinematics.fingertip_frames(q)
    np.testing.assert_allclose(tips, expected, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=-1), 1.0, atol=1e-12)


def test_a_coupled_configuration_is_its_decoupled_one():
    from drake_grasp.hand import decoupled

    q = random_configurations(20, seed=5)
    np.testing.assert_allclose(KINEMATICS.fingertip_positions(decoupled(q)),
                               KINEMATICS.fingertip_positions(q), atol=1e-15)
    # d(decoupled)/dq folds the seven columns back into the four.
    fold = np.vstack([np.eye(4), np.hstack([np.zeros((3, 1)), np.eye(3) / 3])])
    np.testing.assert_allclose(KINEMATICS.fingertip_jacobian(decoupled(q)) @ fold,
                               KINEMATICS.fingertip_jacobian(q), atol=1e-15)


def test_decoupled_jacobian_matches_central_differences():
    q = random_decoupled(30, seed=6)
    q = np.clip(q, PARAMS.decoupled_lower_limits + 1e-6, PARAMS.decoupled_upper_limits - 1e-6)
    J = KINEMATICS.fingertip_jacobian(q)
    assert J.shape == (30, 3, 3, 7)
    numeric = central_jacobian(q)
    np.testing.assert_allclose(J, numeric, atol=1e-8)
    qdot = np.random.default_rng(7).normal(size=(30, 7))
    np.testing.assert_allclose(KINEMATICS.fingertip_velocities(q, qdot),
                               np.einsum("nkxq,nq->nkx", numeric, qdot), atol=1e-7)


def test_decoupled_configurations_are_checked_by_name():
    with pytest.raises(ValueError, match=r"outer_2\) is outside its range \[0, 1.5708\]"):
        KINEMATICS.fingertip_positions([0, 0, 0, 0, 0, 1.7, 0])
    with pytest.raises(ValueError, match=r"\(\.\.\., 4\).*or \(\.\.\., 7\)"):
        KINEMATICS.forward([0, 0, 0, 0, 0])
    with pytest.raises(ValueError, match=r"qdot must be a finite array of shape \(\.\.\., 7\)"):
        KINEMATICS.fingertip_velocities(np.zeros(7), np.zeros(4))
