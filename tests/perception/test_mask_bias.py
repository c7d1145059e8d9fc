"""Masks a little wrong (issue 20's part 2): the masks' bias fitted with the pose on
correspondence lines (``estimator.mask_bias``), on Drake's rendered label masks grown,
shrunk or shifted as bench_segmentation_bias does."""

import cv2
import numpy as np
import pytest

from drake_grasp.cga import from_matrix
from drake_grasp.fields import check
from drake_grasp.objects import make_object
from drake_grasp.perception import (EstimatorConfig, PoseEstimator, StereoRigParams,
                                    segment_by_label)
from drake_grasp.perception.estimation.lines import MaskBias
from drake_grasp.perception.poses import perturb, random_pose_in_view
from drake_grasp.perception.render import StereoRenderer

RIG = StereoRigParams()


def grown(masks, pixels):
    """Both masks grown (pixels > 0) or shrunk by |pixels|, the same in every direction:
    the pixels whose centres are within |pixels| of the mask (Euclidean distance)
    joined to it, or those within it of the background taken out."""
    out = []
    for mask in masks:
        if pixels > 0:
            out.append(mask | (cv2.distanceTransform((~mask).astype(np.uint8), cv2.DIST_L2,
                                                     5) <= pixels))
        else:
            out.append(mask & (cv2.distanceTransform(mask.astype(np.uint8), cv2.DIST_L2,
                                                     5) > -pixels))
    return tuple(out)


def right_shifted(masks):
    """The right mask one pixel along +u."""
    left, right = masks
    shifted = np.zeros_like(right)
    shifted[:, 1:] = right[:, :-1]
    return left, shifted


def scenes(kind, seed, count):
    """``count`` seeded poses of ``kind`` in view: (object, T_WO, label masks, a prior
    1 cm and 5 degrees off)."""
    obj = make_object(kind)
    renderer = StereoRenderer(obj, RIG)
    rng = np.random.default_rng(seed)
    model = PoseEstimator(obj, RIG).model
    for _ in range(count):
        T_WO = random_pose_in_view(rng, model, RIG)
        images = renderer.render(T_WO, color=False)
        masks = (segment_by_label(images.label_left, images.object_label),
                 segment_by_label(images.label_right, images.object_label))
        yield obj, T_WO, masks, perturb(rng, T_WO)


def errors(obj, estimate, T_WO):
    rotation, translation = obj.symmetry.difference(estimate.T_WO, T_WO)
    return float(np.degrees(rotation)), 1e3 * translation


@pytest.mark.parametrize("kind", ["cylinder", "bottle"])
@pytest.mark.parametrize("pixels", [2, -2])
def test_a_grown_or_shrunk_mask_is_tracked_with_its_offset(kind, pixels):
    """Masks grown or shrunk by 2 px: with ``mask_bias: offset`` the tracked pose is found
    within 2 mm and 0.5 degrees and the offset fitted is within 0.5 px of 2 (the pixel
    centres within 2 px of the outline move it by 1.5-2 px, by the edge's angle); without
    it the fit is refused (a silhouette too large reads as an object too near, which the
    stereo disparity contradicts)."""
    offset_model = None
    for obj, T_WO, masks, prior in scenes(kind, 21, 2):
        if offset_model is None:
            offset_model = PoseEstimator(obj, RIG, EstimatorConfig(mask_bias="offset"))
            plain = PoseEstimator(obj, RIG)
        biased = grown(masks, pixels)
        estimate = offset_model.estimate(*biased, initial=prior)
        assert estimate.found, estimate.reason
        degrees, mm = errors(obj, estimate, T_WO)
        assert degrees <= 0.5 and mm <= 2.0, (degrees, mm)
        assert set(estimate.mask_bias) == {"offset", "grid"}
        assert abs(abs(estimate.mask_bias["offset"]) - 2.0) <= 0.5, estimate.mask_bias
        assert np.sign(estimate.mask_bias["offset"]) == np.sign(pixels)
        assert not plain.estimate(*biased, initial=prior).found


def test_a_shifted_right_mask_is_a_disparity_error_the_shift_model_reads():
    """The right mask shifted by 1 px: ``shift`` fits it (1 px to 0.15) with the pose
    within 2 mm and 0.5 degrees; ``offset`` reads it as depth instead, more than 2 mm off
    (one view cannot tell a disparity error from an offset and a distance); and ``offset
    or shift`` keeps the shift's fit."""
    for obj, T_WO, masks, prior in scenes("cylinder", 22, 2):
        shifted = right_shifted(masks)
        fits = {model: PoseEstimator(obj, RIG, EstimatorConfig(mask_bias=model)).estimate(
            *shifted, initial=prior) for model in ("shift", "offset", "offset or shift")}
        assert fits["shift"].found, fits["shift"].reason
        assert abs(fits["shift"].mask_bias["shift"] - 1.0) <= 0.15, fits["shift"].mask_bias
        degrees, mm = errors(obj, fits["shift"], T_WO)
        assert degrees <= 0.5 and mm <= 2.0, (degrees, mm)
        assert errors(obj, fits["offset"], T_WO)[1] > 2.0
        assert set(fits["offset or shift"].mask_bias) == {"shift"}
        np.testing.assert_allclose(fits["offset or shift"].T_WO, fits["shift"].T_WO)


