"""Seeded families of solids a Barrett hand can hold: ``random_object(family, seed)``.

Each family draws its shape from ``numpy.random.default_rng(seed)`` within the hand's
reach: the widest cross-section WIDTH (30-120 mm across), the height HEIGHT (40-250 mm).
Every object is a closed ParametricSurface like the library's, with its symmetry, a mesh
and mass properties, so it plans, simulates and estimates like them:

- ``superellipsoid``: Barr's superquadric with semi-axes a > b (x, y) and c (z), all
  distinct, and exponents ε1 (along z) and ε2 (around z) in [0.3, 1]: ellipsoids, rounded
  boxes, cylinders with rounded rims, pillows. H is exact along each ray from the centre
  (the inside-outside function F scales as r^(-2/ε1): r = F(d)^(-ε1/2)).
- ``revolution``: a smooth random profile (monotone cubic through six radii) turned about
  z: frustums, barrels, vases, bottles with necks, cups.
- ``box``: a box of three distinct edges with rounded edges and corners (the points at
  distance ρ from a smaller box), H found along each ray from the centre by Newton's
  method on the exact signed distance.
- ``extrusion``: a star-shaped cross-section R(θ) = R0 (1 + Σ a_k cos(kθ + φ_k)),
  k = 2..4, swept along z, with flat caps; its partials are analytic.

Normals are eq. (42) of the partials (analytic for the extrusion, the revolution and the
box, whose partials follow from its distance's gradient; fourth-order differences of the
exact H for the superellipsoid).
"""


import numpy as np
from scipy.interpolate import PchipInterpolator

from .library import (_box_rotations, _sphere_direction_partials, _sphere_directions,
                      from_function, surface_of_revolution)
from .surface import ParametricSurface
from .symmetry import Symmetry

FAMILIES = ("superellipsoid", "revolution", "box", "extrusion")
#: The widest cross-section (m) and the height (m) the families are drawn within.
WIDTH = (0.03, 0.12)
HEIGHT = (0.04, 0.25)
#: The largest seed (as sweep and scenario seeds).
MAX_SEED = 2**32 - 1
#: Corners of an extrusion's cross-section as its collision model is built (2° apart).
SECTION_POINTS = 180


def _distinct(rng: np.random.Generator, low: float, high: float, others: list[float],
              gap: float = 0.1) -> float:
    """A draw in [low, high] at least ``gap`` (relative) from each of ``others``, so that
    the shape has no more symmetry than its family declares."""
    for _ in range(100):
        value = rng.uniform(low, high)
        if all(abs(value - o) > gap * max(value, o) for o in others):
            return float(value)
    raise RuntimeError("no distinct draw")          # cannot happen with these ranges


def _discrete(half_sizes: np.ndarray) -> Symmetry:
    """The half turns about x, y and z (and the identity): a solid with three distinct
    half-sizes that is symmetric in each coordinate's sign."""
    return Symmetry("discrete", rotations=_box_rotations(2 * half_sizes))


def superellipsoid(rng: np.random.Generator, name: str) -> ParametricSurface:
    """Barr's superquadric about the origin (see the module docstring)."""
    width = rng.uniform(0.04, 0.11)
    a = width / 2
    b = _distinct(rng, 0.55 * a, 0.9 * a, [a])
    c = _distinct(rng, HEIGHT[0] / 2, 0.18 / 2, [a, b])
    e1, e2 = rng.uniform(0.3, 1.0, 2)

    def h(s: np.ndarray, t: np.ndarray) -> np.ndarray:
        d = _sphere_directions(s, t)
        x, y, z = np.abs(d[..., 0]) / a, np.abs(d[..., 1]) / b, np.abs(d[..., 2]) / c
        inside = (x ** (2 / e2) + y ** (2 / e2)) ** (e2 / e1) + z ** (2 / e1)
        return d * inside[..., None] ** (-e1 / 2)

    return from_function(h, name, closed=True, periodic_t=True,
                         symmetry=_discrete(np.array([a, b, c])),
                         dimensions={"a": a, "b": b, "c": c, "e1": float(e1), "e2": float(e2)})


