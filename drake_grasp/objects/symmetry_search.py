"""A surface's symmetry found numerically, and a declared one checked against the surface.

A rotation R about a point c is a symmetry of a surface when every point of the surface,
turned by R, lies on the surface within ``tolerance`` (a fraction of the object's size,
TOLERANCE by default: 0.5 mm for a 100 mm object, about what a camera 0.6 m away sees in
one pixel). The distance of a turned point to the surface is that to the tangent plane at
the nearest of dense samples of H (exact to second order in their spacing).

The search tries, about the centroid and each principal axis of inertia, the turns that
tell a continuous symmetry (two turns of incommensurate angles) from the discrete ones
(1/2, 1/3, 1/4, 1/5 and 1/6 of a turn), and for an axial symmetry the half turns across
it (a cylinder's turn-over). It finds the symmetries of generic shapes; where inertia has
equal moments (a square prism) the principal axes in that plane are arbitrary and a
discrete turn about them may be missed, which leaves the symmetry smaller, never wrong.
"""

import hashlib

import numpy as np
from scipy.spatial import cKDTree

from ..cga import rotation_matrix
from .mesh import mass_properties
from .surface import ParametricSurface
from .symmetry import Symmetry

#: The largest distance (a fraction of the object's size) a turned point may lie off
#: the surface for the turn to count as a symmetry.
TOLERANCE = 0.005
#: Turns (fractions of a full turn) that show a continuous symmetry: no finite group of
#: turns about one axis holds both (1/7 and the golden fraction).
CONTINUOUS = (1 / 7, (3 - np.sqrt(5)) / 2)
#: The discrete turns tried about each principal axis.
DISCRETE = (2, 3, 4, 5, 6)


class _Surface:
    """Dense samples of H with their normals, to measure how far points lie off it."""

    def __init__(self, obj: ParametricSurface, tolerance: float) -> None:
        s, t = obj.sample(200, 200)
        self.points = obj.points(s, t).reshape(-1, 3)
        self.normals = obj.normals(s, t).reshape(-1, 3)
        self.tree = cKDTree(self.points)
        self.probe = self.points[np.random.default_rng(0).choice(len(self.points), 800,
                                                                 replace=False)]
        self.limit = tolerance * obj.size

    def off(self, rotation: np.ndarray, center: np.ndarray) -> float:
        """The largest distance (m) of the probe points, turned about ``center``, to the
        surface."""
        moved = (self.probe - center) @ rotation.T + center
        _, nearest = self.tree.query(moved)
        return float(np.abs(np.sum((moved - self.points[nearest]) * self.normals[nearest],
                                   axis=-1)).max())

    def holds(self, rotation: np.ndarray, center: np.ndarray) -> bool:
        return self.off(rotation, center) <= self.limit


#: Searches already made, by the surface's fingerprint and the tolerance: a scenario
#: makes its object several times (checks, then the build) and each gets the same answer.
_FOUND: dict[tuple[str, float], Symmetry] = {}


def _fingerprint(obj: ParametricSurface) -> str:
    """A digest of the surface's shape: its key and its points on a coarse grid (two user
    surfaces may share a name)."""
    points = np.round(obj.points(*obj.sample(12, 12)), 12)
    return hashlib.sha1(obj.key.encode() + points.tobytes()).hexdigest()


def _turn(axis: np.ndarray, fraction: float) -> np.ndarray:
    return rotation_matrix(np.asarray(axis, dtype=float), 2 * np.pi * fraction)


def _group(generators: list[np.ndarray]) -> np.ndarray | None:
    """The finite group the rotations generate (the identity first), or None if they
    generate more than 120 rotations (no finite group of turns that near-symmetries
    of a solid would give)."""
    group = [np.eye(3)]
    frontier = list(generators)
    while frontier:
        rotation = frontier.pop()
        if any(np.allclose(rotation, g, atol=1e-6) for g in group):
            continue
        group.append(rotation)
        if len(group) > 120:
            return None
        frontier += [rotation @ g for g in group] + [g @ rotation for g in group]
    return np.array(group)


