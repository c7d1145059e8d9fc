"""Spheres, planes, circles, lines, point pairs: incidence, extraction, intersections."""

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from drake_grasp.cga import (
    Circle, Line, Plane, PointPair, Sphere, circle_through, intersect_line_plane,
    intersect_line_sphere, intersect_planes, line, line_through, motor, plane, plane_through,
    einf, point_pair, reflect, sandwich, sphere, sphere_through, transform_points, up,
)

from .strategies import motors, points, unit_vectors

radii = st.floats(0.1, 5, width=64)


def assert_same_pair(found, expected, atol):
    """Two (2, 3) point arrays hold the same points, in either order."""
    found, expected = np.asarray(found), np.asarray(expected)
    error = min(np.abs(found - expected).max(), np.abs(found[::-1] - expected).max())
    assert error < atol, (found, expected)


def general_position(*xs, tol=1e-2):
    """Non-degenerate triangles (and tetrahedra): no two points close, no collinear three."""
    a, b, c = xs[:3]
    if np.linalg.norm(np.cross(b - a, c - a)) < tol * max(1, np.linalg.norm(b - a) ** 2):
        return False
    if len(xs) == 4:
        volume = abs(np.dot(np.cross(b - a, c - a), xs[3] - a))
        return volume > tol
    return True


@given(points, radii, unit_vectors)
def test_sphere_contains_its_points_and_round_trips(center, radius, direction):
    s = sphere(center, radius)
    assert isinstance(s, Sphere)
    on = center + radius * direction
    assert abs((up(on) | s).scalar_part) < 1e-9 * (1 + radius**2)
    np.testing.assert_allclose(s.center, center, atol=1e-12)
    assert np.isclose(s.radius, radius)


@given(points, points, points, points)
def test_sphere_through_four_points(a, b, c, d):
    assume(general_position(a, b, c, d))
    s = sphere_through(a, b, c, d)
    for x in (a, b, c, d):
        assert np.isclose(np.linalg.norm(x - s.center), s.radius, rtol=1e-6)


def test_imaginary_sphere_and_degenerate_points():
    imaginary = Sphere((up([1.0, 0, 0]) + 2.0 * einf).values)  # ρ² = -4
    assert imaginary.radius_squared == pytest.approx(-4.0)
    with pytest.raises(ValueError, match="imaginary"):
        imaginary.radius
    with pytest.raises(ValueError, match="coplanar"):
        sphere_through([0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0])
    with pytest.raises(ValueError, match="radius must be >= 0"):
        sphere([0, 0, 0], -1.0)


@given(unit_vectors, st.floats(-5, 5, width=64), points)
def test_plane_contains_its_points(normal, distance, x):
    p = plane(normal, distance)
    assert isinstance(p, Plane)
    on = x - (x @ normal - distance) * normal
    assert abs((up(on) | p).scalar_part) < 1e-9
    assert np.isclose((up(x) | p).scalar_part, x @ normal - distance)
    np.testing.assert_allclose(p.normal, normal, atol=1e-12)
    assert np.isclose(p.distance, distance)


@given(points, points, points)
def test_plane_through_three_points_is_right_handed(a, b, c):
    assume(general_position(a, b, c))
    p = plane_through(a, b, c)
    for x in (a, b, c):
        assert abs((up(x) | p).scalar_part) < 1e-8 * (1 + x @ x)
    n = np.cross(b - a, c - a)
    np.testing.assert_allclose(p.normal, n / np.linalg.norm(n), atol=1e-9)


@given(points, points, points)
def test_circle_through_three_points(a, b, c):
    assume(general_position(a, b, c, tol=0.1))
    z = circle_through(a, b, c)
    assert isinstance(z, Circle)
    for x in (a, b, c):
        assert abs(((up(x) ^ z).values)).max() < 1e-8 * (1 + abs(z.values).max())
        assert np.isclose(np.linalg.norm(x - z.center), z.radius, rtol=1e-6)
    n = np.cross(b - a, c - a)
    np.testing.assert_allclose(z.normal, n / np.linalg.norm(n), atol=1e-8)
    assert abs((z.center - a) @ z.normal) < 1e-6 * (1 + np.linalg.norm(a))


