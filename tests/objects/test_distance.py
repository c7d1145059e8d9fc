"""The sampled signed distance against exact ones: a sphere's, a sharp box's and a rounded
box's (closed forms), at random points near each surface."""

import numpy as np
import pytest

from drake_grasp.objects import SurfaceDistance, make_object, plane_patch, random_object


def near_points(obj, count=4000, within=0.01, seed=0):
    """Random points within ``within`` (m) of the object's bounding box."""
    vertices, _ = obj.mesh(24)
    rng = np.random.default_rng(seed)
    return rng.uniform(vertices.min(0) - within, vertices.max(0) + within, (count, 3))


def box_distance(points, half, rounding=0.0):
    """The exact signed distance to a box of half-sizes ``half`` about the origin, its
    edges rounded by ``rounding``."""
    q = np.abs(points) - (np.asarray(half) - rounding)
    return (np.linalg.norm(np.maximum(q, 0.0), axis=-1) + np.minimum(q.max(axis=-1), 0.0)
            - rounding)


def test_a_smooth_surface_within_a_tenth_of_a_millimetre():
    sphere = make_object("sphere")
    radius = sphere.dimensions["radius"]
    points = near_points(sphere)
    phi, normals = SurfaceDistance(sphere)(points)
    exact = np.linalg.norm(points, axis=-1) - radius
    near = np.abs(exact) < 0.01
    assert np.abs(phi - exact)[near].max() < 0.1e-3
    radial = points / np.linalg.norm(points, axis=-1, keepdims=True)
    assert np.degrees(np.arccos(np.clip(np.sum(normals * radial, -1), -1, 1)))[near].max() < 2.0


def test_a_rounded_box_and_a_sharp_one():
    rounded = random_object("box", 4)
    half = np.array(rounded.dimensions["size"]) / 2
    points = near_points(rounded)
    phi, _ = SurfaceDistance(rounded)(points)
    exact = box_distance(points, half, rounded.dimensions["rounding"])
    error = (phi - exact)[np.abs(exact) < 0.01]
    # Measured (docs/results.md): never more than the true distance; 1.1 mm less at most,
    # outside edges rounded by 3 mm (tighter than the 2.5 mm sample spacing); 0.06 mm p95.
    assert error.max() < 0.01e-3 and error.min() > -1.5e-3
    assert np.percentile(np.abs(error), 95) < 0.1e-3
    # A sharp box: the sign is right everywhere (outside an edge the farther face's plane
    # gives less than the true distance, never more), the value exact off the edges.
    box = make_object("box")
    half = np.array(box.dimensions["size"]) / 2
    points = near_points(box, seed=1)
    phi, _ = SurfaceDistance(box)(points)
    exact = box_distance(points, half)
    clear = np.abs(exact) > 0.2e-3
    assert np.all(np.sign(phi[clear]) == np.sign(exact[clear]))
    assert np.all(phi <= exact + 1e-9)
    facing = np.sum(np.abs(points) > half, axis=-1) <= 1          # in front of one face
    assert np.abs(phi - exact)[facing & (np.abs(exact) < 0.01)].max() < 1e-6


def test_an_open_surface_is_refused():
    with pytest.raises(ValueError, match="closed surface; plane_patch is open"):
        SurfaceDistance(plane_patch())
