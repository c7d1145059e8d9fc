"""The contour fit's residuals at one pose (:mod:`drake_grasp.perception.estimation.
residuals`): the samples a camera sees against the pinhole model in numpy, the Jacobian
against finite differences, and the mask's side against its definition."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial import cKDTree

from drake_grasp.cga import from_matrix, to_matrix, twist_motor
from drake_grasp.objects import make_object
from drake_grasp.perception import EstimatorConfig, StereoRigParams, segment_by_label
from drake_grasp.perception.estimation.residuals import FitOptions, OutlineResiduals
from drake_grasp.perception.estimation.views import views_of
from drake_grasp.perception.poses import perturb, random_pose_in_view
from drake_grasp.perception.render import StereoRenderer
from drake_grasp.perception.silhouette import SilhouetteModel

RIG = StereoRigParams()


@pytest.fixture(scope="module", params=["cylinder", "bottle"])
def scene(request):
    """(model, residuals, views with the left half of each image hidden, views with
    nothing hidden, M near the truth) of a seeded pose."""
    obj = make_object(request.param)
    model = SilhouetteModel(obj)
    rng = np.random.default_rng(5)
    T_WO = random_pose_in_view(rng, model, RIG)
    images = StereoRenderer(obj, RIG).render(T_WO, color=False)
    masks = [segment_by_label(images.label_left, images.object_label),
             segment_by_label(images.label_right, images.object_label)]
    hidden = []
    for mask in masks:
        cut = int(np.mean(np.nonzero(mask)[1]))
        occluder = np.zeros_like(mask)
        occluder[:, :cut] = True
        hidden.append(occluder)
    M = from_matrix(np.linalg.inv(RIG.T_WR) @ perturb(rng, T_WO, 0.003, np.radians(2.0)))
    return (model, OutlineResiduals(model, RIG, EstimatorConfig()),
            views_of(RIG, masks, hidden, 2.0), views_of(RIG, masks, [None, None], 2.0), M)


def numpy_seen(model, view, samples, front, T, border):
    """What a camera sees of the contour samples, in numpy: the pinhole projection,
    the border and depth tests, the hidden pixels (rounded), the signed distance (the
    field's own bilinear sampler), the rows a (∂π/∂P)ᵀ∇d times [P × a, a], and the
    normals of the projected edges."""
    points = model.points[samples] @ T[:3, :3].T + T[:3, 3]
    local = points - [view.offset, 0.0, 0.0]
    z = local[:, 2]
    f, (cx, cy) = RIG.focal, RIG.principal_point
    uv = np.stack([f * local[:, 0] / z + cx, f * local[:, 1] / z + cy], axis=1)
    inside = ((z > 1e-3) & np.all(uv >= border, axis=1) & (uv[:, 0] <= RIG.width - 1 - border)
              & (uv[:, 1] <= RIG.height - 1 - border))
    pixel = np.round(uv[inside]).astype(int)
    seen = np.flatnonzero(inside)[~view.hidden[pixel[:, 1], pixel[:, 0]]]
    value, gradient = view.distance.sample(uv[seen])
    p, q, depth = points[seen], local[seen], z[seen]
    a = np.stack([gradient[:, 0] * f / depth, gradient[:, 1] * f / depth,
                  -(gradient[:, 0] * q[:, 0] + gradient[:, 1] * q[:, 1]) * f / depth**2],
                 axis=1)
    rows = np.hstack([np.cross(p, a), a])

    def project(points_O):
        x = points_O @ T[:3, :3].T + T[:3, 3] - [view.offset, 0.0, 0.0]
        return np.stack([f * x[:, 0] / x[:, 2] + cx, f * x[:, 1] / x[:, 2] + cy], axis=1)

    # Each sample's edge projected, turned a quarter, away from its front vertex.
    ends = model.edge_vertices[model.sample_edges[samples[seen]]]
    a, b, c = (project(model.vertices[k]) for k in (ends[:, 0], ends[:, 1], front[seen]))
    normals = np.stack([b[:, 1] - a[:, 1], a[:, 0] - b[:, 0]], axis=1)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    normals *= np.where(np.sum((c - a) * normals, axis=1) > 0, -1.0, 1.0)[:, None]
    return seen, value, rows, uv[seen], normals, int(np.count_nonzero(~inside)), \
        int(np.count_nonzero(inside)) - len(seen)


def test_the_samples_a_camera_sees_are_the_pinhole_models(scene):
    """:meth:`OutlineResiduals.seen` (one compiled pass) against the pinhole model in
    numpy, in both cameras with half of each image hidden: the same samples kept, off
    the image and hidden, and their distances, rows and normals equal to 1e-9."""
    model, residuals, views, _, M = scene
    T = to_matrix(M)
    for view in views:
        samples, front = model.contour(T[:3, :3].T @ ([view.offset, 0.0, 0.0] - T[:3, 3]))
        seen = residuals.seen(T, view, samples, front, True, True)
        keep, value, rows, uv, normals, off_image, occluded = numpy_seen(
            model, view, samples, front, T, residuals.config.border_px)
        assert seen.positions.tolist() == keep.tolist()
        assert (seen.off_image, seen.occluded) == (off_image, occluded)
        assert occluded > 20 and len(keep) > 50              # the test sees both kinds
        for ours, theirs in ((seen.value, value), (seen.rows, rows), (seen.uv, uv),
                             (seen.normals, normals)):
            np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("twist", [[1.2e-3, -0.9e-3, 0.6e-3, 0, 0, 0],
                                   [0, 0, 0, 6e-4, -4.5e-4, 3e-4]], ids=["turn", "shift"])
def test_the_contour_jacobian_moves_the_residuals_as_the_pose_does(scene, twist):
    """The rows · ξ against the change of the residuals under a small turn or shift ξ
    (about 1 px), on the same (frozen) samples, nothing hidden: the least-squares slope
    of the change on the prediction within 5% of 1 and their correlation above 0.97. The signed
    distance of a binary mask is a staircase of about 0.1 px under its bilinear
    samples, so the two are not closer; a missing factor or term, or a wrong sign, would
    be far off both."""
    model, residuals, _, views, M = scene
    base = residuals.evaluate(M, views, FitOptions())
    moved = residuals.evaluate(twist_motor(np.array(twist)) * M, views, FitOptions(),
                               jacobian=False, frozen=base.samples)
    assert moved.visible == base.visible
    predicted = base.jacobian @ twist
    change = moved.residuals - base.residuals
    assert np.percentile(np.abs(predicted), 90) > 0.4         # the twist moves the samples
    assert abs(predicted @ change / (predicted @ predicted) - 1) < 0.05
    assert np.corrcoef(change, predicted)[0, 1] > 0.97


def test_the_masks_side_counts_the_pixels_on_the_wrong_side_of_the_outline(scene):
    """The consistency terms against their definition: each outline pixel of the mask
    paired with the nearest seen sample within the reach (a k-d tree here), measured
    along the sample's normal, n · (p - q); those with a side (+1 in, -1 out) times it
    above 0 count, by ``consistency_weight`` times that, with rows -weight × side × the
    sample's pinhole rows along n."""
    model, residuals, views, _, M = scene
    config, T = residuals.config, to_matrix(M)
    for view in views:
        samples, front = model.contour(T[:3, :3].T @ ([view.offset, 0.0, 0.0] - T[:3, 3]))
        seen = residuals.seen(T, view, samples, front, True, True)
        errors, rows, (pixel, ids) = residuals.consistency(view, samples[seen.positions], seen,
                                                           True)
        distance, nearest = cKDTree(seen.uv).query(view.outline_pixels)
        near = np.flatnonzero(distance < config.consistency_reach)
        assert pixel.tolist() == near.tolist()
        assert ids.tolist() == samples[seen.positions][nearest[near]].tolist()
        n, q = seen.normals[nearest[near]], seen.uv[nearest[near]]
        side = view.outline_sides[near]
        signed = side * np.sum(n * (view.outline_pixels[near] - q), axis=1)
        wrong = signed > 0
        assert 0 < np.count_nonzero(wrong) < len(near)
        np.testing.assert_allclose(errors, config.consistency_weight * signed[wrong],
                                   rtol=1e-12)
        f = RIG.focal
        local = seen.local[nearest[near]][wrong]
        z = local[:, 2]
        a = np.stack([n[wrong, 0] * f / z, n[wrong, 1] * f / z,
                      -(n[wrong, 0] * local[:, 0] + n[wrong, 1] * local[:, 1]) * f / z**2],
                     axis=1)
        expected = (-config.consistency_weight * side[wrong, None]
                    * np.hstack([np.cross(seen.points[nearest[near]][wrong], a), a]))
        np.testing.assert_allclose(rows, expected, rtol=1e-12, atol=1e-9)


def test_a_camera_pass_refuses_what_its_kernel_cannot_check(scene):
    """The compiled passes index arrays unchecked, so their callers check: samples that
    are not the model's, hidden pixels of another size, and the mask's side asked of
    samples seen without their normals are refused by name."""
    model, residuals, views, _, M = scene
    T = to_matrix(M)
    view = views[0]
    samples, front = model.contour(T[:3, :3].T @ ([view.offset, 0.0, 0.0] - T[:3, 3]))
    with pytest.raises(ValueError, match="indices of the model's"):
        residuals.seen(T, view, np.array([len(model.points)]), front[:1], True, True)
    small = replace(view, hidden=np.zeros((10, 10), dtype=bool))
    with pytest.raises(ValueError, match="hidden pixels must be"):
        residuals.seen(T, small, samples, front, True, True)
    seen = residuals.seen(T, view, samples, front, True, False)
    with pytest.raises(ValueError, match="needs the seen samples' normals"):
        residuals.consistency(view, samples[seen.positions], seen, True)
