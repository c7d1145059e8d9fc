"""Targets against an independent oracle: Drake's signed distances between the hand's
SDF geometry and the object's and its table's, with the hand posed at each target."""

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
    for target in catalog.targets:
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
