"""Spheres, planes, circles, lines and point pairs, and their intersections (eqs. 6-12).

Each typed class wraps one representation over the dense core, named here and in
docs/conventions.md:

=========  ===========================================  ==============================
class      holds                                         normalised so that
=========  ===========================================  ==============================
Sphere     dual vector s = up(c) - ½ρ² e∞ (eq. 6)        -s·e∞ = 1
Plane      dual vector π = n + d e∞ (eq. 9)              |n| = 1
Circle     direct trivector X1 ∧ X2 ∧ X3 (eq. 10)         as built (any scale)
Line       dual bivector L = a I_e + m ∧ e∞ (eq. 12)      |a| = 1 (a unit generator)
PointPair  direct bivector X1 ∧ X2                        as built (any scale)
=========  ===========================================  ==============================

"Dual" is the inner-product null space: X·s = 0 and X⌋L = 0 on the entity. "Direct"
is the outer-product null space: X ∧ C = 0. ``A.dual() = A I_c`` maps direct forms to
dual ones (eqs. 9, 25-26).
"""

import numpy as np
from numpy.typing import ArrayLike

from .kernels import (E45, EUCLIDEAN_BIVECTOR, INFINITY_VECTOR, bivector_from_vector,
                      vector_from_bivector)
from .multivector import Multivector, einf
from .points import down, point_weight, up
from .validation import batch_location, euclidean, finite_scalars, unit


def _degenerate(mask: np.ndarray, what: str) -> ValueError:
    return ValueError(f"degenerate input{batch_location(mask)}: {what}")


def _real_radius(squared: np.ndarray, what: str) -> np.ndarray:
    if np.any(squared < 0):
        raise _degenerate(squared < 0, f"the {what} is imaginary (ρ² = "
                          f"{squared[squared < 0].flat[0]:g})")
    return np.sqrt(squared)


def _scale(values: np.ndarray) -> np.ndarray:
    return np.max(np.abs(values), axis=-1)


class Sphere(Multivector):
    """A sphere as the dual vector s = up(c) - ½ρ² e∞ with -s·e∞ = 1, eq. (6).

    A point X lies on it when X·s = 0. An imaginary sphere has ρ² < 0.
    """

    __slots__ = ()

    @property
    def center(self) -> np.ndarray:
        """Centre, (..., 3)."""
        return self.values[..., 1:4] / point_weight(self)[..., None]

    @property
    def radius_squared(self) -> np.ndarray:
        """ρ², (...); negative for an imaginary sphere."""
        s = self.values / point_weight(self)[..., None]
        return np.sum(s[..., 1:5] ** 2, axis=-1) - s[..., 5] ** 2

    @property
    def radius(self) -> np.ndarray:
        """ρ, (...). Raises ValueError for an imaginary sphere (ρ² < 0)."""
        return _real_radius(self.radius_squared, "sphere")


def sphere(center: ArrayLike, radius: ArrayLike) -> Sphere:
    """The sphere of the given centre and radius, eq. (6).

    Parameters
    ----------
    center : (..., 3) array_like
    radius : (...) array_like
        Non-negative.
    """
    center = euclidean(center, "center")
    radius = finite_scalars(radius, "radius")
    if np.any(radius < 0):
        raise ValueError(f"radius must be >= 0; got {radius[radius < 0].flat[0]:g}")
    return Sphere((up(center) - 0.5 * radius**2 * einf).values)


def sphere_through(a: ArrayLike, b: ArrayLike, c: ArrayLike, d: ArrayLike) -> Sphere:
    """The sphere through four points, eq. (7): the dual of X1 ∧ X2 ∧ X3 ∧ X4.

    Raises
    ------
    ValueError
        Where the points are coplanar (the "sphere" would be a plane).
    """
    direct = up(a) ^ up(b) ^ up(c) ^ up(d)
    s = direct.dual()
    weight = point_weight(s)
    flat = ~(np.abs(weight) > 1e-12 * _scale(s.values))
    if np.any(flat):
        raise _degenerate(flat, "the four points are coplanar or coincide")
    return Sphere(s.values / weight[..., None])


class Plane(Multivector):
    """A plane as the dual vector π = n + d e∞ with |n| = 1, eq. (9): x·n = d on it."""

    __slots__ = ()

    @property
    def normal(self) -> np.ndarray:
        """Unit normal n, (..., 3)."""
        return self.values[..., 1:4].copy()

    @property
    def distance(self) -> np.ndarray:
        """Signed distance d of the plane from the origin along n, (...)."""
        return self.values[..., 4].copy()


