"""Tracking on correspondence lines: the crossings on synthetic masks, the Jacobian
against finite differences, and the tracker against Drake's renderings."""

import cv2
import numpy as np
import pytest
from scipy.ndimage import map_coordinates

from drake_grasp.cga import from_matrix, to_matrix, twist_motor
from drake_grasp.objects import make_object
from drake_grasp.perception import (EstimatorConfig, PoseEstimator, StereoRigParams,
                                    segment_by_label)
from drake_grasp.perception.estimation.lines import (Cameras, _line_terms, _revisited,
                                                     crossings)
from drake_grasp.perception.estimation.views import checked_masks
from drake_grasp.perception.poses import perturb, random_pose_in_view
from drake_grasp.perception.render import StereoRenderer

RIG = StereoRigParams()


def label_masks(images):
    return (segment_by_label(images.label_left, images.object_label),
            segment_by_label(images.label_right, images.object_label))


def test_a_crossing_is_where_the_bilinear_mask_is_one_half():
    """On a disc's mask, lines through points near its rim, in random directions
    outwards, cross the bilinear profile's level ½ (SciPy's linear interpolation, to
    5e-3, which is as many pixels: the profile rises by about 1 a pixel across the
    outline), and within a pixel of the true circle (a binary mask's quantisation)."""
    h, w = 120, 160
    v, u = np.mgrid[0:h, 0:w]
    radius, centre = 37.3, np.array([80.4, 60.2])
    mask = ((u - centre[0]) ** 2 + (v - centre[1]) ** 2 <= radius**2)[None]
    rng = np.random.default_rng(0)
    angle = rng.uniform(0, 2 * np.pi, 300)
    outward = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    tilt = rng.uniform(-0.5, 0.5, 300)                 # lines up to 29 deg off the normal
    direction = np.stack([np.cos(angle + tilt), np.sin(angle + tilt)], axis=1)
    start = centre + (radius + rng.uniform(-4, 4, 300))[:, None] * outward
    found, edge = crossings(mask.view(np.uint8), start[:, 0], start[:, 1], direction[:, 0],
                            direction[:, 1], np.zeros(300, dtype=np.intp), 8.0)
    assert len(found) == 300
    at = start[found] + edge[:, None] * direction[found]
    value = map_coordinates(mask[0].astype(float), [at[:, 1], at[:, 0]], order=1)
    np.testing.assert_allclose(value, 0.5, atol=5e-3)
    assert np.all(np.abs(np.linalg.norm(at - centre, axis=1) - radius) < 1.0)


def test_a_line_that_meets_no_outline_going_out_is_not_found():
    """Deep inside, far outside, and across the outline the wrong way (from outside in):
    no crossing; the same line the right way round has one."""
    mask = np.zeros((1, 40, 40), dtype=np.uint8)
    mask[0, 10:30, 10:30] = 1
    found, _ = crossings(mask, np.array([20.0, 3.0, 29.6]), np.array([20.0, 3.0, 20.0]),
                         np.array([1.0, 1.0, -1.0]), np.array([0.0, 0.0, 0.0]),
                         np.zeros(3, dtype=np.intp), 4.0)
    assert found.size == 0
    found, edge = crossings(mask, np.array([29.6]), np.array([20.0]), np.array([1.0]),
                            np.array([0.0]), np.zeros(1, dtype=np.intp), 4.0)
    assert found.tolist() == [0] and abs(edge[0] - (29.5 - 29.6)) < 0.01


def seeded_view(renderer, estimator, seed):
    """(rng, T_WO, the checked label masks, their hidden pixels) of a seeded pose in
    view; the rng goes on from the pose."""
    rng = np.random.default_rng(seed)
    T_WO = random_pose_in_view(rng, estimator.model, RIG)
    masks, hidden, _ = checked_masks(RIG, label_masks(renderer.render(T_WO, color=False)),
                                     (None, None), 50, 3)
    return rng, T_WO, masks, hidden