def revolution(rng: np.random.Generator, name: str) -> ParametricSurface:
    """A smooth random profile turned about z, base at the origin."""
    height = rng.uniform(0.06, 0.22)
    radius = rng.uniform(WIDTH[0], 0.1) / 2                    # the widest, at its widest
    knots = np.linspace(0.0, height, 6)
    radii = radius * rng.uniform(0.35, 1.0, 6)
    radii[0] = radius * rng.uniform(0.6, 1.0)                  # a base it can stand on
    radii *= radius / radii.max()
    z = np.linspace(0.0, height, 41)
    profile = np.stack([PchipInterpolator(knots, radii)(z), z], axis=-1)
    return surface_of_revolution(profile, name, {"height": height, "radius": radius,
                                                 "radii": radii.tolist()})


def rounded_box(rng: np.random.Generator, name: str) -> ParametricSurface:
    """A box of distinct edges with rounded edges and corners, about the origin."""
    hx = rng.uniform(0.02, 0.055)
    hy = _distinct(rng, 0.015, 0.055, [hx])
    hz = _distinct(rng, 0.025, 0.1, [hx, hy])
    half = np.array([hx, hy, hz])
    rounding = rng.uniform(0.002, 0.4 * half.min())
    core = half - rounding

    def distance(p: np.ndarray) -> np.ndarray:
        q = np.abs(p) - core
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
        return outside + np.minimum(q.max(axis=-1), 0.0) - rounding

    def gradient(p: np.ndarray) -> np.ndarray:
        """The distance's gradient: the unit outward normal of the level set through p."""
        q = np.abs(p) - core
        outside = np.maximum(q, 0.0)
        length = np.linalg.norm(outside, axis=-1, keepdims=True)
        inward = np.eye(3)[np.argmax(q, axis=-1)]
        return np.sign(p) * np.where(length > 0, outside / np.maximum(length, 1e-300), inward)

    def h(s: np.ndarray, t: np.ndarray) -> np.ndarray:
        d = _sphere_directions(s, t)
        # Newton on the distance along each ray, from where it leaves the unrounded box:
        # the distance is convex along the ray, so the steps come down onto the surface.
        with np.errstate(divide="ignore"):
            r = np.min(half / np.abs(d), axis=-1)
        for _ in range(12):
            p = d * r[..., None]
            gap = distance(p)
            if np.all(np.abs(gap) < 1e-15):
                break
            r = r - gap / np.sum(gradient(p) * d, axis=-1)
        return d * r[..., None]

    def partials(s: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """H = d r with distance(H) = 0: r's partials follow from the gradient g,
        ∂r = -r (g · ∂d) / (g · d)."""
        point = h(s, t)
        d = _sphere_directions(s, t)
        r = np.linalg.norm(point, axis=-1, keepdims=True)
        g = gradient(point)
        along = np.sum(g * d, axis=-1, keepdims=True)
        return tuple(r * (dd - d * np.sum(g * dd, axis=-1, keepdims=True) / along)
                     for dd in _sphere_direction_partials(s, t))

    return from_function(h, name, partials=partials, closed=True, periodic_t=True,
                         symmetry=_discrete(half),
                         dimensions={"size": (2 * half).tolist(), "rounding": float(rounding)})


def extrusion(rng: np.random.Generator, name: str) -> ParametricSurface:
    """A star-shaped cross-section swept from z = 0 to its height, with flat caps."""
    height = rng.uniform(0.05, 0.2)
    k = np.arange(2, 5)
    amplitude = rng.uniform(0.0, 0.12, 3)
    phase = rng.uniform(0.0, 2 * np.pi, 3)
    theta = np.linspace(0, 2 * np.pi, 721)
    shape = 1 + (amplitude * np.cos(np.outer(theta, k) + phase)).sum(axis=1)
    r0 = rng.uniform(0.02, 0.05) / shape.max()                # its widest half-width
    edge = (r0, height, r0)                                   # bottom cap, side, top cap
    knots = np.concatenate([[0.0], np.cumsum(edge)]) / sum(edge)

    def section(angle: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        waves = np.multiply.outer(angle, k) + phase
        return (r0 * (1 + (amplitude * np.cos(waves)).sum(axis=-1)),
                -r0 * (amplitude * k * np.sin(waves)).sum(axis=-1))

    def along(s: np.ndarray) -> tuple[np.ndarray, ...]:
        """(ρ, z, dρ/ds, dz/ds): the scale of the section and the height along s."""
        bottom, side = s < knots[1], (s >= knots[1]) & (s < knots[2])
        scale = np.where(bottom, s / knots[1],
                         np.where(side, 1.0, (1 - s) / (1 - knots[2])))
        z = np.where(bottom, 0.0, np.where(side, height * (s - knots[1]) / (knots[2] - knots[1]),
                                           height))
        dscale = np.where(bottom, 1 / knots[1], np.where(side, 0.0, -1 / (1 - knots[2])))
        dz = np.where(side, height / (knots[2] - knots[1]), 0.0)
        return scale, z, dscale, dz

    def h(s: np.ndarray, t: np.ndarray) -> np.ndarray:
        angle = 2 * np.pi * t
        radius, _ = section(angle)
        scale, z, _, _ = along(s)
        return np.stack([scale * radius * np.cos(angle), scale * radius * np.sin(angle), z],
                        axis=-1)

    def partials(s: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        angle = 2 * np.pi * t
        radius, dradius = section(angle)
        scale, _, dscale, dz = along(s)
        c, si = np.cos(angle), np.sin(angle)
        Hs = np.stack([dscale * radius * c, dscale * radius * si, dz], axis=-1)
        Ht = 2 * np.pi * scale[..., None] * np.stack(
            [dradius * c - radius * si, dradius * si + radius * c, np.zeros_like(c)], axis=-1)
        return Hs, Ht

    dimensions = {"height": height, "r0": r0, "amplitude": amplitude.tolist(),
                  "phase": phase.tolist()}
    angles = np.linspace(0, 2 * np.pi, SECTION_POINTS, endpoint=False)
    radii = section(angles)[0]
    polygon = np.stack([radii * np.cos(angles), radii * np.sin(angles)], axis=-1)
    return from_function(h, name, partials=partials, closed=True, periodic_t=True,
                         dimensions=dimensions, section=(polygon, 0.0, height))


_MAKERS = {"superellipsoid": superellipsoid, "revolution": revolution, "box": rounded_box,
           "extrusion": extrusion}


def random_object(family: str, seed: int) -> ParametricSurface:
    """The object of a family drawn from ``seed`` (the same seed, the same object),
    named "<family>_<seed>".

    Raises
    ------
    ValueError
        For an unknown family, or a seed that is not an integer in [0, 2**32 - 1].

    Examples
    --------
    >>> obj = random_object("revolution", 12)
    >>> obj.name, obj.closed
    ('revolution_12', True)
    """
    if family not in _MAKERS:
        raise ValueError(f"unknown object family {family!r}; known: {', '.join(FAMILIES)}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not (
            0 <= seed <= MAX_SEED):
        raise ValueError(f"an object family's seed must be an integer in [0, {MAX_SEED}]; "
                         f"got {seed!r}")
    surface = _MAKERS[family](np.random.default_rng(int(seed)), f"{family}_{seed}")
    surface.dimensions = {"family": family, "seed": int(seed), **surface.dimensions}
    return surface


__all__ = ["FAMILIES", "WIDTH", "HEIGHT", "random_object"]