def test_a_cold_start_on_grown_masks_is_refitted_with_the_offset():
    """No prior and masks grown by 2 px: the contour fit alone refuses its pose; with
    ``mask_bias: offset or shift`` the cold start's poses are refitted with the bias and
    the estimate is found within 2 mm and 0.5 degrees, its offset fitted."""
    obj, T_WO, masks, _ = next(scenes("cylinder", 23, 1))
    biased = grown(masks, 2)
    assert not PoseEstimator(obj, RIG).estimate(*biased).found
    estimate = PoseEstimator(obj, RIG, EstimatorConfig(mask_bias="offset or shift")
                             ).estimate(*biased)
    assert estimate.found, estimate.reason
    degrees, mm = errors(obj, estimate, T_WO)
    assert degrees <= 0.5 and mm <= 2.0, (degrees, mm)
    assert set(estimate.mask_bias) == {"offset", "grid"}


def test_exact_masks_fit_no_bias():
    """On exact masks every model fits a bias of a few tenths of a pixel at most (a
    binary outline's quantisation), and the pose as well as without one."""
    for obj, T_WO, masks, prior in scenes("box", 24, 2):
        for model in ("offset", "shift", "offset or shift"):
            estimate = PoseEstimator(obj, RIG, EstimatorConfig(mask_bias=model)).estimate(
                *masks, initial=prior)
            assert estimate.found, (model, estimate.reason)
            assert all(abs(value) < 0.3 for value in estimate.mask_bias.values()), (
                model, estimate.mask_bias)
            degrees, mm = errors(obj, estimate, T_WO)
            assert degrees <= 0.5 and mm <= 1.0, (model, degrees, mm)


def test_a_bias_value_is_held_within_its_limit():
    config = EstimatorConfig(mask_offset_px=3.0, mask_shift_px=1.5)
    bias = MaskBias.none(("offset", "shift")).stepped(np.array([5.0, -4.0]), config)
    assert bias.as_dict() == {"offset": 3.0, "shift": -1.5}


def test_the_spread_is_marginal_over_the_bias(monkeypatch):
    """A bias column that correlates with the pose's columns widens the predicted spread;
    the spread is never narrower with a bias than without."""
    obj = make_object("sphere")
    estimator = PoseEstimator(obj, RIG)
    assessor = estimator.assessor
    monkeypatch.setattr(assessor.solver, "symmetry_twists", lambda M: [])
    rng = np.random.default_rng(3)
    rows = rng.normal(size=(200, 6))
    correlated = rows[:, 5:] + 0.1 * rng.normal(size=(200, 1))
    M = from_matrix(np.eye(4))
    alone = assessor.spread(M, rows)
    with_bias = assessor.spread(M, np.hstack([rows, correlated]))
    assert with_bias[0] >= alone[0] - 1e-12 and with_bias[1] > 2 * alone[1]


def test_an_unknown_bias_model_names_the_field():
    with pytest.raises(ValueError, match="mask_bias"):
        check(EstimatorConfig(mask_bias="both"), "estimator")


def test_the_bias_columns_are_how_far_the_line_centres_move_along_the_normals():
    """MaskBias.columns (the bias's Jacobian rows) against MaskBias.moved: the centres'
    motion along their normals is columns @ values; the grid term is cos 4θ (1 along
    the axes, -1 on the diagonals); the shift moves only the right camera's."""
    rng = np.random.default_rng(0)
    angle = rng.uniform(-np.pi, np.pi, 50)
    nu, nv = np.cos(angle), np.sin(angle)
    camera = rng.integers(0, 2, 50)
    u, v = rng.uniform(0, 640, 50), rng.uniform(0, 480, 50)
    bias = MaskBias(("offset", "grid", "shift"), np.array([1.3, -0.4, 0.7]))
    moved_u, moved_v = bias.moved(u, v, nu, nv, camera)
    columns = bias.columns(camera, nu, nv)
    np.testing.assert_allclose((moved_u - u) * nu + (moved_v - v) * nv,
                               columns @ bias.values, atol=1e-12)
    np.testing.assert_allclose(columns[:, 1], np.cos(4 * angle), atol=1e-12)
    left = camera == 0
    np.testing.assert_allclose(moved_u[left] - u[left], (1.3 - 0.4 * np.cos(4 * angle[left]))
                               * nu[left], atol=1e-12)
