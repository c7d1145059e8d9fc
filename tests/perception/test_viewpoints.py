"""The sparse-viewpoint model against Drake's renderings (the ground truth), and its
cache."""

import numpy as np
import pytest

from drake_grasp.objects import make_object
from drake_grasp.perception import StereoRigParams, segment_by_label
from drake_grasp.perception.distance import SignedDistance
from drake_grasp.perception.estimation.lines import project_outline
from drake_grasp.perception.poses import random_pose_in_view
from drake_grasp.perception.render import StereoRenderer
from drake_grasp.perception.silhouette import SilhouetteModel
from drake_grasp.perception.viewpoints import (Viewpoints, build_viewpoints,
                                               cached_viewpoints, exact_outline,
                                               interior_edges, sphere_directions)

from .scenes import seen_from_the_left_camera

RIG = StereoRigParams()


def test_sphere_directions_are_unit_and_leave_no_gap():
    directions = sphere_directions(2000)
    assert directions.shape == (2000, 3)
    np.testing.assert_allclose(np.linalg.norm(directions, axis=1), 1.0, atol=1e-12)
    # Every direction of a dense test set has a viewpoint within 3.5 degrees (the
    # lattice's spacing is about 4.5 degrees).
    probes = np.random.default_rng(0).normal(size=(5000, 3))
    probes /= np.linalg.norm(probes, axis=1, keepdims=True)
    nearest = np.degrees(np.arccos(np.clip((probes @ directions.T).max(axis=1), -1, 1)))
    assert nearest.max() < 3.5, nearest.max()
    with pytest.raises(ValueError, match="count must be a positive integer"):
        sphere_directions(0)


@pytest.mark.parametrize("kind", ["box", "cylinder", "bottle"])
def test_a_viewpoints_points_lie_on_the_rendered_outline(kind):
    """Projected from the camera's real pose, the nearest viewpoint's points lie on the
    outline of the object's label mask as Drake renders it: within a pixel, and the
    exact outline from the camera itself within half a pixel (a binary mask's own
    quantisation is ±0.5 px)."""
    obj = make_object(kind)
    model = SilhouetteModel(obj)
    viewpoints = build_viewpoints(model, 2000)
    renderer = StereoRenderer(obj, RIG)
    rng = np.random.default_rng(3)
    for _ in range(3):
        T_WO = random_pose_in_view(rng, model, RIG)
        images = renderer.render(T_WO, color=False)
        distance = SignedDistance(segment_by_label(images.label_left, images.object_label))
        _, camera_O, project = seen_from_the_left_camera(RIG, T_WO)
        points, tangents = viewpoints.outline(camera_O)
        assert len(points) >= 100
        np.testing.assert_allclose(np.linalg.norm(tangents, axis=1), 1.0, atol=1e-5)
        sparse = np.abs(distance.sample(project(points))[0])
        assert np.median(sparse) < 0.5 and np.percentile(sparse, 95) < 1.0, (
            np.median(sparse), np.percentile(sparse, 95))
        points, _ = exact_outline(model, viewpoints, camera_O, 200, project)
        exact = np.abs(distance.sample(project(points))[0])
        assert np.median(exact) < 0.3 and np.percentile(exact, 95) < 0.5, (
            np.median(exact), np.percentile(exact, 95))


