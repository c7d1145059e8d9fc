"""Targets found hand first (drake_grasp.grasping.closing): the fingers stop where their
tips first touch (checked on a sphere's exact distance), and the targets found keep the
hand out of the object and its table by Drake's signed distances."""

import numpy as np
import pytest

from drake_grasp.grasping.clearance import HandAndObject
from drake_grasp.grasping.closing import SPREADS, _Closing, closing_targets
from drake_grasp.grasping.planner import object_model, support_plane
from drake_grasp.grasping.target import (LINK_CLEARANCE, PENETRATION_LIMIT,
                                         RESIDUAL_LIMIT, hand_surface_points)
from drake_grasp.cga import from_matrix, transform_points
from drake_grasp.hand import BarrettKinematics
from drake_grasp.objects import SurfaceDistance, make_object

UP = np.array([0.0, 0.0, 1.0])


def test_the_palm_stands_off_a_sphere_as_asked():
    sphere = make_object("sphere")                 # radius 0.04 about the origin
    kinematics = BarrettKinematics()
    closing = _Closing(kinematics, SurfaceDistance(sphere), None)
    T, cause = closing.palm_pose(np.array([0.0, 0.0, 0.04]), -UP, np.array([1.0, 0.0, 0.0]),
                                 SPREADS[1], 0.01)
    assert T is not None, cause
    points, parts = hand_surface_points(kinematics, np.array([SPREADS[1], 0.0, 0.0, 0.0]))
    radii = np.linalg.norm(transform_points(from_matrix(T), points), axis=-1) - 0.04
    # 10 mm beyond the palm's LINK_CLEARANCE margin, to the bisection's 0.3 mm (and the
    # palm placed by every third of its points: the nearest of all may be a little nearer).
    nearest = radii[np.isin(parts, ("palm", "knuckle"))].min()
    assert nearest == pytest.approx(0.01 + LINK_CLEARANCE, abs=0.5e-3)


def test_each_finger_stops_where_its_tip_first_touches_a_sphere():
    sphere = make_object("sphere")
    kinematics = BarrettKinematics()
    closing = _Closing(kinematics, SurfaceDistance(sphere), None)
    spread = SPREADS[1]
    # From above, the palm 40 mm off (nearer, an outer link meets the sphere first).
    T, cause = closing.palm_pose(np.array([0.0, 0.0, 0.04]), -UP, np.array([1.0, 0.0, 0.0]),
                                 spread, 0.04)
    assert T is not None, cause
    q, cause = closing.close(T, spread)
    assert q is not None, cause
    points, parts = hand_surface_points(kinematics, q)
    radii = np.linalg.norm(transform_points(from_matrix(T), points), axis=-1) - 0.04
    # Each finger's rounded tip touches the sphere (within its samples' sagitta, 0.2 mm);
    # nothing of the hand is inside it.
    tips = radii[parts == "tip"].reshape(3, -1)
    np.testing.assert_allclose(tips.min(axis=1), 0.0, atol=0.3e-3)
    assert radii.min() > -0.3e-3


def test_a_finger_over_nothing_is_reported():
    sphere = make_object("sphere")
    closing = _Closing(BarrettKinematics(), SurfaceDistance(sphere), None)
    T = np.eye(4)
    T[:3, 3] = [0.0, 0.0, 0.5]                      # half a metre above, facing up
    q, cause = closing.close(T, SPREADS[3])
    assert q is None
    assert cause == "a finger closes on nothing"


@pytest.mark.parametrize("kind, style", [("cylinder", 1), ("cylinder", 3), ("box", 3)])
def test_targets_found_hand_first_are_clear_by_drakes_distances(kind, style):
    obj = make_object(kind)
    kinematics = BarrettKinematics()
    targets, reason = closing_targets(obj, style, kinematics, object_model(obj),
                                      SurfaceDistance(obj), support_plane(obj), 0.5, 0.08, UP,
                                      keep=1)
    assert targets, reason
    scene = HandAndObject(obj)
    for target in targets:
        assert target.feasible and target.hand_first and target.grasp.style == style
        assert target.grasp.quality.force_closure
        assert target.residuals.max() <= RESIDUAL_LIMIT
        distances = scene.distances(target.T_OH, target.q)
        assert min(d for (_, other), d in distances.items() if other == "object") \
            > -PENETRATION_LIMIT, distances
        assert min((d for (_, other), d in distances.items() if other == "table"),
                   default=1.0) > 0.0, distances