def find_symmetry(obj: ParametricSurface, tolerance: float = TOLERANCE) -> Symmetry:
    """The rotations that map the closed surface ``obj`` onto itself within ``tolerance``
    (of its size), about its centroid: a Symmetry of kind "spherical", "axial" (with a
    turn-over where there is one), "discrete" or "none".

    Examples
    --------
    >>> import numpy as np
    >>> from drake_grasp.objects import from_function
    >>> egg = from_function(lambda s, t: np.stack([
    ...     0.03 * np.sin(np.pi * s) * np.cos(2 * np.pi * t),
    ...     0.03 * np.sin(np.pi * s) * np.sin(2 * np.pi * t),
    ...     -0.045 * np.cos(np.pi * s)], axis=-1), name="egg", closed=True)
    >>> symmetry = find_symmetry(egg)
    >>> symmetry.kind, np.round(np.abs(symmetry.axis), 6).tolist()
    ('axial', [0.0, 0.0, 1.0])
    """
    key = (_fingerprint(obj), tolerance)
    if key not in _FOUND:
        _FOUND[key] = _search(obj, tolerance)
    return _FOUND[key]


def _search(obj: ParametricSurface, tolerance: float) -> Symmetry:
    """:func:`find_symmetry` itself, uncached."""
    surface = _Surface(obj, tolerance)
    properties = mass_properties(*obj.mesh(48))
    center = properties.centroid
    _, axes = np.linalg.eigh(properties.inertia)
    axes = axes.T
    for k, axis in enumerate(axes):
        if all(surface.holds(_turn(axis, f), center) for f in CONTINUOUS):
            others = [a for j, a in enumerate(axes) if j != k]
            if all(surface.holds(_turn(a, f), center) for a in others for f in CONTINUOUS):
                return Symmetry("spherical", center=center)
            flips = [_turn(a, 0.5) for a in others if surface.holds(_turn(a, 0.5), center)]
            return Symmetry("axial", axis=axis, rotations=np.array([np.eye(3)] + flips[:1]),
                            center=center)
    generators = [_turn(axis, 1 / n) for axis in axes for n in DISCRETE
                  if surface.holds(_turn(axis, 1 / n), center)]
    group = _group(generators) if generators else None
    # Each composed turn must hold too (two turns within the tolerance can make a third
    # beyond it); otherwise the search claims none, smaller but never wrong.
    if group is None or not all(surface.holds(rotation, center) for rotation in group):
        return Symmetry(center=center)
    return Symmetry("discrete", rotations=group, center=center)


def check_symmetry(obj: ParametricSurface, symmetry: Symmetry,
                   tolerance: float = TOLERANCE) -> None:
    """Raise ValueError, naming the turn and how far it moves the surface, unless every
    rotation ``symmetry`` declares maps ``obj`` onto itself within ``tolerance``."""
    surface = _Surface(obj, tolerance)
    turns = list(symmetry.rotations)
    if symmetry.kind == "axial" and symmetry.axis is not None:
        turns += [_turn(symmetry.axis, f) for f in CONTINUOUS]
    if symmetry.kind == "spherical":
        turns += [_turn(axis, f) for axis in np.eye(3) for f in CONTINUOUS]
    for rotation in turns:
        off = surface.off(rotation, symmetry.center)
        if off > surface.limit:
            angle = np.degrees(np.arccos(np.clip((np.trace(rotation) - 1) / 2, -1, 1)))
            raise ValueError(
                f"the declared {symmetry.kind} symmetry does not hold for {obj.name!r}: a "
                f"turn of {angle:.0f}° about its centre {np.round(symmetry.center, 4).tolist()} "
                f"moves the surface {1e3 * off:.1f} mm off itself (tolerance "
                f"{1e3 * surface.limit:.1f} mm)")


__all__ = ["find_symmetry", "check_symmetry", "TOLERANCE"]
