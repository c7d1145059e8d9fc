"""The paper's closed form (eqs. 52-58) on its own, against an independent solution of the
same geometry: the exact inverse kinematics of the Barrett D-H chain (tests/hand/dh.py)
for the rounded tips' centres, solved here with SciPy."""

import numpy as np
import pytest
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from drake_grasp.cga import to_matrix
from drake_grasp.grasping import plan_grasps, solve_target
from drake_grasp.grasping.target import closed_form, finger_reach
from drake_grasp.hand import BarrettKinematics
from drake_grasp.objects import make_object

from ..hand import dh

KINEMATICS = BarrettKinematics()
PARAMS = KINEMATICS.params

#: docs/results.md, "The paper's closed form": per case, the largest distance (mm) of its
#: tips from their targets, and of its joint angles (rad) and its palm (mm) from the exact
#: solution the D-H chain reaches from it; checked to 0.1 mm and 0.01 rad.
CASES = {("cylinder", 1): (16.5, 0.11, 37.4), ("cylinder", 3): (24.5, 0.37, 81.8),
         ("box", 1): (24.5, 0.37, 81.8), ("box", 3): (24.5, 0.37, 81.8)}


def dh_tip_centres(q, T_OH=np.eye(4)):
    """x3' of each finger (3, 3) in O by the D-H table: the end of the outer link's axis."""
    centres = [dh.finger_frames(PARAMS, k, q[0], q[1 + k], q[1 + k] / 3)[2] @ [PARAMS.A3, 0,
                                                                                0, 1]
               for k in range(3)]
    return (np.array(centres) @ T_OH.T)[:, :3]


def exact_solution(centres, q0, T0):
    """(q, T_OH) putting the D-H tips' centres on ``centres``, near (q0, T0): least squares
    on the 9 tip equations (10 unknowns) with a small pull towards the start, then without."""
    low, high = PARAMS.lower_limits, PARAMS.upper_limits

    def pose(x):
        T = np.eye(4)
        T[:3, :3] = Rotation.from_rotvec(x[:3]).as_matrix() @ T0[:3, :3]
        T[:3, 3] = T0[:3, 3] + x[3:6]
        return T

    def residuals(x, pull):
        tips = dh_tip_centres(x[6:], pose(x))
        return np.concatenate([(tips - centres).ravel(), pull * x[:6], pull * (x[6:] - q0)])

    x = np.concatenate([np.zeros(6), np.clip(q0, low, high)])
    bounds = (np.concatenate([np.full(6, -np.inf), low]),
              np.concatenate([np.full(6, np.inf), high]))
    for pull in (1e-4, 0.0):          # near the start first, then exactly on the targets
        x = least_squares(residuals, x, bounds=bounds, args=(pull,), xtol=1e-15, ftol=1e-15,
                          gtol=1e-15).x
    return x[6:], pose(x)


def case_centres(kind, style):
    """Reachable targets for the tips: the D-H tips' centres at the first target of that
    style, and the palm's side of their plane."""
    obj = make_object(kind)
    grasp = plan_grasps(obj, styles=(style,))[0]
    target = solve_target(obj, grasp)
    assert target.residuals.max() < 1e-4, target.reason
    centres = dh_tip_centres(target.q, target.T_OH)
    return centres, target.T_OH[:3, 3] - centres.mean(axis=0)


def test_eq_57_is_the_dh_chains_reach():
    """finger_reach(θ) is the in-plane distance from the spread axis to x3', and its height,
    for finger 3 (no spread) at every inner angle, by the D-H table."""
    for theta in np.linspace(*PARAMS.inner_range, 13):
        x3 = dh_tip_centres([0.0, theta, theta, theta])[2]
        reach, height = finger_reach(PARAMS, theta)
        assert np.hypot(x3[0], x3[1]) == pytest.approx(abs(reach), abs=1e-12)
        assert x3[2] == pytest.approx(height, abs=1e-12)


@pytest.mark.parametrize("kind, style", list(CASES))
def test_the_closed_form_against_the_exact_inverse_kinematics(kind, style):
    centres, side = case_centres(kind, style)
    q, M = closed_form(KINEMATICS, centres, side)
    T = to_matrix(M)
    # The production chain and the D-H table agree on where the closed form's tips land.
    closed_tips = dh_tip_centres(q, T)
    np.testing.assert_allclose(closed_tips, KINEMATICS.tip_centres(q) @ T[:3, :3].T + T[:3, 3],
                               atol=1e-12)
    # Eq. 58 puts the tips' circle on the contacts' circle: same centre, same plane.
    def circle(points):
        a, b, c = points
        n = np.cross(b - a, c - a)
        n /= np.linalg.norm(n)
        ab, ac = b - a, c - a
        offset = (np.cross(n, ab) * (ac @ ac) - np.cross(n, ac) * (ab @ ab)) / (
            2 * np.cross(ab, ac) @ n)
        return a + offset, n
    (c_tips, n_tips), (c_goal, n_goal) = circle(closed_tips), circle(centres)
    np.testing.assert_allclose(c_tips, c_goal, atol=1e-9)
    assert abs(n_tips @ n_goal) == pytest.approx(1.0, abs=1e-12)
    # F3's tip is turned onto the ray from the centre to its target.
    ray, goal = closed_tips[2] - c_goal, centres[2] - c_goal
    assert np.linalg.norm(np.cross(ray, goal)) / np.linalg.norm(goal) < 1e-9
    # The exact solution: every tip on its target; the closed form's error against it.
    q_exact, T_exact = exact_solution(centres, q, T)
    assert np.abs(dh_tip_centres(q_exact, T_exact) - centres).max() < 1e-9
    tip_error = 1e3 * np.linalg.norm(closed_tips - centres, axis=1).max()
    joint_error = np.abs(q - q_exact).max()
    palm_error = 1e3 * np.linalg.norm(T[:3, 3] - T_exact[:3, 3])
    tips, joints, palm = CASES[kind, style]
    assert tip_error == pytest.approx(tips, abs=0.1), (kind, style, tip_error)
    assert joint_error == pytest.approx(joints, abs=0.01), (kind, style, joint_error)
    assert palm_error == pytest.approx(palm, abs=0.1), (kind, style, palm_error)