@pytest.fixture(scope="module")
def cylinder():
    obj = make_object("cylinder")
    renderer = StereoRenderer(obj, RIG)
    return obj, renderer, PoseEstimator(obj, RIG)


def test_the_lines_jacobian_moves_the_residuals_as_the_pose_does(cylinder):
    """rows · ξ against the change of the residuals under a small twist ξ, on the
    viewpoints' outline (the same points at both poses). The masks are smoothed (a
    Gaussian of 2 px) so that the residual is a smooth function of the pose: on a binary
    mask the crossing's staircase moves it by up to half a pixel as a line slides along
    the outline. The rows take a line as square to the mask's outline; where it crosses
    a little aslant, a point's slide along the outline moves the crossing too, by a few
    per cent of the slide (a missing factor or a wrong sign would be all of it)."""
    obj, renderer, estimator = cylinder
    rng = np.random.default_rng(1)
    T_WO = random_pose_in_view(rng, estimator.model, RIG)
    masks = label_masks(renderer.render(T_WO, color=False))
    cameras = Cameras(np.stack([cv2.GaussianBlur(m.astype(float), (0, 0), 2.0)
                                for m in masks]), None)
    M = from_matrix(np.linalg.inv(RIG.T_WR) @ T_WO)
    tracker = estimator.lines
    base = tracker.evaluate(M, cameras, 8.0, finest=False, exact=False)
    twist = np.array([3e-4, -2e-4, 2e-4, 1e-4, -1.5e-4, 1e-4])
    moved = tracker.evaluate(twist_motor(twist) * M, cameras, 8.0, finest=False,
                             exact=False)
    assert moved.lines == base.lines                   # the same points, all in the images
    common, here, there = np.intersect1d(base.crossed, moved.crossed, return_indices=True)
    assert len(common) > 300
    predicted = base.rows[here] @ twist
    change = moved.residuals[there] - base.residuals[here]
    assert np.percentile(np.abs(predicted), 90) > 0.1     # the twist moves the points
    error = np.abs(change - predicted) / np.abs(predicted).max()
    assert np.median(error) < 0.04 and np.percentile(error, 95) < 0.12, (
        np.median(error), np.percentile(error, 95))
    assert np.corrcoef(change, predicted)[0, 1] > 0.998


@pytest.mark.parametrize("kind", ["cylinder", "box", "bottle"])
def test_lines_track_a_perturbed_pose_as_the_contour_fit_does(kind):
    """From the truth perturbed by 1 cm and 5 degrees (bench_pose's tracking set), the
    lines alone find the pose, and their own verdict trusts it: within 0.3 deg and
    0.6 mm at seeded poses, and no farther from the truth than the contour fit's from
    the same start plus 0.2 deg and 0.3 mm."""
    obj = make_object(kind)
    renderer = StereoRenderer(obj, RIG)
    lines = PoseEstimator(obj, RIG)
    contour = PoseEstimator(obj, RIG, EstimatorConfig(tracker="outline"))
    rng = np.random.default_rng(11)
    for _ in range(3):
        T_WO = random_pose_in_view(rng, lines.model, RIG)
        masks = label_masks(renderer.render(T_WO, color=False))
        start = perturb(rng, T_WO)
        checked, hidden, _ = checked_masks(RIG, masks, (None, None), 50, 3)
        M, fit, steps = lines.lines.track(from_matrix(np.linalg.inv(RIG.T_WR) @ start),
                                          checked, hidden)
        tracked = lines.assessor.assess_lines(M, fit, checked, hidden, RIG.T_WR, steps)
        assert tracked.found, tracked.reason
        rotation, translation = obj.symmetry.difference(tracked.T_WO, T_WO)
        fitted = contour.estimate(*masks, initial=start)
        theirs = obj.symmetry.difference(fitted.T_WO, T_WO)
        assert np.degrees(rotation) < 0.3 and 1e3 * translation < 0.6, (
            np.degrees(rotation), 1e3 * translation)
        assert rotation < theirs[0] + np.radians(0.2) and translation < theirs[1] + 3e-4