def test_the_exact_outline_of_a_bottle_leaves_out_what_the_bottle_hides():
    """Seen from above and aside, the bottle's neck is in front of its shoulder: those
    contour samples are not outline. With the interior edges of the model's own raster
    test (the finest scale's), none of them is kept and nearly every outline sample is;
    with the nearest viewpoint standing in for the test (the middle scale's), the
    samples kept agree with the raster's for all but a few per cent (contour hidden
    within a pixel of the outline, where it meets it, passes)."""
    model = SilhouetteModel(make_object("bottle"))
    viewpoints = build_viewpoints(model, 2000)
    T_WO = np.eye(4)
    T_WO[:3, 3] = [0.0, 0.15, 0.0]
    _, camera_O, project = seen_from_the_left_camera(RIG, T_WO)
    samples, front = model.contour(camera_O)
    shape = (RIG.height, RIG.width)
    truth = model.outline(samples, front, project(model.points[samples]), project, shape)
    assert 0 < np.count_nonzero(~truth)                      # some contour is hidden

    def kept(points):
        rounded = {tuple(p) for p in np.round(points, 9)}
        return np.array([tuple(p) in rounded for p in np.round(model.points[samples], 9)])

    interior = interior_edges(model, camera_O, project, shape)
    ours = kept(exact_outline(model, viewpoints, camera_O, len(samples), project,
                              interior)[0])
    assert not np.any(ours & ~truth) and np.mean(ours[truth]) > 0.95, np.mean(ours[truth])
    ours = kept(exact_outline(model, viewpoints, camera_O, len(samples), project)[0])
    assert np.mean(ours == truth) > 0.97, np.mean(ours == truth)


def test_tangents_turn_into_the_models_image_normals():
    """The lines' image normals of the tangents (the projected tangent turned a quarter
    outwards, :func:`project_outline`) are the outline's image normals of
    SilhouetteModel.image_normals, which come from the projected edges and their front
    faces; and the points project as the pinhole model does."""
    model = SilhouetteModel(make_object("cup"))
    T_WO = np.eye(4)
    T_WO[:3, 3] = [0.02, 0.12, 0.01]
    camera, camera_O, project = seen_from_the_left_camera(RIG, T_WO)
    samples, front = model.contour(camera_O)
    tangents = model.outline_tangents(samples, front, camera_O)
    seen = project_outline(model.points[samples], tangents, len(samples),
                           np.linalg.solve(RIG.T_WR, T_WO), RIG, 0.0)
    normal = np.stack([seen.du, seen.dv], axis=1)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    np.testing.assert_allclose(normal, model.image_normals(samples, front, project),
                               atol=1e-6)
    np.testing.assert_allclose(np.stack([seen.u, seen.v], axis=1),
                               project(model.points[samples]), atol=1e-9)
    assert seen.inside.all() and not seen.camera.any()


def test_viewpoints_are_cached_and_a_damaged_cache_is_rebuilt(tmp_path, monkeypatch):
    import drake_grasp.perception.viewpoints as viewpoints

    builds = []
    build = viewpoints.build_viewpoints
    monkeypatch.setattr(viewpoints, "build_viewpoints",
                        lambda *args: builds.append(args) or build(*args))
    model = SilhouetteModel(make_object("box"))
    first = cached_viewpoints(model, "box", 50, 40, cache_dir=tmp_path)
    (path,) = tmp_path.glob("box_*.pkl")
    again = cached_viewpoints(model, "box", 50, 40, cache_dir=tmp_path)
    assert len(builds) == 1                                   # read back, not built
    np.testing.assert_array_equal(again.points, first.points)
    other = cached_viewpoints(model, "box", 60, 40, cache_dir=tmp_path)
    assert len(other.directions) == 60 and len(list(tmp_path.glob("box_*.pkl"))) == 2
    assert len(builds) == 2
    path.write_bytes(b"not a pickle")
    rebuilt = cached_viewpoints(model, "box", 50, 40, cache_dir=tmp_path)
    assert len(builds) == 3
    np.testing.assert_array_equal(rebuilt.points, first.points)
    assert not list(tmp_path.glob(".*"))                      # no temporary file left


def test_bad_viewpoint_arguments_are_refused():
    model = SilhouetteModel(make_object("box"))
    with pytest.raises(ValueError, match="points must be an integer >= 3"):
        build_viewpoints(model, 10, 2)
    with pytest.raises(ValueError, match="distance must exceed the model's radius"):
        build_viewpoints(model, 10, 50, distance=0.01)
