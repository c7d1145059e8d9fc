"""Objects as parametric surfaces H(s, t), s, t ∈ [0, 1] (eqs. 41-46 of the paper).

A :class:`ParametricSurface` wraps a vectorised function ``h(s, t) -> (..., 3)`` in the
object's frame O, with optional analytic partial derivatives, the sign that makes eq.
(42) point outward, a mesher for the closed solid, and the object's symmetry.
"""

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.polynomial.legendre import leggauss
from numpy.typing import ArrayLike

from ..cga import I_e, Multivector
from .symmetry import Symmetry

#: Step of the numeric partial derivatives (in s and t) for user surfaces.
DIFFERENCE_STEP = 1e-4
#: |∂H/∂s × ∂H/∂t| below this fraction of |∂H/∂s| |∂H/∂t| (or of the size²) is degenerate.
DEGENERATE = 1e-9

#: ``h(s, t) -> (..., 3)``: a surface's points for parameter arrays of equal shape.
SurfaceFunction = Callable[[np.ndarray, np.ndarray], ArrayLike]
#: ``partials(s, t) -> (H_s, H_t)``: a surface's partial derivatives, each ``(..., 3)``.
PartialsFunction = Callable[[np.ndarray, np.ndarray], tuple[ArrayLike, ArrayLike]]
#: ``mesher(resolution) -> (vertices, triangles)``: the mesh of a closed solid.
Mesher = Callable[[int], tuple[np.ndarray, np.ndarray]]


def _dual_wedge() -> np.ndarray:
    """T (3, 3, 3) with ((a ∧ b) I_e)_k = Σ a_i b_j T[i, j, k] for Euclidean a, b:
    eq. (42)'s map, read off the algebra's products once."""
    basis = np.eye(32)[1:4]
    table = np.zeros((3, 3, 3))
    for i in range(3):
        for j in range(3):
            table[i, j] = ((Multivector(basis[i]) ^ Multivector(basis[j])) * I_e).values[1:4]
    return table


_DUAL_WEDGE = _dual_wedge()


def _unit_interval(x: ArrayLike, name: str) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if not np.isfinite(x).all():
        raise ValueError(f"{name} has non-finite entries")
    if x.size and (x.min() < -1e-12 or x.max() > 1 + 1e-12):
        raise ValueError(f"{name} must lie in [0, 1]; got values in [{x.min():g}, {x.max():g}]")
    return np.clip(x, 0.0, 1.0)


@dataclass(frozen=True)
class Primitive:
    """The exact solid a library constructor made, for collision geometry: ``shape`` is
    "cylinder" (``size`` = (radius, length), axis z), "box" (``size`` = (x, y, z)) or
    "sphere" (``size`` = (radius,)), centred at ``center`` in the object's frame O."""

    shape: str
    size: tuple[float, ...]
    center: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        counts = {"cylinder": 2, "box": 3, "sphere": 1}
        if self.shape not in counts:
            raise ValueError(f"primitive shape must be one of {sorted(counts)}; "
                             f"got {self.shape!r}")
        if len(self.size) != counts[self.shape] or not all(v > 0 for v in self.size):
            raise ValueError(f"a {self.shape} primitive takes {counts[self.shape]} sizes > 0; "
                             f"got {self.size!r}")


def _checked_section(section: tuple[np.ndarray, float, float]) -> tuple[np.ndarray, float,
                                                                         float]:
    """``section`` as (polygon (n, 2), z0, z1), or a ValueError naming what is wrong."""
    polygon, z0, z1 = section
    polygon = np.asarray(polygon, dtype=float)
    if polygon.ndim != 2 or polygon.shape[1] != 2 or len(polygon) < 3:
        raise ValueError(f"section's polygon must be an (n, 2) array, n >= 3; got shape "
                         f"{polygon.shape}")
    if not (np.isfinite(polygon).all() and np.isfinite([z0, z1]).all() and z0 < z1):
        raise ValueError(f"section must be finite with z0 < z1; got z0 = {z0}, z1 = {z1}")
    angles = np.unwrap(np.arctan2(polygon[:, 1], polygon[:, 0]))
    if not np.all(np.diff(angles) > 0) or angles[-1] - angles[0] >= 2 * np.pi:
        raise ValueError("section's polygon must go counter-clockwise once around the z "
                         "axis (star-shaped about it)")
    return polygon, float(z0), float(z1)


