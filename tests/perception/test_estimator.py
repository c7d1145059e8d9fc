"""The stereo pose estimator against Drake's renderings (the ground truth)."""

import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from drake_grasp.objects import make_object
from drake_grasp.perception import (EstimatorConfig, PoseEstimator, StereoRigParams,
                                    segment_by_color, segment_by_label)
from drake_grasp.perception.poses import perturb, random_pose_in_view
from drake_grasp.perception.render import StereoRenderer

from .scenes import cylinder_behind_a_bar

RIG = StereoRigParams()


@pytest.fixture(scope="module", params=["cylinder", "box", "bottle"])
def scene(request):
    obj = make_object(request.param)
    return obj, StereoRenderer(obj, RIG), PoseEstimator(obj, RIG)


def errors(obj, X_est, X_true):
    rotation, translation = obj.symmetry.difference(X_est, X_true)
    return np.degrees(rotation), 1e3 * translation


def label_masks(images):
    return (segment_by_label(images.label_left, images.object_label),
            segment_by_label(images.label_right, images.object_label))


def test_label_and_colour_masks_give_the_pose_at_five_random_poses(scene):
    """Issue 6: label masks within 0.5 deg and 2 mm, colour masks within 1 deg and 3 mm."""
    obj, renderer, estimator = scene
    rng = np.random.default_rng(6)
    for _ in range(5):
        T_WO = random_pose_in_view(rng, estimator.model, RIG)
        images = renderer.render(T_WO)
        label = estimator.estimate(*label_masks(images))
        colour = estimator.estimate(segment_by_color(images.color_left),
                                    segment_by_color(images.color_right))
        assert label.found and colour.found, (label.reason, colour.reason)
        rotation, translation = errors(obj, label.T_WO, T_WO)
        assert rotation <= 0.5 and translation <= 2.0, (rotation, translation)
        rotation, translation = errors(obj, colour.T_WO, T_WO)
        assert rotation <= 1.0 and translation <= 3.0, (rotation, translation)
        assert label.confidence > 0.9 and label.residual_px < 0.5


def test_tracking_from_a_perturbed_pose_converges_in_few_iterations(scene):
    obj, renderer, estimator = scene
    rng = np.random.default_rng(7)
    T_WO = random_pose_in_view(rng, estimator.model, RIG)
    masks = label_masks(renderer.render(T_WO, color=False))
    cold = estimator.estimate(*masks)
    tracked = estimator.estimate(*masks, initial=perturb(rng, T_WO))
    assert tracked.found
    rotation, translation = errors(obj, tracked.T_WO, T_WO)
    assert rotation <= 0.5 and translation <= 2.0
    assert tracked.iterations < cold.iterations / 3, (tracked.iterations, cold.iterations)


def test_a_moving_rig_sees_a_still_object_where_it_is():
    """The rig's pose comes in with the images; the world-frame estimate stays put."""
    obj = make_object("cylinder")
    renderer, estimator = StereoRenderer(obj, RIG), PoseEstimator(obj, RIG)
    T_WO = np.eye(4)
    T_WO[:3, 3] = [0.02, 0.15, 0.0]
    previous = None
    for k, angle in enumerate(np.radians([-8.0, -3.0, 2.0, 7.0])):
        T_WR = RIG.T_WR.copy()
        T_WR[:3, :3] = Rotation.from_rotvec([0.0, 0.0, angle]).as_matrix() @ T_WR[:3, :3]
        T_WR[:3, 3] += [0.03 * k, 0.0, -0.01 * k]
        masks = label_masks(renderer.render(T_WO, T_WR, color=False))
        previous = estimator.estimate(*masks, initial=previous, T_WR=T_WR)
        assert previous.found, previous.reason
        assert errors(obj, previous.T_WO, T_WO)[1] <= 2.0


