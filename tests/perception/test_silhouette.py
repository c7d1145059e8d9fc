"""The model side of the estimator: contour samples, the outline test, the signed
distance to a mask, the pose sampler and the augmented-reality picture."""

import numpy as np
import pytest

from drake_grasp.objects import make_object
from drake_grasp.perception import StereoRigParams
from drake_grasp.perception.distance import SignedDistance
from drake_grasp.perception.overlay import augmented_reality
from drake_grasp.perception.poses import perturb, random_pose_in_view
from drake_grasp.perception.silhouette import SilhouetteModel

from .scenes import seen_from_the_left_camera

RIG = StereoRigParams()


def test_a_box_seen_along_a_diagonal_has_a_hexagon_for_contour():
    model = SilhouetteModel(make_object("box", size=(0.1, 0.1, 0.1)))
    edges = model.contour_edges([1.0, 1.0, 1.0])
    assert len(edges) == 6 and model.convex
    # The six edges that touch neither the nearest corner nor the farthest one.
    ends = model.vertices[model.edge_vertices[edges]]
    corners = np.abs(ends.sum(axis=-1)) > 0.149         # (±0.05)·3 at those two corners
    assert not corners.any()


def test_a_cylinder_seen_from_the_side_has_two_rim_arcs_and_two_side_lines():
    model = SilhouetteModel(make_object("cylinder", radius=0.03, height=0.12), spacing=0.001)
    samples, _ = model.contour([0.0, -1.0, 0.06])        # at mid-height
    points = model.points[samples]
    side = np.abs(points[:, 2] - 0.06) < 0.0595
    assert np.allclose(np.abs(points[side, 0]), 0.03, atol=1e-3)     # the two lines x = ±r
    assert np.count_nonzero(side) >= 2 * 110                          # 0.12 m at 1 mm each


def test_the_bottle_neck_behind_its_body_is_not_on_the_outline():
    obj = make_object("bottle")
    model = SilhouetteModel(obj)
    assert not model.convex and len(model.pieces) > 1
    camera = RIG.camera("left")
    T_WO = np.eye(4)                      # seen from below its base, the neck is hidden
    T_WO[:3, :3] = camera.T_WC[:3, :3] @ np.diag([1.0, -1.0, -1.0])
    T_WO[:3, 3] = camera.T_WC[:3, :3] @ [0.0, 0.0, 0.5] + camera.T_WC[:3, 3]
    camera_O = np.linalg.solve(T_WO, np.append(camera.T_WC[:3, 3], 1.0))[:3]
    samples, front = model.contour(camera_O)

    def project(points_O):
        return camera.project(points_O @ T_WO[:3, :3].T + T_WO[:3, 3])[0]

    keep = model.outline(samples, front, project(model.points[samples]), project,
                         (RIG.height, RIG.width))
    radius = np.hypot(*model.points[samples, :2].T)
    assert not keep[radius < 0.02].any()                  # neck (r = 13 mm) samples out
    assert keep[radius > 0.034].mean() > 0.9              # the body's rim stays


def test_samples_off_some_edges_are_those_whose_edge_is_not_among_them():
    """off_edges (a table look-up) against numpy's isin, for a random tenth of the
    bottle's edges, and for none of them."""
    model = SilhouetteModel(make_object("bottle"))
    rng = np.random.default_rng(0)
    samples = np.sort(rng.choice(len(model.points), 500, replace=False))
    edges = np.sort(rng.choice(len(model.edge_vertices), len(model.edge_vertices) // 10,
                               replace=False))
    expected = ~np.isin(model.sample_edges[samples], edges)
    assert 0 < np.count_nonzero(~expected) < len(samples)
    np.testing.assert_array_equal(model.off_edges(samples, edges), expected)
    assert model.off_edges(samples, np.zeros(0, dtype=int)).all()


def test_the_outline_test_probes_the_raster_as_numpy_does():
    """The compiled probes of the outline test against the same test in numpy, on 30
    seeded views of the bottle (whose neck and shoulder hide some of its contour): a
    sample is kept when the raster's pixel nearest the point a probe's length outwards
    along its normal is off the projected solid (or off the raster), and the one as far
    inwards is on it."""
    model = SilhouetteModel(make_object("bottle"))
    rng = np.random.default_rng(4)
    kept = dropped = 0
    for _ in range(30):
        T_WO = random_pose_in_view(rng, model, RIG)
        camera, camera_O, project = seen_from_the_left_camera(RIG, T_WO)
        samples, front = model.contour(camera_O)
        uv = project(model.points[samples])
        keep = model.outline(samples, front, uv, project, (RIG.height, RIG.width))
        normal = model.image_normals(samples, front, project)
        vertices_uv = project(model.raster_vertices)
        low = np.maximum(np.floor(vertices_uv.min(axis=0)).astype(int) - 3, 0)
        high = np.minimum(np.ceil(vertices_uv.max(axis=0)).astype(int) + 4,
                          [RIG.width, RIG.height])
        probe, scale = model.outline_test
        size = scale * (high - low)
        raster = model.rasterize(scale * (vertices_uv - low), (size[1], size[0]))

        def covered(points):
            pixel = np.round(scale * (points - low)).astype(int)
            inside = ((pixel >= 0) & (pixel < [raster.shape[1], raster.shape[0]])).all(axis=1)
            out = np.zeros(len(points), dtype=bool)
            out[inside] = raster[pixel[inside, 1], pixel[inside, 0]]
            return out

        expected = ~covered(uv + probe * normal) & covered(uv - probe * normal)
        np.testing.assert_array_equal(keep, expected)
        kept, dropped = kept + np.count_nonzero(keep), dropped + np.count_nonzero(~keep)
    assert kept > 1000 and dropped > 100                  # both outcomes are tested


