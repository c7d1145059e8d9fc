"""Targets against an independent oracle: Drake's signed distances between the hand's
SDF geometry and the object's and its table's, with the hand posed at each target."""

import numpy as np
import pytest

from drake_grasp.grasping import build_target_catalog
from drake_grasp.objects import GRASPABLE, make_object

from drake_grasp.grasping.clearance import HandAndObject



@pytest.mark.parametrize("kind", GRASPABLE)
def test_targets_touch_with_the_tips_and_nothing_else(kind):
    obj = make_object(kind)
    catalog = build_target_catalog(obj)
    scene = HandAndObject(obj)
    assert catalog.targets
    for target in [t for t in catalog.targets if t.wrap is None]:   # style 2: test_wrap.py
        distances = scene.distances(target.T_OH, target.q)
        tips = [d for (name, other), d in distances.items()
                if other == "object" and name.endswith("_tip_collision")]
        rest = [d for (name, other), d in distances.items()
                if other == "object" and not name.endswith("_tip_collision")]
        table = [d for (_, other), d in distances.items() if other == "table"]
        # Each rounded tip touches: within 0.02 mm (the residuals are below 0.05 mm).
        assert len(tips) == 3 and max(abs(d) for d in tips) < 2e-5, (kind, tips)
        # Nothing else touches: the pads come nearest, 0.65 mm (the cup) to 1.8 mm away.
        assert min(rest, default=1.0) > 0.5e-3, (kind, rest)
        # The table is clear of the whole hand (the disk's nearest, 0.32 mm).
        assert min(table, default=1.0) > 0.0, (kind, table)


#: Family objects outside the benchmark's seeds (0-24) whose planned contacts the hand
#: cannot take clear of the object: their targets come from the clearance-aware
#: refinement (contacts moved 6-12 mm when measured).
SLID = [("superellipsoid", 1000), ("superellipsoid", 1003), ("superellipsoid", 1005)]


@pytest.mark.parametrize("family, seed", SLID)
def test_slid_contacts_keep_the_hand_out_and_still_hold(family, seed):
    from drake_grasp.grasping.target import PENETRATION_LIMIT, RESIDUAL_LIMIT
    from drake_grasp.objects import random_object

    obj = random_object(family, seed)
    catalog = build_target_catalog(obj)
    slid = [t for t in catalog.targets if t.contacts_moved > 0]
    assert slid, [t.contacts_moved for t in catalog.targets]
    scene = HandAndObject(obj)
    for target in slid:
        assert target.residuals.max() <= RESIDUAL_LIMIT
        # The new contacts are on the surface, and friction closes the grasp on them.
        np.testing.assert_allclose(target.grasp.contacts,
                                   obj.points(*target.grasp.params.T), atol=1e-12)
        assert target.grasp.quality.force_closure
        # Drake: nothing but the tips deeper than PENETRATION_LIMIT in the object, and the
        # whole hand above the table.
        distances = scene.distances(target.T_OH, target.q)
        assert min(d for (_, other), d in distances.items() if other == "object") \
            > -PENETRATION_LIMIT, distances
        assert min((d for (_, other), d in distances.items() if other == "table"),
                   default=1.0) > 0.0, distances


def test_a_rim_between_the_hands_samples_is_found_from_the_objects_side():
    """F3's inner pad laid at 45° across the cylinder's top rim, midway between two rows
    of the pad's samples: the hand's samples are at most 0.2 mm inside the cylinder, but
    the rim is 1.5 mm inside the pad. deepest_part finds it, as Drake does."""
    from drake_grasp.cga import from_matrix, transform_points
    from drake_grasp.grasping.target import (_hand_frames, _hand_surface_table, deepest_part,
                                             hand_surface_points)
    from drake_grasp.hand import BarrettKinematics
    from drake_grasp.hand.sdf import finger_link_extents
    from drake_grasp.objects import SurfaceDistance

    cylinder = make_object("cylinder")                 # radius 30 mm, its top at 120 mm
    kinematics = BarrettKinematics()
    p = kinematics.params
    q = np.zeros(4)
    (x0, x1), _, _ = finger_link_extents(p)["inner"]
    spacing = (x1 - x0) / 28                          # the pad's 29 samples along it
    rim = np.array([0.03, 0.0, 0.12])
    z = np.array([0.0, 1.0, 0.0])                     # along the rim
    y = np.array([-1.0, 0.0, -1.0]) / np.sqrt(2)      # the pad's normal, into the corner
    x = np.cross(y, z)
    along = (x0 + x1) / 2 + spacing / 2               # between two rows of samples
    W = np.eye(4)
    W[:3, :3] = np.stack([x, y, z], axis=1)
    W[:3, 3] = rim - along * x - (p.D3 - 1.5e-3) * y
    _, frame, parts = _hand_surface_table(p)
    inner_3 = np.unique(frame[parts == "inner link"])[2]        # F3's inner link frame
    T_OH = W @ np.linalg.inv(_hand_frames(kinematics, q)[inner_3])
    M = from_matrix(T_OH)
    distance = SurfaceDistance(cylinder)
    points, parts = hand_surface_points(kinematics, q)
    assert distance(transform_points(M, points))[0].min() > -0.2e-3
    depth, where = deepest_part(distance, kinematics, M, q)
    assert depth == pytest.approx(1.5e-3, abs=0.2e-3) and where == "an inner link into the object"
    drake = HandAndObject(cylinder).distances(T_OH, q)
    assert drake[("inner_link_3_pad_collision", "object")] == pytest.approx(-1.5e-3, abs=0.2e-3)
