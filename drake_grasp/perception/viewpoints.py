"""The sparse-viewpoint model of an object's outline (the model of ICG, SRT3D and M3T):
for each of a few thousand viewing directions, a few hundred points of the outline the
object shows from there, with their edges' directions, in the object's frame O. A
tracker takes the viewpoint nearest to where the camera is and projects its points;
it renders nothing and runs no outline test in its loop. No pydrake here.

Each viewpoint's outline is :class:`~drake_grasp.perception.silhouette.SilhouetteModel`'s
own (the contour generator of the rendered mesh, less the samples a non-convex solid
hides, :meth:`~drake_grasp.perception.silhouette.SilhouetteModel.outline`), seen by a
virtual pinhole camera ``distance`` from the model's centre. A viewpoint stands for the
cameras within a few degrees of it and tens of centimetres nearer or farther, so its
outline is a mesh edge or so off theirs; :func:`exact_outline` is the contour generator
from the camera itself, for a tracker's finer steps.
"""

import hashlib
import os
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..objects import cache_directory, read_cached, write_cached
from .nearest import nearest_within, neighbour_spacing
from .silhouette import Projection, SilhouetteModel

#: How near (px) the nearest viewpoint's outline a contour sample of a non-convex model
#: must project to count as outline (:func:`exact_outline`).
OUTLINE_REACH = 1.0
#: ... and how far its edge may turn from the viewpoint's outline there (the sine): the
#: contour a solid hides meets its outline at an angle.
OUTLINE_TURN = 0.5
#: The virtual camera's focal length (px), less where the object would then span more
#: than twice _MAX_HALF px (a large object near it), and its margin around the
#: projection (px).
_FOCAL = 1000.0
_MAX_HALF = 1500.0
_MARGIN = 8


def sphere_directions(count: int) -> np.ndarray:
    """``count`` unit vectors (count, 3) spread evenly over the sphere (the Fibonacci
    lattice: neighbours about sqrt(4π / count) rad apart)."""
    if not (isinstance(count, (int, np.integer)) and count >= 1):
        raise ValueError(f"count must be a positive integer; got {count!r}")
    i = np.arange(count) + 0.5
    z = 1.0 - 2.0 * i / count
    azimuth = np.pi * (1.0 + 5.0**0.5) * i
    r = np.sqrt(1.0 - z * z)
    return np.stack([r * np.cos(azimuth), r * np.sin(azimuth), z], axis=1)


def _camera_frame(direction: np.ndarray) -> np.ndarray:
    """R_OC (3x3): a camera on ``direction`` from the centre, looking back at it."""
    z = -direction
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


