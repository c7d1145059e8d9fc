"""Masks a little wrong (issue 20's part 2): the masks' bias fitted with the pose on
correspondence lines (``estimator.mask_bias``), on Drake's rendered label masks grown,
shrunk or shifted as bench_segmentation_bias does."""

from dataclasses import fields

import cv2
import numpy as np
import pytest

from drake_grasp.cga import from_matrix
from drake_grasp.fields import check
from drake_grasp.objects import make_object
from drake_grasp.perception import (EstimatorConfig, PoseEstimator, StereoRigParams,
                                    segment_by_label)
from drake_grasp.perception.estimation.lines import BIAS_MODELS, Cameras, MaskBias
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
    bias = MaskBias.zero(("offset", "shift")).stepped(np.array([5.0, -4.0]), config)
    assert bias.as_dict() == {"offset": 3.0, "shift": -1.5}


def test_the_spread_is_marginal_over_the_bias(monkeypatch):
    """A bias column that correlates with a translation column widens that translation's
    predicted spread (here tenfold: the column is that translation's to a tenth)."""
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
    assert with_bias[1] > 2 * alone[1]


def test_an_unknown_bias_model_names_the_field():
    with pytest.raises(ValueError, match="mask_bias"):
        check(EstimatorConfig(mask_bias="both"), "estimator")


@pytest.mark.parametrize("names", [("offset", "grid"), ("shift",)])
def test_the_bias_columns_move_the_residuals_as_the_bias_does(names, monkeypatch):
    """The lines' Jacobian in the bias against the change of their residuals when the
    bias changes a little, on a rendered cylinder's masks smoothed by a Gaussian of 2 px
    (so that a crossing moves smoothly), the points and lines the same (the corner test,
    whose reach grows with the offset, is off): the crossing stays where it is in the
    image while the line's centre moves along its normal by the column's amount. The
    grid column is cos 4θ of the normal's angle."""
    monkeypatch.setattr(MaskBias, "at_corners", lambda self, u, *rest: np.zeros(len(u), bool))
    obj, T_WO, masks, _ = next(scenes("cylinder", 25, 1))
    estimator = PoseEstimator(obj, RIG)
    smooth = [cv2.GaussianBlur(m.astype(np.float32), (0, 0), 2.0) for m in masks]
    cameras = Cameras(np.stack(smooth), None)
    M = from_matrix(np.linalg.inv(RIG.T_WR) @ T_WO)
    base = MaskBias(names, np.full(len(names), 0.3))
    fit = estimator.lines.evaluate(M, cameras, 5.0, finest=False, bias=base)
    _, _, normals = fit.in_image
    nu, nv = normals[fit.crossed, 0], normals[fit.crossed, 1]
    if "grid" in names:
        np.testing.assert_allclose(fit.bias_rows[:, 1], np.cos(4 * np.arctan2(nv, nu)),
                                   atol=1e-9)
    for k in range(len(names)):
        step = np.zeros(len(names))
        step[k] = 0.05
        moved = estimator.lines.evaluate(M, cameras, 5.0, finest=False,
                                         bias=MaskBias(names, base.values + step))
        same, here, there = np.intersect1d(fit.crossed, moved.crossed, return_indices=True)
        assert len(same) > 0.9 * len(fit.crossed)
        change = moved.residuals[there] - fit.residuals[here]
        predicted = fit.bias_rows[here, k] * 0.05
        # The shift also slides a centre along the outline (by nv of it), which moves the
        # crossing where the line meets the outline aslant (a cap's rim), as the pose's
        # rows do (test_lines.py): the rows hold for nine lines in ten, and on the whole.
        if "shift" not in names:
            np.testing.assert_allclose(change, predicted, atol=2e-3)
        assert np.mean(np.abs(change - predicted) <= 2e-3) >= 0.9
        assert abs(np.sum(change * predicted) / np.sum(predicted**2) - 1.0) < 0.03
        assert np.abs(predicted).max() > 0.02            # the bias moves something


def test_points_at_a_corner_of_the_outline_are_left_out_with_an_offset():
    """A square's outline, a point every pixel with its outward normal: with an offset of
    2 px the points within 2 x 2 + 1 px of a corner are at it, those farther along an
    edge are not; without an offset none is."""
    side = np.arange(0.0, 40.0)
    u = np.concatenate([side, np.full(40, 40.0), side, np.zeros(40)])
    v = np.concatenate([np.zeros(40), side, np.full(40, 40.0), side])
    du = np.concatenate([np.zeros(40), np.ones(40), np.zeros(40), -np.ones(40)])
    dv = np.concatenate([-np.ones(40), np.zeros(40), np.ones(40), np.zeros(40)])
    camera = np.zeros(160, dtype=int)
    at = MaskBias(("offset", "grid"), np.array([2.0, 0.0])).at_corners(u, v, du, dv, camera)
    corner_distance = np.minimum.reduce([np.hypot(u - cu, v - cv) for cu, cv in
                                         ((0, 0), (40, 0), (0, 40), (40, 40))])
    assert at[corner_distance <= 3.0].all()
    assert not at[corner_distance > 5.0].any()
    assert not MaskBias(("shift",), np.array([1.0])).at_corners(u, v, du, dv, camera).any()


def test_every_mask_bias_choice_has_its_models():
    options = {item.name: item for item in fields(EstimatorConfig)}["mask_bias"]
    assert set(BIAS_MODELS) == set(options.metadata["options"])
