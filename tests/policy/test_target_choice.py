"""The choice of grasp target alone: ε, the nearest target, hysteresis, re-planning and
the symmetry copies (no pydrake)."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from drake_grasp.grasping import TargetCatalog, build_target_catalog
from drake_grasp.objects import make_object, random_object
from drake_grasp.policy import LookupConfig, TargetChooser, hand_pose_error


def pose(xyz, rpy_deg=(0, 0, 0)):
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("xyz", rpy_deg, degrees=True).as_matrix()
    T[:3, 3] = xyz
    return T


@pytest.fixture(scope="module")
def two_targets(tmp_path_factory):
    """The first target of styles 1 and 3 of an extrusion without symmetry: two targets
    that no copy of one brings near the other (the box's two pinches are near copies
    under its quarter turn, and the cylinder's rings under its turns)."""
    catalog = build_target_catalog(random_object("extrusion", 1000),
                                   cache_dir=tmp_path_factory.mktemp("extrusion"))
    return replace(catalog, targets=[catalog.for_style(1)[0], catalog.for_style(3)[0]])


@pytest.fixture(scope="module")
def cylinder(tmp_path_factory):
    return build_target_catalog(make_object("cylinder"),
                                cache_dir=tmp_path_factory.mktemp("cylinder"))


def test_epsilon_scales():
    shifted = pose([0.05, 0, 0])
    assert hand_pose_error(np.eye(4), shifted) == pytest.approx(1.0)
    turned = pose([0, 0, 0], (0, 0, np.degrees(0.5)))
    assert hand_pose_error(np.eye(4), turned) == pytest.approx(1.0)
    both = pose([0.05, 0, 0], (0, 0, np.degrees(0.5)))
    assert hand_pose_error(np.eye(4), both) == pytest.approx(np.sqrt(2))
    chooser_scales = LookupConfig(position_scale=0.1, angle_scale=1.0)
    assert hand_pose_error(np.eye(4), both, chooser_scales.position_scale,
                           chooser_scales.angle_scale) == pytest.approx(np.sqrt(0.5))


def test_the_choice_is_the_nearest_target_and_moves_with_the_object(two_targets):
    chooser = TargetChooser(two_targets)
    T_WO = pose([0.4, 0.1, 0.0], (0, 0, 30))
    for index, target in enumerate(two_targets.targets):
        T_WH = T_WO @ target.T_OH @ pose([0.02, -0.02, 0.01], (3, 0, 4))
        choice = chooser.choose(T_WO, T_WH)
        assert choice.index == index
        T_target = chooser.target(choice, T_WO)
        assert chooser.epsilon(T_target, T_WH) == pytest.approx(
            hand_pose_error(T_WO @ target.T_OH, T_WH), abs=1e-12)
        np.testing.assert_allclose(chooser.pregrasp(choice, T_WO),
                                   T_WO @ choice.S @ chooser.T_OH_pregrasp[index], atol=1e-15)


def near_tie(T_a, T_b, margin):
    """A hand pose on the way from T_a to T_b where ε to T_a is ``margin`` below ε to T_b."""
    slerp = Slerp([0, 1], Rotation.from_matrix([T_a[:3, :3], T_b[:3, :3]]))

    def at(fraction):
        T = np.eye(4)
        T[:3, :3] = slerp(fraction).as_matrix()
        T[:3, 3] = (1 - fraction) * T_a[:3, 3] + fraction * T_b[:3, 3]
        return T
    low, high = 0.0, 1.0
    for _ in range(60):   # ε_b - ε_a falls from ε(a, b) to -ε(a, b) along the way
        middle = 0.5 * (low + high)
        gap = hand_pose_error(T_b, at(middle)) - hand_pose_error(T_a, at(middle))
        low, high = (middle, high) if gap > margin else (low, middle)
    return at(low)


@pytest.mark.parametrize("hysteresis", [0.25, 0.0])
def test_hysteresis_holds_the_choice_under_noise(two_targets, hysteresis):
    chooser = TargetChooser(two_targets, LookupConfig(hysteresis=hysteresis))
    T_WO = pose([0.5, 0.0, 0.0])
    a, b = (T_WO @ t.T_OH for t in two_targets.targets[:2])
    T_WH = near_tie(a, b, margin=0.02)                   # a nearer, by 0.02 in ε
    choice = chooser.choose(T_WO, T_WH)
    assert choice.index == 0
    rng = np.random.default_rng(4)
    choices = set()
    for _ in range(60):
        noisy = pose(np.array([0.5, 0, 0]) + rng.uniform(-1e-3, 1e-3, 3),
                     rng.uniform(-0.5, 0.5, 3))
        choice = chooser.choose(noisy, T_WH, choice)
        choices.add(choice.index)
    # ±1 mm / ±0.5° noise moves ε by more than 0.02: without hysteresis the choice flips.
    assert choices == ({0} if hysteresis else {0, 1})


@pytest.mark.parametrize("replan_distance, switches", [(0.02, True), (10.0, False)])
def test_a_moved_object_is_planned_afresh(two_targets, replan_distance, switches):
    chooser = TargetChooser(two_targets, LookupConfig(
        replan_distance=replan_distance, replan_angle=np.radians(10) if switches else 10.0))
    T_WO = pose([0.5, 0.0, 0.0])
    choice = chooser.choose(T_WO, T_WO @ two_targets.targets[0].T_OH)
    assert choice.index == 0
    # The object moves 10 cm; the hand is where target 1 is now nearer, but by less than
    # the hysteresis: only a fresh plan takes it.
    moved = pose([0.6, 0.0, 0.0])
    a2, b2 = (moved @ t.T_OH for t in two_targets.targets[:2])
    choice = chooser.choose(moved, near_tie(b2, a2, margin=0.1), choice)
    assert choice.index == (1 if switches else 0)
    assert np.array_equal(choice.T_WO, moved) == switches


def test_a_solid_of_revolution_is_taken_from_the_side_the_hand_is_on(cylinder):
    """The cylinder's copies: spun about its axis every 10°, and turned over (it stands
    either way up); the hand above a spun target takes that copy, not the planned one."""
    chooser = TargetChooser(cylinder, LookupConfig(spins=36, palm_first=False))
    T_WO = pose([0.0, 0.15, 0.0])
    copies = chooser.copies(T_WO)
    assert len(copies) == 36                     # upright: the turn-over would stand it on its head
    target = cylinder.targets[0]
    spun = T_WO @ copies[9] @ target.T_OH        # a quarter turn about the axis
    choice = chooser.choose(T_WO, spun)
    np.testing.assert_allclose(chooser.target(choice, T_WO), spun, atol=1e-12)
    # Turned over on the table, the cylinder's copies include the turn-over that stands
    # the planned grasp upright again.
    flipped = T_WO @ pose([0, 0, 0.12], (180, 0, 0))
    upright = [S for S in chooser.copies(flipped) if (flipped @ S)[2, 2] > 0.99]
    assert len(upright) == 36


def test_an_empty_catalogue_is_refused():
    with pytest.raises(ValueError, match=r"no feasible target of the styles .*: {1: 'why'}"):
        TargetChooser(TargetCatalog("nothing", [], {1: "why"}, 0.0))


def test_the_styles_the_lookup_may_choose(two_targets):
    only_parallel = TargetChooser(two_targets, LookupConfig(styles=[3]))
    assert set(only_parallel.styles) == {3} and len(only_parallel.styles) < len(two_targets.targets)
    T_WO = pose([0.4, 0.1, 0.0])
    first = next(t for t in two_targets.targets if t.style == 1)
    choice = only_parallel.choose(T_WO, T_WO @ first.T_OH)      # the hand at a style-1 target
    assert only_parallel.styles[choice.index] == 3
    with pytest.raises(ValueError, match=r"no feasible target of the styles \[2\] "
                                         r"\(lookup.styles\)"):
        TargetChooser(two_targets, LookupConfig(styles=[2]))


def test_the_palm_first(cylinder):
    """With the palm first (the default) a catalogue with style-2 targets gives only them,
    even with the hand at a fingertip target; without it, or with style 2 not allowed, the
    nearest target of the allowed styles."""
    T_WO = pose([0.4, 0.1, 0.0])
    ring = cylinder.for_style(1)[0]
    T_WH = T_WO @ ring.T_OH                                  # the hand at a style-1 target
    palm_first = TargetChooser(cylinder)
    assert set(palm_first.styles) == {2}
    assert palm_first.styles[palm_first.choose(T_WO, T_WH).index] == 2
    nearest = TargetChooser(cylinder, LookupConfig(palm_first=False))
    assert set(nearest.styles) == {1, 2, 3}
    choice = nearest.choose(T_WO, T_WH)
    assert nearest.styles[choice.index] == 1
    np.testing.assert_allclose(nearest.target(choice, T_WO), T_WH, atol=1e-12)
    no_palm = TargetChooser(cylinder, LookupConfig(styles=[1, 3]))
    assert set(no_palm.styles) == {1, 3}
    assert no_palm.styles[no_palm.choose(T_WO, T_WH).index] == 1
