"""The object library: the paper's Table 1 and the solids a user grasps.

Frames O (docs/conventions.md): surfaces of revolution (cylinder, disk, bottle, cup,
surface_of_revolution) have z along the axis and the origin at the centre of the base;
a box's axes run along its edges with the origin at its centre; a sphere's origin is its
centre. Dimensions are in metres.
"""

from collections.abc import Callable
from itertools import permutations, product
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .mesh import box_mesh, revolution_mesh
from .surface import ParametricSurface, PartialsFunction, Primitive, SurfaceFunction
from .symmetry import Symmetry


def _positive(name: str, value: float, low: float = 0.0) -> float:
    value = float(value)
    if not np.isfinite(value) or value <= low:
        raise ValueError(f"{name} must be a finite length > {low:g} m; got {value!r}")
    return value


def _orientation(h: SurfaceFunction, partials: PartialsFunction | None, center: ArrayLike,
                 closed: bool) -> int:
    """+1 or -1: the sign that makes eq. (42) point away from ``center`` on average."""
    probe = ParametricSurface(h, "probe", partials=partials, closed=closed)
    s, t = probe.sample(8, 8)
    normals = probe.normals(s, t)
    outward = np.sum(normals * (probe.points(s, t) - center), axis=-1).mean()
    return 1 if outward > 0 else -1


# ---- surfaces of revolution ------------------------------------------------------------

def _closed_profile(profile: Any) -> np.ndarray:
    profile = np.asarray(profile, dtype=float)
    if profile.ndim != 2 or profile.shape[1] != 2 or len(profile) < 2:
        raise ValueError(f"profile must be an (n, 2) array of (radius, height), n >= 2; "
                         f"got shape {profile.shape}")
    if not np.isfinite(profile).all():
        raise ValueError("profile has non-finite entries")
    if np.any(profile[:, 0] < 0):
        raise ValueError(f"profile radii must be >= 0; got {profile[:, 0].min():g}")
    if profile[0, 0] > 0:
        profile = np.vstack([[0.0, profile[0, 1]], profile])
    if profile[-1, 0] > 0:
        profile = np.vstack([profile, [0.0, profile[-1, 1]]])
    steps = np.linalg.norm(np.diff(profile, axis=0), axis=1)
    profile = profile[np.concatenate([[True], steps > 1e-12])]
    if len(profile) < 3 or profile[:, 0].max() == 0:
        raise ValueError("profile encloses no area: it needs a point off the axis")
    return profile


def surface_of_revolution(profile: ArrayLike, name: str = "surface_of_revolution",
                          dimensions: dict[str, Any] | None = None,
                          symmetry: Symmetry | None = None,
                          primitive: Primitive | None = None) -> ParametricSurface:
    """The closed solid whose profile (n, 2) of (radius, height) turns about z.

    The profile is closed with caps where it does not start or end on the axis. H(s, t)
    runs along the profile by arc length in s and around the axis in t; partial
    derivatives are analytic (piecewise, per profile segment). ``symmetry`` defaults
    to every rotation about z (pass one with a flip for a profile symmetric in height).
    """
    profile = _closed_profile(profile)
    lengths = np.linalg.norm(np.diff(profile, axis=0), axis=1)
    knots = np.concatenate([[0.0], np.cumsum(lengths)]) / lengths.sum()
    slopes = np.diff(profile, axis=0) / np.diff(knots)[:, None]      # d(r, z)/ds per segment

    def segment(s):
        return np.clip(np.searchsorted(knots, s, side="right") - 1, 0, len(slopes) - 1)

    def rz(s):
        k = segment(s)
        return profile[k] + slopes[k] * (s - knots[k])[..., None]

    def h(s, t):
        r, z = np.moveaxis(rz(s), -1, 0)
        r = np.maximum(r, 0.0)          # exactly 0 on the axis, not -1e-17
        angle = 2 * np.pi * t
        return np.stack([r * np.cos(angle), r * np.sin(angle), z], axis=-1)

    def partials(s, t):
        r, _ = np.moveaxis(rz(s), -1, 0)
        r = np.maximum(r, 0.0)
        dr, dz = np.moveaxis(slopes[segment(s)], -1, 0)
        angle = 2 * np.pi * t
        c, si = np.cos(angle), np.sin(angle)
        Hs = np.stack([dr * c, dr * si, dz], axis=-1)
        Ht = 2 * np.pi * np.stack([-r * si, r * c, np.zeros_like(r)], axis=-1)
        return Hs, Ht

    axis_center = np.array([0.0, 0.0, profile[:, 1].mean()])
    return ParametricSurface(
        h, name, dimensions if dimensions is not None else {"profile": profile.tolist()},
        partials=partials, orientation=_orientation(h, partials, axis_center, True),
        mesher=lambda resolution: revolution_mesh(profile, 2 * resolution),
        symmetry=symmetry or Symmetry("axial", axis=np.array([0.0, 0.0, 1.0])), closed=True,
        profile=profile, periodic_t=True, primitive=primitive)