def hidden_outline_fraction(unoccluded, occluded, occluder_labels):
    """The fraction of the object's mask outline (both cameras) behind an occluder."""
    hidden = total = 0
    for side in ("left", "right"):
        mask = segment_by_label(getattr(unoccluded, f"label_{side}"), unoccluded.object_label)
        outline = mask & ~cv2.erode(mask.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
        cover = np.isin(getattr(occluded, f"label_{side}"), occluder_labels)
        hidden += np.count_nonzero(outline & cover)
        total += np.count_nonzero(outline)
    return hidden / total


def test_a_finger_hiding_40_percent_of_the_outline_leaves_the_pose_accurate():
    # A bar 26 mm wide, about a Barrett finger link's width.
    obj, T_WO, renderer, images, occluders = cylinder_behind_a_bar(
        RIG, (0.026, 0.2, 0.026), sideways=0.015)
    hidden = hidden_outline_fraction(StereoRenderer(obj, RIG).render(T_WO), images,
                                     renderer.occluder_labels)
    assert hidden >= 0.40, hidden
    estimator = PoseEstimator(obj, RIG)
    estimate = estimator.estimate(*label_masks(images), occluders=occluders)
    assert estimate.found, estimate.reason
    rotation, translation = errors(obj, estimate.T_WO, T_WO)
    assert rotation <= 1.0 and translation <= 3.0, (hidden, rotation, translation)
    # Without being told about the finger, the fit is not trusted rather than wrong
    # (measured: 5.2 px RMS, 72% of the outline unexplained).
    blind = estimator.estimate(*label_masks(images))
    assert not blind.found and "poor fit" in blind.reason, blind.reason


def test_an_object_hidden_near_its_prior_is_not_searched_for():
    """A bar hiding most of the object's outline: the tracked fit is refused as too
    occluded and is the answer (search_hidden off, the default), in a few steps; with
    search_hidden on, the contour fit and a cold start run too, and see no more of it."""
    obj, T_WO, _, images, occluders = cylinder_behind_a_bar(RIG, (0.055, 0.2, 0.026),
                                                            sideways=0.015)
    masks = label_masks(images)
    tracked = PoseEstimator(obj, RIG).estimate(*masks, initial=T_WO, occluders=occluders)
    assert not tracked.found and tracked.reason.startswith("object too occluded"), (
        tracked.reason)
    searched = PoseEstimator(obj, RIG, EstimatorConfig(search_hidden=True)).estimate(
        *masks, initial=T_WO, occluders=occluders)
    assert not searched.found
    assert tracked.iterations < 30 < searched.iterations, (tracked.iterations,
                                                           searched.iterations)


def test_a_finger_across_the_object_cuts_its_colour_mask_but_not_the_pose():
    """A bar across the middle leaves two pieces of colour mask: keeping the largest
    alone drops half the object (never a confident wrong pose), keeping both gives it."""
    obj, T_WO, _, images, occluders = cylinder_behind_a_bar(RIG, (0.04, 0.2, 0.026),
                                                            across=True)
    estimator = PoseEstimator(obj, RIG)
    largest = estimator.estimate(segment_by_color(images.color_left),
                                 segment_by_color(images.color_right), occluders=occluders)
    assert not largest.found or max(errors(obj, largest.T_WO, T_WO)) <= 3.0
    pieces = estimator.estimate(segment_by_color(images.color_left, min_area=30),
                                segment_by_color(images.color_right, min_area=30),
                                occluders=occluders)
    assert pieces.found, pieces.reason
    rotation, translation = errors(obj, pieces.T_WO, T_WO)
    assert rotation <= 1.0 and translation <= 3.0


@pytest.mark.parametrize("mask_bias", ["none", "offset or shift"])
@pytest.mark.parametrize("kind", ["bottle", "cup"])
def test_solids_seen_end_on_are_never_a_confident_wrong_pose(kind, mask_bias):
    """Along its axis a bottle's outline is the same either way round: the estimate is
    right, or flagged (ambiguous, degenerate or a poor fit); also when the cold start's
    poses are refitted with the masks' bias."""
    obj = make_object(kind)
    renderer = StereoRenderer(obj, RIG)
    estimator = PoseEstimator(obj, RIG, EstimatorConfig(mask_bias=mask_bias))
    found = 0
    for turned in (False, True):
        for tilt in (0.0, 3.0, 8.0):
            R_RO = Rotation.from_rotvec([np.radians(tilt), 0.0, 0.0]).as_matrix()
            if not turned:
                R_RO = R_RO @ np.diag([1.0, -1.0, -1.0])     # the top towards the cameras
            T_RO = np.eye(4)
            T_RO[:3, :3] = R_RO
            T_RO[:3, 3] = [0.05, 0.0, 0.5] - R_RO @ estimator.model.center
            T_WO = RIG.T_WR @ T_RO
            estimate = estimator.estimate(*label_masks(renderer.render(T_WO, color=False)))
            if estimate.found:
                found += 1
                rotation, translation = errors(obj, estimate.T_WO, T_WO)
                assert rotation <= 1.0 and translation <= 3.0, (turned, tilt, rotation)
            else:
                assert estimate.reason
    assert found >= 3


def test_no_object_in_view_is_not_found():
    obj = make_object("box")
    renderer, estimator = StereoRenderer(obj, RIG), PoseEstimator(obj, RIG)
    behind = RIG.T_WR.copy()
    behind[:3, 3] -= 0.5 * RIG.T_WR[:3, 2]               # half a metre behind the rig
    estimate = estimator.estimate(*label_masks(renderer.render(behind, color=False)))
    assert not estimate.found and "no object in the left mask" in estimate.reason
    empty = np.zeros((RIG.height, RIG.width), dtype=bool)
    assert not estimator.estimate(empty, empty).found


def test_an_object_half_out_of_view_is_never_a_confident_wrong_pose():
    obj = make_object("cylinder")
    renderer, estimator = StereoRenderer(obj, RIG), PoseEstimator(obj, RIG)
    rng = np.random.default_rng(8)
    seen = []
    for shift in (0.20, 0.24, 0.27, 0.30):                  # sliding out past the left edge
        T_WO = RIG.T_WR.copy()
        T_WO[:3, 3] += 0.55 * RIG.T_WR[:3, 2] - shift * RIG.T_WR[:3, 0]
        T_WO[:3, :3] = Rotation.random(random_state=rng).as_matrix()
        masks = label_masks(renderer.render(T_WO, color=False))
        estimate = estimator.estimate(*masks)
        if estimate.found:
            rotation, translation = errors(obj, estimate.T_WO, T_WO)
            assert rotation <= 2.0 and translation <= 5.0, (shift, rotation, translation)
        else:
            assert estimate.reason
        seen.append((estimate.found, estimate.visible_fraction, masks[1][:, 0].any()))
    # Cut by the border (about 30% of the outline outside) and still right; then gone.
    assert any(found and visible < 0.8 and cut for found, visible, cut in seen), seen
    assert not seen[-1][0]


def test_masks_that_do_not_match_the_rig_are_refused():
    estimator = PoseEstimator(make_object("cylinder"), RIG)
    empty = np.zeros((480, 640), bool)
    with pytest.raises(ValueError, match=r"left mask must be \(480, 640\)"):
        estimator.estimate(np.zeros((10, 10), bool), empty)
    with pytest.raises(ValueError, match="right mask must be boolean.*segment_by_label first"):
        estimator.estimate(empty, np.full((480, 640), 7, np.int16))
    with pytest.raises(ValueError, match="occluders must be a \\(left, right\\) pair"):
        estimator.estimate(empty, empty, occluders=None)
    with pytest.raises(ValueError, match="T_WR must be a finite rigid transform"):
        estimator.estimate(empty, empty, T_WR=np.full((4, 4), np.nan))
    with pytest.raises(ValueError, match=r"estimator.min_pixels must be an integer >= 1 px; "
                                         r"got 0.5"):
        PoseEstimator(make_object("cylinder"), RIG, EstimatorConfig(min_pixels=0.5))
    with pytest.raises(ValueError, match=r"estimator.min_confidence must be in \[0, 1\]"):
        PoseEstimator(make_object("cylinder"), RIG, EstimatorConfig(min_confidence=2.0))