def test_a_prior_the_lines_cannot_follow_falls_back_to_the_contour_fit(cylinder):
    """A prior 6 cm off: the lines' verdict refuses their fit, and the estimate is the
    contour fit's or the cold start's, found and accurate."""
    obj, renderer, estimator = cylinder
    rng = np.random.default_rng(2)
    T_WO = random_pose_in_view(rng, estimator.model, RIG)
    masks = label_masks(renderer.render(T_WO, color=False))
    prior = T_WO.copy()
    prior[:3, 3] += [0.06, 0.0, 0.0]
    checked, hidden, _ = checked_masks(RIG, masks, (None, None), 50, 3)
    M = from_matrix(np.linalg.inv(RIG.T_WR) @ prior)
    tracked, fit, steps = estimator.lines.track(M, checked, hidden)
    verdict = estimator.assessor.assess_lines(tracked, fit, checked, hidden, RIG.T_WR, steps)
    assert not verdict.found
    estimate = estimator.estimate(*masks, initial=prior)
    assert estimate.found
    rotation, translation = obj.symmetry.difference(estimate.T_WO, T_WO)
    assert np.degrees(rotation) < 0.5 and 1e3 * translation < 2.0


def test_hidden_pixels_take_their_lines_out(cylinder):
    obj, renderer, estimator = cylinder
    _, T_WO, masks, _ = seeded_view(renderer, estimator, 4)
    M = from_matrix(np.linalg.inv(RIG.T_WR) @ T_WO)
    clear = estimator.lines.evaluate(M, Cameras.of(masks, [None, None]), 5.0)
    cover = np.zeros_like(masks[0])
    cover[:, : RIG.width // 2 + 20] = True                # the left half, and a little more
    hidden = estimator.lines.evaluate(M, Cameras.of(masks, [cover, None]), 5.0)
    assert hidden.occluded > 0
    assert hidden.lines + hidden.occluded == clear.lines
    _, uv, _ = hidden.in_image
    assert not np.any(cover[np.round(uv[hidden.in_image[0] == 0, 1]).astype(int),
                            np.round(uv[hidden.in_image[0] == 0, 0]).astype(int)])


def test_the_finest_lines_add_the_pixels_on_the_wrong_side_of_the_outline(cylinder):
    """The finest lines' mask-side terms against their definition, in numpy: the pixel
    centres (rounded) half a pixel in and half a pixel out from each crossing, with a
    side (+1 in the mask, -1 out) whose signed distance along the line, side × n · (p -
    c), is above 0, count by consistency_weight times it, those in first, with the
    line's rows times -weight × side; a coarser scale has none of them."""
    obj, renderer, estimator = cylinder
    rng, T_WO, masks, hidden = seeded_view(renderer, estimator, 8)
    cameras = Cameras.of(masks, hidden)
    M = from_matrix(np.linalg.inv(RIG.T_WR) @ perturb(rng, T_WO, translation=0.001,
                                                     angle=np.radians(0.5)))
    fit = estimator.lines.evaluate(M, cameras, 5.0)
    camera, uv, normals = fit.in_image
    camera, uv, normals = camera[fit.crossed], uv[fit.crossed], normals[fit.crossed]
    edge = -fit.residuals
    weight = estimator.config.consistency_weight
    errors, rows = [fit.residuals], [fit.full_rows]
    for along in (-0.5, 0.5):
        at = uv + (edge + along)[:, None] * normals
        pixel = np.round(at).astype(int)
        side = np.where(cameras.masks[camera, pixel[:, 1], pixel[:, 0]] > 0, 1.0, -1.0)
        signed = side * np.sum((pixel - uv) * normals, axis=1)
        wrong = signed > 0
        errors.append(weight * signed[wrong])
        rows.append(-weight * side[wrong, None] * fit.full_rows[wrong])
    assert len(fit.errors) > len(fit.residuals)          # some pixels are on the wrong side
    np.testing.assert_allclose(fit.errors, np.concatenate(errors), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(fit.jacobian, np.concatenate(rows), rtol=1e-12, atol=1e-9)
    coarse = estimator.lines.evaluate(M, cameras, 5.0, finest=False)
    np.testing.assert_array_equal(coarse.errors, coarse.residuals)


def test_one_scale_fits_and_judges_on_the_same_outline(cylinder):
    """With line_scales 1 the only scale is the finest: it fits on the exact outline,
    and the fit it returns is of that outline."""
    obj, renderer, _ = cylinder
    estimator = PoseEstimator(obj, RIG, EstimatorConfig(line_scales=1, line_px=8.0))
    rng, T_WO, masks, hidden = seeded_view(renderer, estimator, 5)
    start = perturb(rng, T_WO, translation=0.002, angle=np.radians(1.0))
    M, fit, _ = estimator.lines.track(from_matrix(np.linalg.inv(RIG.T_WR) @ start),
                                      masks, hidden)
    again = estimator.lines.evaluate(M, Cameras.of(masks, hidden), 8.0)
    np.testing.assert_allclose(fit.residuals, again.residuals)
    rotation, translation = obj.symmetry.difference(RIG.T_WR @ to_matrix(M), T_WO)
    assert np.degrees(rotation) < 0.3 and 1e3 * translation < 0.6


def test_a_return_to_a_visited_pose_is_a_cycle(cylinder):
    """The finest scale's revisit test: a pose a hair (0.5 µm, well under
    line_settle_px) from one visited two steps back is a cycle from there on, and one
    from the last visited a cycle of that one alone; 0.2 mm off is new."""
    obj, renderer, estimator = cylinder
    rng, T_WO, masks, hidden = seeded_view(renderer, estimator, 6)
    cameras = Cameras.of(masks, hidden)
    tracker = estimator.lines
    settle = estimator.config.line_settle_px
    poses = [from_matrix(np.linalg.inv(RIG.T_WR) @ perturb(rng, T_WO, translation=0.001,
                                                         angle=np.radians(0.5)))
             for _ in range(2)]
    visited = [(M, tracker.evaluate(M, cameras, 5.0)) for M in poses]

    def moved(M, twist):
        M = twist_motor(twist) * M
        return M, tracker.evaluate(M, cameras, 5.0)

    near = moved(poses[0], [0, 0, 0, 5e-7, 0, 0])
    assert _revisited(visited, *near, settle) == visited
    assert _revisited(visited, *moved(poses[0], [0, 0, 0, 2e-4, 0, 0]), settle) is None
    assert _revisited(visited, *moved(poses[1], [0, 0, 0, 0, 5e-7, 0]), settle) == visited[1:]


def test_a_viewpoint_distance_inside_the_object_names_the_field():
    with pytest.raises(ValueError, match="estimator.viewpoint_distance must exceed"):
        PoseEstimator(make_object("box"), RIG, EstimatorConfig(viewpoint_distance=0.05))


def full_scan_crossings(masks, u, v, nu, nv, layer, half_length):
    """The crossings as a scan of each whole line would find them: every sample, then
    the 1/2-crossing (inside to outside) nearest the centre, the lower one of two as near;
    no refinement (the sample pair's index)."""
    step = max(1.0, half_length / 8)
    count = int(np.ceil(half_length / step))
    offsets = step * np.arange(-count, count + 1)
    su, sv = u[:, None] + offsets * nu[:, None], v[:, None] + offsets * nv[:, None]
    values = np.stack([map_coordinates(masks[k].astype(float), [sv[i], su[i]], order=1,
                                       mode="nearest") for i, k in enumerate(layer)])
    crossing = (values[:, :-1] >= 0.5) & (values[:, 1:] < 0.5)
    gap = np.where(crossing, np.abs(np.arange(2 * count) - (count - 0.5)), np.inf)
    found = np.flatnonzero(np.isfinite(gap.min(axis=1)))
    return found, np.argmin(gap[found], axis=1)


def test_the_nearest_crossing_is_the_full_scans_on_stripes():
    """Stripes 3-6 px wide cross most lines several times, and some lines sit midway
    between two crossings: the search from the centre outwards finds the crossing a full
    scan of the line would (its sample pair), and lies between that pair's samples."""
    h, w = 80, 120
    v, u = np.mgrid[0:h, 0:w]
    stripes = ((u // 3 + v // 6) % 2 == 0).astype(np.uint8)
    disc = ((u - 60.3) ** 2 + (v - 40.2) ** 2 < 400).astype(np.uint8)
    masks = np.stack([stripes, disc])
    rng = np.random.default_rng(3)
    n = 600
    angle = rng.uniform(0, 2 * np.pi, n)
    pu, pv = rng.uniform(10, w - 10, n), rng.uniform(10, h - 10, n)
    pu[:50] = np.floor(pu[:50]) + 0.5                    # midway between pixel centres
    layer = rng.integers(0, 2, n)
    for half in (2.5, 9.7, 20.0):
        found, edge = crossings(masks, pu, pv, np.cos(angle), np.sin(angle), layer, half)
        truth, pair = full_scan_crossings(masks, pu, pv, np.cos(angle), np.sin(angle),
                                          layer, half)
        np.testing.assert_array_equal(found, truth)
        step = max(1.0, half / 8)
        low = step * (pair - int(np.ceil(half / step)))
        assert np.all((edge >= low - 1e-9) & (edge <= low + step + 1e-9))


def test_lines_that_are_not_finite_or_on_no_mask_are_refused():
    masks = np.zeros((2, 20, 20), dtype=np.uint8)
    one = np.ones(1)
    with pytest.raises(ValueError, match="must be finite"):
        crossings(masks, np.array([np.nan]), one, one, 0 * one, np.zeros(1, np.intp), 4.0)
    with pytest.raises(ValueError, match="layer must index the 2 masks"):
        crossings(masks, one, one, one, 0 * one, np.array([2]), 4.0)


def test_a_line_through_no_number_samples_the_corner_not_stray_memory():
    """The line pass (which, unlike crossings, does not check its input) given a point
    at NaN samples the mask's corner pixel, within bounds, and finds no crossing there;
    the other lines are as they were."""
    mask = np.zeros((1, 40, 40), dtype=np.uint8)
    mask[0, 10:30, 10:30] = 1
    u, v = np.array([29.6, np.nan]), np.array([20.0, 20.0])
    one = np.ones((2, 3))
    found, edge, *_ = _line_terms(mask, u, v, np.array([1.0, 1.0]), np.zeros(2),
                                  np.zeros(2, dtype=np.intp), 4.0, one, one, np.ones(2),
                                  np.zeros((2, 0)), 1.0, 0.5)
    assert found.tolist() == [0] and abs(edge[0] - (29.5 - 29.6)) < 0.01


def test_a_point_on_the_cameras_plane_projects_to_no_pixel():
    """The pinhole projection of a point at depth 0 is not finite (inf, or nan for 0/0),
    as numpy's division makes it, with no error; and the lines leave it out (not in front
    of the camera)."""
    from drake_grasp.perception.estimation.lines import project_outline
    from drake_grasp.perception.estimation.views import project

    uv, _, _ = project(RIG, np.array([[0.1, 0.0, 0.0], [0.0, 0.0, 0.5]]), 0.0)
    assert not np.isfinite(uv[0]).any() and np.isfinite(uv[1]).all()
    seen = project_outline(np.array([[0.1, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]]), 1,
                           np.eye(4), RIG, 2.0)
    assert not seen.inside[0]