def test_an_extrusions_wedges_rasterize_as_its_triangles_do():
    """The few convex wedges of a star-shaped extrusion (not its thousands of triangles)
    are the raster of the outline test: the two rasters agree but for a few edge pixels
    (1 of 4740 here; prisms through the caps' rims, 2% larger, dropped true outline)."""
    from drake_grasp.objects import random_object

    obj = random_object("extrusion", 3)                    # a section with slight dents
    model = SilhouetteModel(obj)
    assert not model.convex and 2 <= len(model.pieces) <= 32      # of 9024 triangles
    assert model.outline_test == (0.6, 4)
    camera = RIG.camera("left")
    T_WO = np.eye(4)
    T_WO[:3, :3] = camera.T_WC[:3, :3] @ np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])
    T_WO[:3, 3] = camera.T_WC[:3, :3] @ [0.0, 0.0, 0.45] + camera.T_WC[:3, 3]
    _, _, project = seen_from_the_left_camera(RIG, T_WO)
    shape = (RIG.height, RIG.width)
    wedges = model.rasterize(project(model.raster_vertices), shape)
    model.raster_vertices, model.pieces = model.vertices, []
    model.raster_triangles = model.triangles
    triangles = model.rasterize(project(model.vertices), shape)
    assert triangles.sum() > 2000
    assert np.count_nonzero(wedges != triangles) <= 0.002 * triangles.sum()


def test_a_meshs_front_faces_rasterize_as_all_its_triangles_do():
    """A solid drawn from its own triangles (a superellipsoid's mesh, convex but for its
    tessellation) draws only those facing the camera: against an oracle that fills every
    triangle's hull, the rasters differ by a few edge pixels at four times the image's
    scale (under a tenth of a percent of them) at three poses."""
    import cv2

    from drake_grasp.objects import random_object

    model = SilhouetteModel(random_object("superellipsoid", 30))
    assert not model.convex and model.raster_triangles is not None and not model.pieces
    camera = RIG.camera("left")
    rng = np.random.default_rng(5)
    for distance in (0.4, 0.6, 0.8):
        rotation = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        T_WO = np.eye(4)
        T_WO[:3, :3] = camera.T_WC[:3, :3] @ (rotation * np.linalg.det(rotation))
        T_WO[:3, 3] = camera.T_WC[:3, :3] @ [0.02, -0.01, distance] + camera.T_WC[:3, 3]
        _, _, project = seen_from_the_left_camera(RIG, T_WO)
        uv = 4 * project(model.raster_vertices)
        low = np.floor(uv.min(axis=0)) - 4
        shape = tuple((np.ceil(uv.max(axis=0) - low) + 4).astype(int)[::-1])
        front = model.rasterize(uv, shape, low)
        oracle = np.zeros(shape, np.uint8)
        fixed = np.round((uv - low) * 16).astype(np.int32)
        for triangle in model.triangles:
            cv2.fillConvexPoly(oracle, cv2.convexHull(fixed[triangle]), 1, cv2.LINE_8, 4)
        assert oracle.sum() > 20000
        assert np.count_nonzero(front != oracle.astype(bool)) <= 1e-3 * oracle.sum()