@dataclass(frozen=True)
class Viewpoints:
    """The outline of an object from each of ``directions``.

    Attributes
    ----------
    directions : (V, 3)
        Unit vectors in O from the model's centre towards each viewpoint's camera.
    points, tangents : (V, n, 3) float32
        Each viewpoint's outline points in O and their edges' unit directions, oriented
        as :meth:`~drake_grasp.perception.silhouette.SilhouetteModel.outline_tangents`
        orients them; a viewpoint with fewer than n points repeats its last.
    counts : (V,) int
        How many of each viewpoint's n points are its own.
    center : (3,)
        The model's centre, in O.
    distance : float
        The virtual camera's distance (m) from the centre.
    """

    directions: np.ndarray
    points: np.ndarray
    tangents: np.ndarray
    counts: np.ndarray
    center: np.ndarray
    distance: float

    def nearest(self, camera_O: np.ndarray) -> int:
        """The index of the viewpoint nearest the direction of the camera centre
        ``camera_O`` (3,), in O."""
        return int(np.argmax(self.directions @ (np.asarray(camera_O) - self.center)))

    def outline(self, camera_O: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(points, tangents), (k, 3) each in O, of the viewpoint nearest ``camera_O``."""
        k = self.nearest(camera_O)
        n = self.counts[k]
        return self.points[k, :n], self.tangents[k, :n]


def exact_outline(model: SilhouetteModel, viewpoints: Viewpoints, camera_O: np.ndarray,
                  count: int, project: Projection, interior: np.ndarray | None = None
                  ) -> tuple[np.ndarray, np.ndarray]:
    """(points, tangents), (k, 3) each in O, of the outline seen from ``camera_O`` itself:
    the mesh's contour generator there, thinned evenly to at most ``count`` samples.

    A non-convex model's contour samples that its solid hides are dropped: those on the
    ``interior`` edges (indices into the model's ``edge_vertices``, from
    :func:`interior_edges` at a nearby pose), or without them by the nearest viewpoint:
    a sample is kept when its projection (``project(points_O) -> (N, 2)`` pixels) lies
    within one spacing of the viewpoint's projected points, within
    :data:`OUTLINE_REACH` px of the nearest one's tangent line and along it
    (:data:`OUTLINE_TURN`); the contour a solid hides lies inside the outline, and
    meets it at an angle.
    """
    samples, front = model.contour(camera_O)
    if interior is not None:
        keep = model.off_edges(samples, interior)
        samples, front = samples[keep], front[keep]
    elif not model.convex and len(samples):
        points, tangents = viewpoints.outline(camera_O)
        if len(points) < 2:
            return np.zeros((0, 3)), np.zeros((0, 3))
        edges = model.edge_vertices[model.sample_edges[samples]]
        n, m = len(points), len(samples)
        near, ahead, uv, start, end = np.split(project(np.concatenate([
            points, points + 1e-4 * tangents, model.points[samples],
            model.vertices[edges[:, 0]], model.vertices[edges[:, 1]]])),
            [n, 2 * n, 2 * n + m, 2 * n + 2 * m])
        along = ahead - near
        along /= np.maximum(np.linalg.norm(along, axis=1, keepdims=True), 1e-12)
        spacing = float(np.median(neighbour_spacing(near, near)))
        direction = end - start
        direction /= np.maximum(np.linalg.norm(direction, axis=1, keepdims=True), 1e-12)
        # Within max(OUTLINE_REACH, spacing) px of a viewpoint point, that one included.
        nearest, _ = nearest_within(near, uv, np.nextafter(max(OUTLINE_REACH, spacing), np.inf))
        found = np.flatnonzero(nearest >= 0)
        offset = uv[found] - near[nearest[found]]
        at = along[nearest[found]]
        across = np.abs(offset[:, 0] * at[:, 1] - offset[:, 1] * at[:, 0])
        turn = np.abs(direction[found, 0] * at[:, 1] - direction[found, 1] * at[:, 0])
        keep = found[(across <= OUTLINE_REACH) & (turn <= OUTLINE_TURN)]
        samples, front = samples[keep], front[keep]
    samples, front = _thin(samples, front, count)
    return model.points[samples], model.outline_tangents(samples, front, camera_O)


def interior_edges(model: SilhouetteModel, camera_O: np.ndarray, project: Projection,
                   shape: tuple[int, int]) -> np.ndarray:
    """The contour edges (sorted indices into ``edge_vertices``) that a non-convex
    model's solid hides from ``camera_O``, by its own outline test on an image of
    ``shape`` (h, w) (:meth:`~.silhouette.SilhouetteModel.outline`); none for a convex
    one."""
    if model.convex:
        return np.zeros(0, dtype=int)
    samples, front = model.contour(camera_O)
    keep = model.outline(samples, front, project(model.points[samples]), project, shape)
    return np.unique(model.sample_edges[samples[~keep]])


def _thin(samples: np.ndarray, front: np.ndarray, count: int
          ) -> tuple[np.ndarray, np.ndarray]:
    """At most ``count`` of the contour samples and their front vertices, evenly."""
    if len(samples) <= count:
        return samples, front
    pick = _thinned(len(samples), count)
    return samples[pick], front[pick]


@lru_cache(maxsize=4096)
def _thinned(total: int, count: int) -> np.ndarray:
    """The ``count`` of ``total`` samples :func:`_thin` keeps, evenly from the first to
    the last (read-only: one array serves every call)."""
    pick = np.linspace(0, total - 1, count).round().astype(int)
    pick.flags.writeable = False
    return pick


def _outline_of(model: SilhouetteModel, direction: np.ndarray, distance: float,
                count: int) -> tuple[np.ndarray, np.ndarray]:
    """Up to ``count`` outline points and their tangents (in O) from ``direction``."""
    R_OC = _camera_frame(direction)
    camera = model.center + distance * direction
    radius = model.radius
    focal = min(_FOCAL, _MAX_HALF * (distance - radius) / radius)
    half = int(np.ceil(focal * radius / (distance - radius))) + _MARGIN
    size = 2 * half + 1

    def project(points_O: np.ndarray) -> np.ndarray:
        local = (points_O - camera) @ R_OC
        return focal * local[:, :2] / local[:, 2:3] + half

    samples, front = model.contour(camera)
    keep = model.outline(samples, front, project(model.points[samples]), project,
                         (size, size))
    samples, front = _thin(samples[keep], front[keep], count)
    return model.points[samples], model.outline_tangents(samples, front, camera)


def build_viewpoints(model: SilhouetteModel, count: int = 2000, points: int = 200,
                     distance: float = 0.6) -> Viewpoints:
    """The outline of ``model`` from ``count`` directions, ``points`` points each (the
    contour's samples, evenly thinned), seen from ``distance`` (m)."""
    if not (isinstance(points, (int, np.integer)) and points >= 3):
        raise ValueError(f"points must be an integer >= 3; got {points!r}")
    if not distance > model.radius:
        raise ValueError(f"distance must exceed the model's radius ({model.radius:.3f} m); "
                         f"got {distance!r}")
    directions = sphere_directions(count)
    all_points = np.zeros((count, points, 3), dtype=np.float32)
    all_tangents = np.zeros((count, points, 3), dtype=np.float32)
    counts = np.zeros(count, dtype=int)
    for k, direction in enumerate(directions):
        p, t = _outline_of(model, direction, distance, points)
        counts[k] = len(p)
        if len(p):
            all_points[k, :len(p)], all_tangents[k, :len(p)] = p, t
            all_points[k, len(p):], all_tangents[k, len(p):] = p[-1], t[-1]
    return Viewpoints(directions, all_points, all_tangents, counts, model.center.copy(),
                      float(distance))


def _source_digest() -> str:
    """A digest of the code that computes viewpoints (this module, the silhouette model
    and what its outline test draws with), so a cached model from other code is never
    read back."""
    package = Path(__file__).resolve().parents[1]
    digest = hashlib.sha1()
    for name in ("perception/viewpoints.py", "perception/silhouette.py", "vectors.py",
                 "objects/sdf.py"):
        digest.update((package / name).read_bytes())
    return digest.hexdigest()


def cached_viewpoints(model: SilhouetteModel, name: str, count: int = 2000,
                      points: int = 200, distance: float = 0.6,
                      cache_dir: str | os.PathLike[str] | None = None) -> Viewpoints:
    """:func:`build_viewpoints`, cached on disk under ``cache_dir`` (default: the
    objects' cache directory's sibling ``viewpoints``), keyed by the model's mesh, the
    arguments and a digest of the code; a second call reads it back at once."""
    digest = hashlib.sha1(model.vertices.round(9).tobytes())
    digest.update(model.triangles.tobytes())
    digest.update(repr((_source_digest(), count, points, float(distance))).encode())
    folder = Path(cache_dir or cache_directory().parent / "viewpoints")
    path = folder / f"{name}_{digest.hexdigest()[:20]}.pkl"
    cached = read_cached(path, Viewpoints)
    if cached is not None:
        return cached
    viewpoints = build_viewpoints(model, count, points, distance)
    write_cached(path, viewpoints)
    return viewpoints


__all__ = ["Viewpoints", "build_viewpoints", "cached_viewpoints", "exact_outline",
           "interior_edges", "sphere_directions"]