def plane(normal: ArrayLike, distance: ArrayLike) -> Plane:
    """The plane {x : x·n = d}, eq. (9); ``normal`` is normalised here."""
    normal = unit(normal, "normal")
    distance = finite_scalars(distance, "distance")
    values = np.zeros(np.broadcast_shapes(normal.shape[:-1], distance.shape) + (32,))
    values[..., 1:4] = normal
    values[..., 4] = distance
    values[..., 5] = distance
    return Plane(values)


def _unit_dual_plane(direct: Multivector) -> tuple[np.ndarray, np.ndarray]:
    """The Plane of a direct plane X1 ∧ X2 ∧ X3 ∧ e∞, normal kept in its orientation."""
    dual = direct.dual().values
    length = np.linalg.norm(dual[..., 1:4], axis=-1)
    bad = ~(length > 1e-12 * _scale(direct.values))
    return dual / np.where(bad, 1.0, length)[..., None], bad


def plane_through(a: ArrayLike, b: ArrayLike, c: ArrayLike) -> Plane:
    """The plane through three points, eq. (8): the dual of X1 ∧ X2 ∧ X3 ∧ e∞.

    The normal is (b - a) × (c - a), normalised (a, b, c counter-clockwise about it).

    Raises
    ------
    ValueError
        Where the points are collinear or coincide.
    """
    values, bad = _unit_dual_plane(up(a) ^ up(b) ^ up(c) ^ einf)
    if np.any(bad):
        raise _degenerate(bad, "the three points are collinear or coincide")
    return Plane(values)


class Circle(Multivector):
    """A circle as the direct trivector X1 ∧ X2 ∧ X3, eq. (10)."""

    __slots__ = ()

    @property
    def center(self) -> np.ndarray:
        """Centre, (..., 3): the point C e∞ C."""
        return down((self * einf * self).grade(1))

    @property
    def radius_squared(self) -> np.ndarray:
        """ρ² = -⟨C Ĉ⟩₀ / ⟨(e∞⌋C)(e∞⌋C)~⟩₀, (...); negative for an imaginary circle."""
        contraction = einf | self
        return -(self * self.involute()).scalar_part / (contraction * ~contraction).scalar_part

    @property
    def radius(self) -> np.ndarray:
        """ρ, (...). Raises ValueError for an imaginary circle (ρ² < 0)."""
        return _real_radius(self.radius_squared, "circle")

    @property
    def plane(self) -> Plane:
        """The carrier Plane C ∧ e∞, its normal by the right-hand rule on X1, X2, X3."""
        values, _ = _unit_dual_plane(self ^ einf)
        return Plane(values)

    @property
    def normal(self) -> np.ndarray:
        """Unit normal of the carrier plane, (..., 3)."""
        return self.plane.normal


def circle_through(a: ArrayLike, b: ArrayLike, c: ArrayLike) -> Circle:
    """The circle through three points, eq. (10).

    Raises
    ------
    ValueError
        Where the points are collinear or coincide.
    """
    direct = up(a) ^ up(b) ^ up(c)
    _, bad = _unit_dual_plane(direct ^ einf)
    if np.any(bad):
        raise _degenerate(bad, "the three points are collinear or coincide")
    return Circle(direct.values)


class Line(Multivector):
    """A line as the unit dual bivector L = a I_e + m ∧ e∞ (eqs. 11-12).

    ``a`` is the unit direction and ``m = p × a`` the moment (Plücker coordinates
    (a, m)) for any point p of the line. L is the generator of rotations about the
    line: ``motor(L, θ) = exp(-θ/2 L)`` turns right-handed about ``a``.
    """

    __slots__ = ()

    @property
    def direction(self) -> np.ndarray:
        """Unit direction a, (..., 3)."""
        return vector_from_bivector(self.values[..., EUCLIDEAN_BIVECTOR])

    @property
    def moment(self) -> np.ndarray:
        """Moment m = p × a, (..., 3)."""
        return self.values[..., INFINITY_VECTOR]

    @property
    def point(self) -> np.ndarray:
        """The point of the line closest to the origin, a × m, (..., 3)."""
        return np.cross(self.direction, self.moment)