def test_the_outline_test_drops_fold_edges_a_pixel_inside_the_outline():
    """Extrusion 3 as it stood in the generality benchmark: slight dents in its section
    make hidden fold edges within 1.5 px inside its outline. Against an oracle (the
    distance inside an 8x raster of the mesh's triangles), no sample the outline test
    keeps lies more than its 0.6 px probe inside, and most samples on the outline are
    kept; the image-pixel test with a 1.5 px probe kept samples up to 1.6 px inside."""
    import cv2

    from drake_grasp.objects import random_object
    from drake_grasp.perception.silhouette import COARSE_OUTLINE

    obj = random_object("extrusion", 3)
    yaw = 1.893
    T_WO = np.eye(4)
    T_WO[:2, :2] = [[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]]
    T_WO[:3, 3] = [-0.0497, 0.1237, 0.0]
    _, camera_O, project = seen_from_the_left_camera(RIG, T_WO)
    model = SilhouetteModel(obj)
    samples, front = model.contour(camera_O)
    uv = project(model.points[samples])
    scale, low = 8, np.floor(uv.min(axis=0)).astype(int) - 5
    vertices_uv = project(model.vertices)
    size = scale * (np.ceil(vertices_uv.max(axis=0)).astype(int) + 5 - low)
    oracle = np.zeros((size[1], size[0]), np.uint8)
    fixed = np.round(scale * (vertices_uv - low) * 16).astype(np.int32)
    for triangle in model.triangles:
        cv2.fillConvexPoly(oracle, cv2.convexHull(fixed[triangle]), 1, cv2.LINE_8, 4)
    inside = cv2.distanceTransform(oracle, cv2.DIST_L2, 5) / scale      # px, 0 outside
    pixel = np.round(scale * (uv - low)).astype(int)
    depth = inside[pixel[:, 1], pixel[:, 0]]
    kept = {}
    for name, test in (("fine", model.outline_test), ("coarse", COARSE_OUTLINE)):
        model.outline_test = test
        kept[name] = model.outline(samples, front, uv, project, (RIG.height, RIG.width))
    assert depth[kept["fine"]].max() <= 0.6
    assert kept["fine"][depth < 0.3].mean() >= 0.8
    assert depth[kept["coarse"]].max() > 1.0          # what the fine test is for


def test_signed_distance_is_zero_halfway_between_inside_and_outside_pixels():
    mask = np.zeros((60, 80), dtype=bool)
    mask[:, :30] = True                                   # columns 0..29 inside
    field = SignedDistance(mask, margin=10)
    value, gradient = field.sample(np.array([[29.5, 30.0], [27.0, 30.0], [33.0, 30.0],
                                             [79.0, 30.0]]))
    np.testing.assert_allclose(value, [0.0, -2.5, 3.5, 49.5], atol=1e-9)
    np.testing.assert_allclose(gradient[:3], [[1.0, 0.0]] * 3, atol=1e-9)
    assert field.bbox == (0, 0, 29, 59)
    with pytest.raises(ValueError, match="mask is empty"):
        SignedDistance(np.zeros((5, 5), dtype=bool))


def test_random_poses_keep_the_object_whole_in_both_views():
    model = SilhouetteModel(make_object("bottle"))
    rng = np.random.default_rng(0)
    for _ in range(20):
        T_WO = random_pose_in_view(rng, model, RIG)
        pixels, depths = RIG.project(model.vertices @ T_WO[:3, :3].T + T_WO[:3, 3])
        assert np.all(depths > 0.3) and pixels.min() >= 10
        assert np.all(pixels[..., 0] <= RIG.width - 11) and np.all(pixels[..., 1] <= RIG.height - 11)
    moved = perturb(rng, T_WO)                          # exactly 1 cm and 5 degrees
    np.testing.assert_allclose(np.linalg.norm(moved[:3, 3] - T_WO[:3, 3]), 0.01)
    relative = moved[:3, :3] @ T_WO[:3, :3].T
    np.testing.assert_allclose(np.degrees(np.arccos((np.trace(relative) - 1) / 2)), 5.0)
    with pytest.raises(RuntimeError, match="keeps the object in both views"):
        random_pose_in_view(rng, model, RIG, distance=(0.05, 0.06), attempts=20)


def test_augmented_reality_draws_the_outline_and_writes_a_png(tmp_path):
    obj = make_object("cylinder")
    T_WO = np.eye(4)
    T_WO[:3, 3] = [0.0, 0.15, 0.0]
    image = np.full((RIG.height, RIG.width, 4), 200, dtype=np.uint8)
    picture = augmented_reality(image, T_WO, obj, RIG.camera("left"), color=(0, 255, 0),
                                path=tmp_path / "ar.png")
    changed = np.any(picture != 200, axis=-1)
    pixels, _ = RIG.project(SilhouetteModel(obj).vertices + T_WO[:3, 3])
    u0, v0 = np.floor(pixels[0].min(axis=0)).astype(int) - 2
    u1, v1 = np.ceil(pixels[0].max(axis=0)).astype(int) + 2
    assert changed.sum() > 100 and not changed[:v0].any() and not changed[v1 + 1:].any()
    assert not changed[:, :u0].any() and not changed[:, u1 + 1:].any()
    assert (tmp_path / "ar.png").stat().st_size > 1000
    with pytest.raises(ValueError, match="but the camera takes 640x480"):
        augmented_reality(image[:10], T_WO, obj, RIG.camera("left"))