def _turn_over_symmetry(height: float) -> Symmetry:
    """Rotations about z, and the half turn about x through mid-height: a cylinder's."""
    return Symmetry("axial", axis=np.array([0.0, 0.0, 1.0]),
                    rotations=np.stack([np.eye(3), np.diag([1.0, -1.0, -1.0])]),
                    center=np.array([0.0, 0.0, height / 2]))


def cylinder(radius: float = 0.03, height: float = 0.12) -> ParametricSurface:
    """A closed cylinder (with caps), axis z, base at the origin."""
    r, h = _positive("radius", radius), _positive("height", height)
    return surface_of_revolution([[0.0, 0.0], [r, 0.0], [r, h], [0.0, h]], "cylinder",
                                 {"radius": r, "height": h}, _turn_over_symmetry(h),
                                 Primitive("cylinder", (r, h), (0.0, 0.0, h / 2)))


def disk(radius: float = 0.05, thickness: float = 0.01) -> ParametricSurface:
    """A flat cylinder (the paper's disk of fig. 8)."""
    r, h = _positive("radius", radius), _positive("thickness", thickness)
    return surface_of_revolution([[0.0, 0.0], [r, 0.0], [r, h], [0.0, h]], "disk",
                                 {"radius": r, "thickness": h}, _turn_over_symmetry(h),
                                 Primitive("cylinder", (r, h), (0.0, 0.0, h / 2)))


def cup(bottom_radius: float = 0.028, top_radius: float = 0.038,
        height: float = 0.10) -> ParametricSurface:
    """A tapered glass, as a closed solid frustum."""
    r0, r1 = _positive("bottom_radius", bottom_radius), _positive("top_radius", top_radius)
    h = _positive("height", height)
    return surface_of_revolution([[0.0, 0.0], [r0, 0.0], [r1, h], [0.0, h]], "cup",
                                 {"bottom_radius": r0, "top_radius": r1, "height": h})


def bottle(radius: float = 0.035, height: float = 0.22, neck_radius: float = 0.013,
           neck_height: float = 0.06, shoulder_height: float = 0.04,
           shoulder_points: int = 16) -> ParametricSurface:
    """A bottle: a cylindrical body, a smooth (cosine) shoulder and a cylindrical neck."""
    r, h = _positive("radius", radius), _positive("height", height)
    rn = _positive("neck_radius", neck_radius)
    hn, hs = _positive("neck_height", neck_height), _positive("shoulder_height", shoulder_height)
    if rn >= r:
        raise ValueError(f"neck_radius {rn:g} m must be smaller than radius {r:g} m")
    body = h - hn - hs
    if body <= 0:
        raise ValueError(f"neck_height + shoulder_height = {hn + hs:g} m must be below the "
                         f"height {h:g} m")
    u = np.linspace(0, 1, shoulder_points)
    shoulder = np.stack([rn + (r - rn) * 0.5 * (1 + np.cos(np.pi * u)), body + hs * u], 1)
    profile = np.vstack([[[0.0, 0.0], [r, 0.0]], shoulder, [[rn, h], [0.0, h]]])
    return surface_of_revolution(profile, "bottle", {
        "radius": r, "height": h, "neck_radius": rn, "neck_height": hn,
        "shoulder_height": hs})


# ---- sphere and box -------------------------------------------------------------------

def _sphere_directions(s: np.ndarray, t: np.ndarray) -> np.ndarray:
    polar, azimuth = np.pi * s, 2 * np.pi * t
    return np.stack([np.sin(polar) * np.cos(azimuth), np.sin(polar) * np.sin(azimuth),
                     -np.cos(polar)], axis=-1)