class ParametricSurface:
    """An object's surface H(s, t) in its frame O, eq. (41).

    Parameters
    ----------
    h : callable
        ``h(s, t)`` takes two float arrays of equal shape and returns ``(..., 3)``.
    name : str
    dimensions : dict
        The object's dimensions (metres), as given to its constructor.
    partials : callable, optional
        ``partials(s, t) -> (H_s, H_t)``, each ``(..., 3)``; numeric (fourth-order
        central differences) if omitted.
    orientation : {+1, -1}
        Sign that makes eq. (42) point outward.
    mesher : callable, optional
        ``mesher(resolution) -> (vertices, triangles)`` for the closed solid; a
        welded grid of H otherwise.
    symmetry : Symmetry
    closed : bool
        Whether H covers a closed surface (a solid's boundary).
    periodic_t : bool
        Whether H(s, 0) = H(s, 1) (t goes around an axis), so searches wrap t.
    primitive : Primitive, optional
        The exact solid H bounds, where its constructor knows one (the library's
        cylinder, disk, box and sphere); collision models use it instead of the mesh.
    """

    def __init__(self, h: SurfaceFunction, name: str, dimensions: dict[str, Any] | None = None,
                 partials: PartialsFunction | None = None, orientation: int = 1,
                 mesher: Mesher | None = None, symmetry: Symmetry = Symmetry(),
                 closed: bool = False, profile: np.ndarray | None = None,
                 periodic_t: bool = False, primitive: Primitive | None = None,
                 section: tuple[np.ndarray, float, float] | None = None) -> None:
        if not callable(h):
            raise TypeError(f"h must be callable; got {type(h).__name__}")
        if orientation not in (1, -1):
            raise ValueError(f"orientation must be +1 or -1; got {orientation}")
        self._h = h
        self.name = name
        self.dimensions = dict(dimensions or {})
        self._partials = partials
        self.orientation = orientation
        self._mesher = mesher
        self.symmetry = symmetry
        self.closed = closed
        self.periodic_t = periodic_t
        self.primitive = primitive
        #: For surfaces of revolution, the closed profile (n, 2) of (radius, height).
        self.profile = profile
        #: For extrusions along z: the cross-section (n, 2), counter-clockwise and
        #: star-shaped about the z axis, and the heights (z0, z1) it is swept between.
        self.section = None if section is None else _checked_section(section)
        points = self.points(*self.sample(32, 32)).reshape(-1, 3)
        #: A characteristic length: the largest extent of the object's bounding box.
        self.size = float(np.max(points.max(axis=0) - points.min(axis=0)))
        self._reference_area = self.size ** 2

    def __repr__(self) -> str:
        dims = ", ".join(f"{k}={v!r}" for k, v in self.dimensions.items())
        return f"{type(self).__name__}({self.name}: {dims})"

    @property
    def key(self) -> str:
        """A text that identifies the object's shape (for caches)."""
        return repr((self.name, sorted((k, np.asarray(v).tolist())
                                       for k, v in self.dimensions.items())))

    # ---- geometry ------------------------------------------------------------
    def points(self, s: ArrayLike, t: ArrayLike) -> np.ndarray:
        """H(s, t), (..., 3), for s, t arrays in [0, 1] that broadcast together."""
        s, t = np.broadcast_arrays(_unit_interval(s, "s"), _unit_interval(t, "t"))
        out = np.asarray(self._h(s, t), dtype=float)
        if out.shape != s.shape + (3,):
            raise ValueError(f"surface {self.name!r}: h(s, t) must return shape "
                             f"{s.shape + (3,)} for s of shape {s.shape}; got {out.shape}")
        if not np.isfinite(out).all():
            bad = np.argwhere(~np.isfinite(out))[0][:-1]
            raise ValueError(f"surface {self.name!r}: h(s, t) is not finite at "
                             f"(s, t) = ({s[tuple(bad)]:g}, {t[tuple(bad)]:g})")
        return out

    def partials(self, s: ArrayLike, t: ArrayLike) -> tuple[np.ndarray, ...]:
        """(∂H/∂s, ∂H/∂t), each (..., 3): analytic if known, else numeric."""
        s, t = np.broadcast_arrays(_unit_interval(s, "s"), _unit_interval(t, "t"))
        if self._partials is not None:
            return tuple(np.asarray(d, dtype=float) for d in self._partials(s, t))
        return (self._numeric_partial(s, t, axis=0), self._numeric_partial(s, t, axis=1))

    def _numeric_partial(self, s: np.ndarray, t: np.ndarray, axis: int) -> np.ndarray:
        """Fourth-order central differences; near an edge of the square the stencil is
        moved inside and the derivative carried back by the second derivative."""
        h = DIFFERENCE_STEP
        x = s if axis == 0 else t

        def at(value: np.ndarray) -> np.ndarray:
            return self.points(value, t) if axis == 0 else self.points(s, value)

        centre = np.clip(x, 2 * h, 1 - 2 * h)
        derivative = (at(centre - 2 * h) - 8 * at(centre - h) + 8 * at(centre + h)
                      - at(centre + 2 * h)) / (12 * h)
        shift = (x - centre)[..., None]
        if np.any(shift):
            derivative = derivative + shift * (at(centre + h) - 2 * at(centre)
                                               + at(centre - h)) / h**2
        return derivative

    def normals(self, s: ArrayLike, t: ArrayLike) -> np.ndarray:
        """Outward unit normals, (..., 3): eq. (42), N = (∂H/∂s ∧ ∂H/∂t) I_e, in CGA.

        Where the patch is degenerate (a pole or an axis, |∂H/∂s ∧ ∂H/∂t| = 0), the
        normal is the limit from inside the parameter square.

        Raises
        ------
        ValueError
            Where the surface has no normal even in that limit (a zero-area patch,
            e.g. a constant H).
        """
        s, t = np.broadcast_arrays(_unit_interval(s, "s"), _unit_interval(t, "t"))
        normal, degenerate = self._raw_normals(s, t)
        if np.any(degenerate):
            # Step towards the middle of the square, where a pole's neighbours are regular.
            step = 1e-6
            s2 = s[degenerate] + np.where(s[degenerate] < 0.5, step, -step)
            t2 = t[degenerate] + np.where(t[degenerate] < 0.5, step, -step)
            nearby, still = self._raw_normals(s2, t2)
            if np.any(still):
                i = int(np.argmax(still))
                raise ValueError(
                    f"surface {self.name!r} has a degenerate (zero-area) patch at (s, t) = "
                    f"({s[degenerate][i]:g}, {t[degenerate][i]:g}): ∂H/∂s ∧ ∂H/∂t = 0")
            normal[degenerate] = nearby
        return normal

    def _raw_normals(self, s: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        Hs, Ht = self.partials(s, t)
        # (∂H/∂s ∧ ∂H/∂t) I_e through the kernel of that bilinear map (see _dual_wedge).
        dual = np.einsum("...i,...j,ijk->...k", Hs, Ht, _DUAL_WEDGE) * self.orientation
        length = np.linalg.norm(dual, axis=-1)
        scale = np.linalg.norm(Hs, axis=-1) * np.linalg.norm(Ht, axis=-1)
        # Relative to the partials, and absolute against the object's size (a pole's
        # partial can be 1e-16 rather than 0).
        degenerate = ~((length > DEGENERATE * np.maximum(scale, 1e-300))
                       & (length > 1e-12 * self._reference_area))
        return dual / np.where(degenerate, 1.0, length)[..., None], degenerate

    def center_of_mass(self, order: int = 128) -> np.ndarray:
        """C_m of eq. (45): the mean of H over the parameter square (Gauss-Legendre).

        For a uniform parametrisation this is the area centroid; the solid's true centre
        of mass is :func:`drake_grasp.objects.mass_properties` of :meth:`mesh`.
        """
        nodes, weights = leggauss(order)
        nodes, weights = 0.5 * (nodes + 1), 0.5 * weights
        s, t = np.meshgrid(nodes, nodes, indexing="ij")
        return np.einsum("ij,ijk->k", np.outer(weights, weights), self.points(s, t))

    def sample(self, n_s: int, n_t: int) -> tuple[np.ndarray, np.ndarray]:
        """A grid of (s, t) cell centres, (n_s, n_t) each: interior points of the square."""
        s = (np.arange(n_s) + 0.5) / n_s
        t = (np.arange(n_t) + 0.5) / n_t
        return np.meshgrid(s, t, indexing="ij")

    def critical_points(self, center: ArrayLike | None = None,
                        resolution: tuple[int, int] = (48, 96), tol: float = 1e-6,
                        max_refinements: int = 64) -> np.ndarray:
        """Parameters (k, 2) where (H - C) ∧ N = 0, eq. (46): the normal passes through C.

        Found on a grid of ``resolution`` and refined by least squares; ``center``
        defaults to :meth:`center_of_mass` (eq. 45). Continuous families (a cylinder's
        waist, a whole sphere) come back as samples along them.
        """
        from scipy.optimize import least_squares

        C = self.center_of_mass() if center is None else np.asarray(center, dtype=float)
        s, t = (a.ravel() for a in self.sample(*resolution))
        size = self.size
        residual = self.moment_arm(s, t, C) / size
        exact = residual <= tol
        found = [np.stack([s[exact], t[exact]], axis=-1)]
        # Refine the near misses, best first (at most max_refinements of them).
        near = np.flatnonzero(~exact & (residual < 0.05))
        for i in near[np.argsort(residual[near])][:max_refinements]:
            result = least_squares(lambda x: self.moment_arm(x[:1], x[1:], C) / size,
                                   [s[i], t[i]], bounds=([0, 0], [1, 1]), xtol=1e-12)
            if np.sqrt(2 * result.cost) <= tol:
                found.append(result.x[None])
        return np.concatenate(found).reshape(-1, 2)

    def moment_arm(self, s: ArrayLike, t: ArrayLike, center: ArrayLike) -> np.ndarray:
        """|(H - C) × N|: the moment arm about C of a unit force along the normal, (...);
        zero at the critical points of eq. (46)."""
        C = center
        return np.linalg.norm(np.cross(self.points(s, t) - C, self.normals(s, t)), axis=-1)

    def mesh(self, resolution: int = 64) -> tuple[np.ndarray, np.ndarray]:
        """Vertices (V, 3) and triangles (F, 3) of the surface, outward-facing.

        The object's own mesher for library solids (exact at edges and rims); a
        welded grid of H for user surfaces.
        """
        if not (isinstance(resolution, (int, np.integer)) and resolution >= 4):
            raise ValueError(f"resolution must be an integer >= 4; got {resolution!r}")
        if self._mesher is not None:
            return self._mesher(resolution)
        from .mesh import grid_mesh

        return grid_mesh(self, resolution, 2 * resolution)