def test_circle_extraction_against_euclidean_circumcircle():
    z = circle_through([4, 0, 2], [3, 2, 2], [2, 0, 2])
    np.testing.assert_allclose(z.center, [3, 0.75, 2], atol=1e-12)
    assert z.radius == pytest.approx(1.25)
    np.testing.assert_allclose(z.normal, [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(z.plane.distance, 2.0)
    with pytest.raises(ValueError, match="collinear"):
        circle_through([0, 0, 0], [1, 1, 1], [2, 2, 2])


@given(points, points, st.floats(-3, 3, width=64))
def test_line_through_contains_points_and_gives_pluecker(p, q, s):
    assume(np.linalg.norm(q - p) > 1e-3)
    L = line_through(p, q)
    assert isinstance(L, Line)
    direction = (q - p) / np.linalg.norm(q - p)
    np.testing.assert_allclose(L.direction, direction, atol=1e-9)
    np.testing.assert_allclose(L.moment, np.cross(p, direction), atol=1e-9)
    on = p + s * (q - p)
    assert np.abs((up(on) | L).values).max() < 1e-8 * (1 + on @ on)
    assert np.abs((L.point - p) @ direction * direction - (L.point - p)).max() < 1e-8
    assert abs(L.point @ direction) < 1e-9 * (1 + np.linalg.norm(p))
    np.testing.assert_allclose(line(p, q - p).values, L.values, atol=1e-9)


def test_line_through_rejects_coincident_points():
    with pytest.raises(ValueError, match="degenerate input at batch index 1: the two points"):
        line_through([[0, 0, 0], [1, 1, 1]], [[1, 0, 0], [1, 1, 1]])
    with pytest.raises(ValueError, match="direction has zero length"):
        line([0, 0, 0], [0, 0, 0])


@given(points, points)
def test_point_pair_split_returns_both_points(a, b):
    assume(np.linalg.norm(a - b) > 1e-3)
    pair = point_pair(a, b)
    assert isinstance(pair, PointPair)
    split, real = pair.split()
    assert real
    assert_same_pair(split, [a, b], atol=1e-6)


@given(points, unit_vectors, points, radii)
def test_line_meets_sphere(p, direction, center, radius):
    pair = intersect_line_sphere(line(p, direction), sphere(center, radius))
    split, real = pair.split()
    # Euclidean oracle: |p + s d - c|² = r².
    offset = p - center
    half_b = offset @ direction
    disc = half_b**2 - (offset @ offset - radius**2)
    assume(abs(disc) > 1e-6)
    assert real == (disc > 0)
    if disc > 0:
        expected = [p + (-half_b + sign * np.sqrt(disc)) * direction for sign in (-1, 1)]
        assert_same_pair(split, expected, atol=1e-6)
    else:
        assert np.all(np.isnan(split))


@given(points, unit_vectors, unit_vectors, st.floats(-5, 5, width=64))
def test_line_meets_plane(p, direction, normal, distance):
    point, hit = intersect_line_plane(line(p, direction), plane(normal, distance))
    denominator = direction @ normal
    assume(abs(denominator) > 1e-3)
    assert hit
    expected = p + (distance - p @ normal) / denominator * direction
    np.testing.assert_allclose(point, expected, atol=1e-6 * (1 + np.abs(expected).max()))


def test_parallel_line_misses_plane():
    point, hit = intersect_line_plane(line([0, 0, 1], [1, 0, 0]), plane([0, 0, 1], 0.0))
    assert not hit
    assert np.all(np.isnan(point))


@given(unit_vectors, st.floats(-5, 5, width=64), unit_vectors, st.floats(-5, 5, width=64))
def test_planes_meet_in_a_line(n1, d1, n2, d2):
    assume(np.linalg.norm(np.cross(n1, n2)) > 1e-2)
    L, ok = intersect_planes(plane(n1, d1), plane(n2, d2))
    assert ok
    direction = np.cross(n1, n2) / np.linalg.norm(np.cross(n1, n2))
    np.testing.assert_allclose(L.direction, direction, atol=1e-9)
    for n, d in ((n1, d1), (n2, d2)):
        assert abs(L.point @ n - d) < 1e-6 * (1 + abs(d))


def test_parallel_planes_do_not_meet():
    L, ok = intersect_planes(plane([0, 0, 1], 0.0), plane([0, 0, 2], 1.0))
    assert not ok
    assert np.all(np.isnan(L.values))


@given(motors(), points, points, points, points)
def test_chains_move_every_entity_like_its_points(M, a, b, c, d):
    """Eq. (20) holds for points, lines, planes, circles and spheres alike."""
    assume(general_position(a, b, c, d, tol=0.1))
    a2, b2, c2, d2 = transform_points(M, np.array([a, b, c, d]))
    pairs = [
        (line_through(a, b), line_through(a2, b2)),
        (plane_through(a, b, c), plane_through(a2, b2, c2)),
        (sphere_through(a, b, c, d), sphere_through(a2, b2, c2, d2)),
    ]
    for entity, expected in pairs:
        moved = sandwich(M, entity)
        assert type(moved) is type(entity)
        np.testing.assert_allclose(moved.values, expected.values,
                                   atol=1e-7 * (1 + np.abs(expected.values).max()))
    z = sandwich(M, circle_through(a, b, c))
    expected = circle_through(a2, b2, c2)
    np.testing.assert_allclose(z.values, expected.values,
                               atol=1e-7 * (1 + np.abs(expected.values).max()))
    np.testing.assert_allclose(z.normal, expected.normal, atol=1e-7)


def test_motor_about_line_fixes_that_line():
    L = line_through([1, 2, 3], [2, 2, 5])
    np.testing.assert_allclose(sandwich(motor(L, 1.2), L).values, L.values, atol=1e-12)


def test_degenerate_point_pairs_are_not_real():
    for pair in (point_pair([1, 2, 3], [1, 2, 3]), PointPair((up([1, 2, 3]) ^ einf).values)):
        points, real = pair.split()
        assert not real
        assert np.all(np.isnan(points))


@given(unit_vectors, st.floats(-3, 3, width=64), points, points, points)
def test_reflections_of_entities(normal, distance, a, b, c):
    """Direct entities reflect to the ones through the reflected points; dual ones
    (planes, lines) to the same entity with the opposite orientation."""
    assume(general_position(a, b, c, tol=0.1))
    mirror = plane(normal, distance)
    H = np.eye(3) - 2 * np.outer(normal, normal)
    a2, b2, c2 = (H @ x + 2 * distance * normal for x in (a, b, c))
    z = reflect(mirror, circle_through(a, b, c))
    expected = circle_through(a2, b2, c2)
    scale = 1 + np.abs(expected.values).max()
    np.testing.assert_allclose(z.values, expected.values, atol=1e-8 * scale)
    pair = reflect(mirror, point_pair(a, b))
    np.testing.assert_allclose(pair.values, point_pair(a2, b2).values, atol=1e-8 * scale)
    L = reflect(mirror, line_through(a, b))
    np.testing.assert_allclose(L.values, -line_through(a2, b2).values, atol=1e-8 * scale)
    p = reflect(mirror, plane_through(a, b, c))
    np.testing.assert_allclose(p.values, -plane_through(a2, b2, c2).values, atol=1e-8 * scale)