def _unit_line(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    length = np.linalg.norm(values[..., EUCLIDEAN_BIVECTOR], axis=-1)
    bad = ~(length > 1e-12 * _scale(values))
    return values / np.where(bad, 1.0, length)[..., None], bad


def line_through(p: ArrayLike, q: ArrayLike) -> Line:
    """The line through p and q, directed from p to q, eqs. (11-12).

    L = (P ∧ Q ∧ e∞) I_c, normalised to a unit direction.

    Raises
    ------
    ValueError
        Where p and q coincide.
    """
    direct = up(p) ^ up(q) ^ einf
    values, bad = _unit_line(direct.dual().values)
    if np.any(bad):
        raise _degenerate(bad, "the two points coincide")
    return Line(values)


def line(point: ArrayLike, direction: ArrayLike) -> Line:
    """The line through ``point`` along ``direction`` (any non-zero length)."""
    point = euclidean(point, "point")
    a = unit(direction, "direction")
    m = np.cross(point, a)
    values = np.zeros(np.broadcast_shapes(a.shape, m.shape)[:-1] + (32,))
    values[..., EUCLIDEAN_BIVECTOR] = bivector_from_vector(a)
    values[..., INFINITY_VECTOR] = m
    values[..., INFINITY_VECTOR + 1] = m
    return Line(values)


class PointPair(Multivector):
    """A point pair as the direct bivector X1 ∧ X2 (real, tangent or imaginary)."""

    __slots__ = ()

    def split(self) -> tuple[np.ndarray, np.ndarray]:
        """The two points, and whether the pair is real.

        X± = (P ∓ √(P·P)) (e∞⌋P), for P·P = ⟨P P⟩₀ ≥ 0.

        Returns
        -------
        points : (..., 2, 3) array
            NaN where the pair is not real.
        real : (...) bool array
            False where P·P < 0 (an imaginary pair, e.g. a line missing a sphere) or
            where the pair is degenerate (zero, or a flat point X ∧ e∞ that holds the
            point at infinity).
        """
        square = (self * self).scalar_part
        scale = _scale(self.values) ** 2
        real = square >= -1e-12 * scale
        root = np.sqrt(np.where(real, np.maximum(square, 0.0), 0.0))
        contraction = einf | self
        by_sign = []
        for sign in (-1.0, 1.0):
            X = (self + sign * Multivector.scalar(root)) * contraction
            weight = point_weight(X)
            # Zero weight: P = 0, or a flat point X ∧ e∞ (one "point" is e∞).
            real &= np.abs(weight) > 1e-12 * np.maximum(_scale(X.values), 1e-300)
            by_sign.append(X.values[..., 1:4] / np.where(weight != 0, weight, 1.0)[..., None])
        points = np.stack(by_sign, axis=-2)
        points[~real] = np.nan
        return points, real


def point_pair(a: ArrayLike, b: ArrayLike) -> PointPair:
    """The point pair X1 ∧ X2 of two Euclidean points."""
    return PointPair((up(a) ^ up(b)).values)


def intersect_line_plane(line: Line, plane: Plane) -> tuple[np.ndarray, np.ndarray]:
    """Where a line meets a plane.

    The dual meet L ∧ π is the dual of the flat point X ∧ e∞.

    Returns
    -------
    point : (..., 3) array
        NaN where the line is parallel to the plane.
    hit : (...) bool array
    """
    flat = (line ^ plane).undual().values
    weight = -flat[..., E45]
    hit = np.abs(weight) > 1e-12 * _scale(flat)
    point = flat[..., INFINITY_VECTOR] / np.where(hit, weight, 1.0)[..., None]
    point[~hit] = np.nan
    return point, hit


def intersect_line_sphere(line: Line, sphere: Sphere) -> PointPair:
    """The point pair where a line meets a sphere: the undual of L ∧ s.

    Use :meth:`PointPair.split`; it reports ``real=False`` where the line misses.
    """
    return PointPair((line ^ sphere).undual().values)


def intersect_planes(plane_a: Plane, plane_b: Plane) -> tuple[Line, np.ndarray]:
    """The line where two planes meet: π_a ∧ π_b, normalised.

    Its direction is n_a × n_b.

    Returns
    -------
    line : Line
        NaN where the planes are parallel.
    ok : (...) bool array
    """
    values, parallel = _unit_line((plane_a ^ plane_b).values)
    values[parallel] = np.nan
    return Line(values), ~parallel