def _sphere_direction_partials(s: np.ndarray,
                               t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    polar, azimuth = np.pi * s, 2 * np.pi * t
    ds = np.pi * np.stack([np.cos(polar) * np.cos(azimuth), np.cos(polar) * np.sin(azimuth),
                           np.sin(polar)], axis=-1)
    dt = 2 * np.pi * np.stack([-np.sin(polar) * np.sin(azimuth),
                               np.sin(polar) * np.cos(azimuth), np.zeros_like(polar)], axis=-1)
    return ds, dt


def sphere(radius: float = 0.04) -> ParametricSurface:
    """A sphere centred at the origin; s runs pole to pole, t around z."""
    r = _positive("radius", radius)

    def h(s, t):
        return r * _sphere_directions(s, t)

    def partials(s, t):
        ds, dt = _sphere_direction_partials(s, t)
        return r * ds, r * dt

    return ParametricSurface(h, "sphere", {"radius": r}, partials=partials,
                             orientation=_orientation(h, partials, np.zeros(3), True),
                             symmetry=Symmetry("spherical"), closed=True, periodic_t=True,
                             primitive=Primitive("sphere", (r,)))


def _box_rotations(size: ArrayLike) -> np.ndarray:
    """The proper rotations (signed permutations, det +1) that map the box to itself."""
    size = np.asarray(size)
    rotations = []
    for perm in permutations(range(3)):
        for signs in product((1, -1), repeat=3):
            R = np.zeros((3, 3))
            R[range(3), perm] = signs
            if np.linalg.det(R) > 0 and np.allclose(np.abs(R) @ size, size):
                rotations.append(R)
    return np.array(rotations)


def box(size: ArrayLike = (0.06, 0.06, 0.12)) -> ParametricSurface:
    """A box with edges along x, y, z and its centre at the origin.

    H is the radial projection of the sphere's parametrisation onto the box, with
    analytic partials inside each face (the edges are where the face changes).
    """
    size = np.asarray(size, dtype=float)
    if size.shape != (3,):
        raise ValueError(f"size must be (x, y, z); got shape {size.shape}")
    for axis, value in zip("xyz", size):
        _positive(f"size[{axis}]", value)
    half = size / 2

    def face_scale(d):
        ratios = np.abs(d) / half
        face = np.argmax(ratios, axis=-1)
        return face, 1.0 / np.take_along_axis(ratios, face[..., None], axis=-1)[..., 0]

    def h(s, t):
        d = _sphere_directions(s, t)
        _, scale = face_scale(d)
        return d * scale[..., None]

    def partials(s, t):
        d = _sphere_directions(s, t)
        face, scale = face_scale(d)
        dk = np.take_along_axis(d, face[..., None], axis=-1)
        out = []
        for dd in _sphere_direction_partials(s, t):
            ddk = np.take_along_axis(dd, face[..., None], axis=-1)
            out.append(scale[..., None] * (dd - d * ddk / dk))
        return tuple(out)

    return ParametricSurface(
        h, "box", {"size": tuple(size.tolist())}, partials=partials,
        orientation=_orientation(h, partials, np.zeros(3), True),
        mesher=lambda resolution: box_mesh(size), closed=True, periodic_t=True,
        symmetry=Symmetry("discrete", rotations=_box_rotations(size)),
        primitive=Primitive("box", tuple(size.tolist())))


# ---- the paper's Table 1 and user surfaces ---------------------------------------------

def particle(position: ArrayLike = (0.03, 0.04, 0.05)) -> ParametricSurface:
    """Table 1's particle H = 3 e1 + 4 e2 + 5 e3 (in cm): a single point, no area."""
    position = np.asarray(position, dtype=float)

    def h(s, t):
        return np.broadcast_to(position, np.shape(s) + (3,)).copy()

    return ParametricSurface(h, "particle", {"position": tuple(position.tolist())})


def table1_cylinder(radius: float = 0.03, height: float = 0.12) -> ParametricSurface:
    """Table 1's cylinder side H = cos(2πt) e1 + sin(2πt) e2 + s e3, scaled (no caps).

    The paper writes cos(t), sin(t) with t ∈ [0, 1], an arc of one radian; we scale t
    by 2π so that s, t ∈ [0, 1] cover the whole side.
    """
    r, hgt = _positive("radius", radius), _positive("height", height)

    def h(s, t):
        angle = 2 * np.pi * t
        return np.stack([r * np.cos(angle), r * np.sin(angle), hgt * s], axis=-1)

    return ParametricSurface(h, "table1_cylinder", {"radius": r, "height": hgt},
                             orientation=_orientation(h, None, np.zeros(3), False),
                             symmetry=Symmetry("axial", axis=np.array([0.0, 0.0, 1.0])),
                             periodic_t=True)


def plane_patch(unit: float = 0.01) -> ParametricSurface:
    """Table 1's plane H = t e1 + s e2 + (3s + 4t + 2) e3, in units of ``unit`` metres."""
    u = _positive("unit", unit)

    def h(s, t):
        return u * np.stack([t, s, 3 * s + 4 * t + 2], axis=-1)

    return ParametricSurface(h, "plane_patch", {"unit": u})


def from_function(h: SurfaceFunction, name: str = "user_surface",
                  partials: PartialsFunction | None = None, closed: bool = False,
                  orientation: int | None = None, symmetry: Symmetry = Symmetry(),
                  dimensions: dict[str, Any] | None = None,
                  periodic_t: bool = False,
                  section: tuple[np.ndarray, float, float] | None = None) -> ParametricSurface:
    """A user's own surface H(s, t).

    Parameters
    ----------
    h : callable
        ``h(s, t)`` takes two float arrays of equal shape (values in [0, 1]) and
        returns ``(..., 3)`` points in metres in the object's frame.
    partials : callable, optional
        Analytic ``(∂H/∂s, ∂H/∂t)``; numeric otherwise.
    closed : bool
        Whether H covers a closed solid's whole boundary; then eq. (42) is oriented
        away from the surface's centre, and the mesh and mass properties are the
        solid's. An open surface keeps eq. (42)'s sign unless ``orientation = -1``.
    periodic_t : bool
        Whether H(s, 0) = H(s, 1), so that grasp searches may wrap t.
    section : ((n, 2) array, float, float), optional
        For a solid swept along z: its cross-section (counter-clockwise, star-shaped about
        the z axis) and the heights it is swept between; its collision model is then the
        exact union of convex prisms rather than the hull.

    Examples
    --------
    >>> import numpy as np
    >>> egg = from_function(lambda s, t: np.stack([
    ...     0.03 * np.sin(np.pi * s) * np.cos(2 * np.pi * t),
    ...     0.03 * np.sin(np.pi * s) * np.sin(2 * np.pi * t),
    ...     -0.045 * np.cos(np.pi * s)], axis=-1), name="egg", closed=True)
    >>> bool(np.allclose(egg.normals(0.5, 0.0), [1.0, 0.0, 0.0]))
    True
    """
    probe = ParametricSurface(h, name, partials=partials)
    probe.points(*probe.sample(4, 4))   # checks shape and finiteness early
    if orientation is None:
        center = probe.center_of_mass()
        orientation = _orientation(h, partials, center, closed) if closed else 1
    return ParametricSurface(h, name, dimensions or {}, partials=partials,
                             orientation=orientation, symmetry=symmetry, closed=closed,
                             periodic_t=periodic_t, section=section)


LIBRARY: dict[str, Callable[..., ParametricSurface]] = {
    "cylinder": cylinder, "box": box, "sphere": sphere, "disk": disk, "bottle": bottle,
    "cup": cup, "surface_of_revolution": surface_of_revolution, "particle": particle,
    "table1_cylinder": table1_cylinder, "plane_patch": plane_patch,
}
#: The solids a user grasps (closed, with physics), by name.
GRASPABLE = ("cylinder", "box", "sphere", "disk", "bottle", "cup")


def make_object(kind: str, **dimensions: Any) -> ParametricSurface:
    """An object of the library by name, e.g. ``make_object("bottle", radius=0.04)``.

    Raises
    ------
    ValueError
        For an unknown kind or dimensions it does not take, or bad dimensions.
    """
    try:
        constructor = LIBRARY[kind]
    except KeyError:
        raise ValueError(f"unknown object kind {kind!r}; known: {sorted(LIBRARY)}") from None
    try:
        return constructor(**dimensions)
    except TypeError as error:
        raise ValueError(f"make_object({kind!r}): {error}") from None
