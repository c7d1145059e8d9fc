"""The signed distance of points to a closed parametric surface, from dense samples of H.

``SurfaceDistance(obj)`` samples H and its normals N (eq. 42) on a fine (s, t) grid and
answers a query point p with its largest distance to the tangent planes of its
NEIGHBOURS nearest samples s: φ(p) = max (p - H(s)) · N(s), negative inside. Near a
smooth surface (where a hand touches it) this is the distance to the tangent plane at the
nearest sample, accurate to second order in the sample spacing; outside a sharp convex
edge it is the distance to the farther face's plane, less than the true distance but of
the right sign. It is the same for every surface: the library's, the families' and a
user's ``from_function``.
"""

import numpy as np
from scipy.spatial import cKDTree

from .surface import ParametricSurface

#: The (s, t) grid of samples.
SAMPLES = (128, 256)
#: How many nearest samples' tangent planes a point is measured against (the farthest
#: plane counts: outside a sharp edge the nearest sample may lie on the other face).
NEIGHBOURS = 4
#: Points farther (m) than this outside the samples' bounding box are not searched for.
FAR = 0.02
#: The resolution of the mesh whose vertices SurfaceDistance.near also returns.
MESH_RESOLUTION = 64


class SurfaceDistance:
    """Signed distances to a closed surface (see the module docstring).

    Examples
    --------
    >>> from drake_grasp.objects import make_object
    >>> sphere = make_object("sphere")           # radius 0.04 about the origin
    >>> distance, normal = SurfaceDistance(sphere)([[0.0, 0.0, 0.05], [0.0, 0.0, 0.0]])
    >>> np.round(distance, 4).tolist()
    [0.01, -0.04]
    """

    def __init__(self, obj: ParametricSurface, samples: tuple[int, int] = SAMPLES) -> None:
        if not obj.closed:
            raise ValueError(f"a signed distance needs a closed surface; {obj.name} is open")
        s, t = (a.ravel() for a in obj.sample(*samples))
        points, normals = obj.points(s, t), obj.normals(s, t)
        keep = np.all(np.isfinite(normals), axis=-1) & (np.linalg.norm(normals, axis=-1) > 0.5)
        self.points, self.normals = points[keep], normals[keep]
        # The samples and the vertices of the object's mesh (its rims and corners, exactly
        # where its profile has them), for checks from the other side: see near().
        self._surface = np.vstack([self.points, obj.mesh(MESH_RESOLUTION)[0]])
        self._surface_tree = cKDTree(self._surface)
        self._tree = cKDTree(self.points, leafsize=64, balanced_tree=False)
        self._low, self._high = self.points.min(axis=0), self.points.max(axis=0)

    def near(self, centre: np.ndarray, radius: float) -> np.ndarray:
        """The points on the surface (its samples and its mesh's vertices, which hold its
        rims and corners) within ``radius`` of ``centre`` (3,), as (k, 3)."""
        return self._surface[self._surface_tree.query_ball_point(centre, radius)]

    def __call__(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(φ (...,), N (..., 3)): the signed distance of points (..., 3) and the outward
        normal at their nearest samples (φ's gradient). Points more than FAR outside the
        samples' bounding box get their distance to that box instead (less than their
        distance to the surface) and the direction away from it: only the points near
        the object are searched for."""
        points = np.asarray(points, dtype=float)
        flat = points.reshape(-1, 3)
        outward = flat - np.clip(flat, self._low, self._high)
        phi = np.linalg.norm(outward, axis=-1)
        normals = outward / np.maximum(phi, 1e-300)[:, None]
        near = phi <= FAR
        _, index = self._tree.query(flat[near], k=NEIGHBOURS)               # (m, k)
        planes = np.sum((flat[near][:, None] - self.points[index]) * self.normals[index], -1)
        best = np.argmax(planes, axis=1)
        phi[near] = planes[np.arange(len(best)), best]
        normals[near] = self.normals[index[np.arange(len(best)), best]]
        return phi.reshape(points.shape[:-1]), normals.reshape(points.shape)


__all__ = ["SurfaceDistance", "SAMPLES", "FAR", "NEIGHBOURS"]
