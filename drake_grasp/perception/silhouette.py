"""The object's silhouette from its model (sec. 6): the contour generator of the mesh
that Drake renders, seen from a camera centre and sampled densely, and the projected
solid as a raster. No pydrake here.

The contour generator of a closed mesh seen from a point c is the set of edges whose
two faces face c differently (one towards it, one away). Edges between coplanar faces
never are, and are dropped once. For a convex solid every contour point lies on the
outline of its projection; for a non-convex one some lie inside it (the neck of a
bottle seen from above, in front of its shoulder) or behind the solid, and
:meth:`SilhouetteModel.outline` removes them with a raster of the projected solid.
"""

from collections.abc import Callable

import cv2
import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import ConvexHull

from ..objects.mesh import mass_properties
from ..objects.surface import ParametricSurface
from .compiled import compiled

#: Sub-pixel bits of cv2's polygon filling.
_SHIFT = 4
#: Most vertices of one convex piece that a raster draws.
MAX_PIECE_VERTICES = 64
#: How far (px) from a contour point its outline test looks, outwards and inwards, and
#: how much finer than the image its raster is: FINE_OUTLINE where the raster is the
#: mesh's own solid (its triangles, or an extrusion's convex wedges), COARSE_OUTLINE where it
#: is drawn from rings thinned to MAX_PIECE_VERTICES (a solid of revolution: 0.2 mm
#: inside its widest ring). A hidden fold edge (an extrusion's slight dent seen edge-on)
#: can lie 1 px inside the outline: the coarse probe keeps it as outline.
FINE_OUTLINE = (0.6, 4)
COARSE_OUTLINE = (1.5, 1)

#: ``project(points_O) -> (M, 2)``: pixels of points (M, 3) of O in one camera.
Projection = Callable[[np.ndarray], np.ndarray]


@compiled
def _contour(face_normals: np.ndarray, face_offsets: np.ndarray, edge_faces: np.ndarray,
             edge_thirds: np.ndarray, sample_starts: np.ndarray, sample_counts: np.ndarray,
             camera: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:meth:`SilhouetteModel.contour`, compiled: one pass over the faces, two over the
    edges, none over the samples of edges off the contour."""
    facing = np.empty(len(face_offsets), dtype=np.bool_)
    for f in range(len(face_offsets)):
        facing[f] = (face_normals[f, 0] * camera[0] + face_normals[f, 1] * camera[1]
                     + face_normals[f, 2] * camera[2] > face_offsets[f])
    total = 0
    for e in range(len(edge_faces)):
        a, b = edge_faces[e, 0], edge_faces[e, 1]
        if facing[a] != facing[b] or a == b:
            total += sample_counts[e]
    samples = np.empty(total, dtype=np.intp)
    front = np.empty(total, dtype=np.intp)
    k = 0
    for e in range(len(edge_faces)):
        a, b = edge_faces[e, 0], edge_faces[e, 1]
        if facing[a] != facing[b] or a == b:
            third = edge_thirds[e, 0] if facing[a] else edge_thirds[e, 1]
            for sample in range(sample_starts[e], sample_starts[e] + sample_counts[e]):
                samples[k] = sample
                front[k] = third
                k += 1
    return samples, front


@compiled
def _outline_tangents(vertices: np.ndarray, edge_vertices: np.ndarray,
                      sample_edges: np.ndarray, points: np.ndarray, samples: np.ndarray,
                      front: np.ndarray, camera: np.ndarray) -> np.ndarray:
    """:meth:`SilhouetteModel.outline_tangents`, compiled."""
    out = np.empty((len(samples), 3))
    for k in range(len(samples)):
        sample = samples[k]
        a, b = edge_vertices[sample_edges[sample], 0], edge_vertices[sample_edges[sample], 1]
        tx, ty, tz = (vertices[b, 0] - vertices[a, 0], vertices[b, 1] - vertices[a, 1],
                      vertices[b, 2] - vertices[a, 2])
        length = np.sqrt(tx * tx + ty * ty + tz * tz)
        tx, ty, tz = tx / length, ty / length, tz / length
        rx, ry, rz = (points[sample, 0] - camera[0], points[sample, 1] - camera[1],
                      points[sample, 2] - camera[2])
        nx, ny, nz = ty * rz - tz * ry, tz * rx - tx * rz, tx * ry - ty * rx
        inward = ((vertices[front[k], 0] - points[sample, 0]) * nx
                  + (vertices[front[k], 1] - points[sample, 1]) * ny
                  + (vertices[front[k], 2] - points[sample, 2]) * nz) > 0
        sign = -1.0 if inward else 1.0
        out[k, 0], out[k, 1], out[k, 2] = sign * tx, sign * ty, sign * tz
    return out


@compiled
def edge_normals(a: np.ndarray, b: np.ndarray, front: np.ndarray) -> np.ndarray:
    """Unit normals (N, 2) of projected edges from a to b (N, 2), away from the
    projected ``front`` vertices (:meth:`SilhouetteModel.image_normals`); compiled, and
    callable from other kernels."""
    normal = np.empty_like(a)
    for k in range(len(a)):
        nu, nv = b[k, 1] - a[k, 1], a[k, 0] - b[k, 0]
        length = max(np.sqrt(nu * nu + nv * nv), 1e-12)
        nu, nv = nu / length, nv / length
        if (front[k, 0] - a[k, 0]) * nu + (front[k, 1] - a[k, 1]) * nv > 0:
            nu, nv = -nu, -nv
        normal[k, 0], normal[k, 1] = nu, nv
    return normal


@compiled
def _on_raster(raster: np.ndarray, scale: float, low: np.ndarray, u: float, v: float) -> bool:
    """Whether the pixel of ``raster`` (``scale`` times finer than the image, its [0, 0]
    at image pixel ``low``) nearest the image point (u, v) is on the projected solid."""
    pu = int(np.rint(scale * (u - low[0])))
    pv = int(np.rint(scale * (v - low[1])))
    return 0 <= pu < raster.shape[1] and 0 <= pv < raster.shape[0] and raster[pv, pu]


@compiled
def _probed(samples_uv: np.ndarray, normal: np.ndarray, probe: float, scale: float,
            low: np.ndarray, raster: np.ndarray) -> np.ndarray:
    """:meth:`SilhouetteModel.outline`'s test of each sample, compiled: the point
    ``probe`` px outwards along its ``normal`` is off the ``raster`` of the projected
    solid (:func:`_on_raster`), and the point as far inwards is on it."""
    keep = np.empty(len(samples_uv), dtype=np.bool_)
    for k in range(len(samples_uv)):
        u, v = samples_uv[k, 0], samples_uv[k, 1]
        du, dv = probe * normal[k, 0], probe * normal[k, 1]
        keep[k] = (not _on_raster(raster, scale, low, u + du, v + dv)
                   and _on_raster(raster, scale, low, u - du, v - dv))
    return keep


class SilhouetteModel:
    """The contour samples of an object's visual mesh.

    Parameters
    ----------
    obj : ParametricSurface
    resolution : int
        The mesh resolution; ``object_sdf``'s default (48) makes this the very mesh
        that is rendered.
    spacing : float
        Largest distance (m) between contour samples along an edge.
    """

    def __init__(self, obj: ParametricSurface, resolution: int = 48,
                 spacing: float = 0.002) -> None:
        vertices, triangles = obj.mesh(resolution)
        self._sample(vertices, triangles, spacing)
        hull = ConvexHull(self.vertices)
        volume = mass_properties(self.vertices, self.triangles).volume
        #: Whether the solid is convex (its hull adds less than 1e-6 of its volume).
        self.convex = bool(hull.volume - volume <= 1e-6 * hull.volume)
        rings = None if self.convex else self._revolution_pieces(obj)
        pieces: list[np.ndarray] | None
        if self.convex:
            hull_vertices = self.vertices[np.unique(hull.simplices)]
            pieces = [hull_vertices[::max(1, len(hull_vertices) // MAX_PIECE_VERTICES)]]
        else:
            pieces = rings or self._extrusion_pieces(obj)
        #: The outline test's (probe px, raster scale): see FINE_OUTLINE.
        self.outline_test = COARSE_OUTLINE if rings else FINE_OUTLINE
        self._raster(pieces)

    @classmethod
    def from_pieces(cls, vertices: ArrayLike, triangles: ArrayLike,
                    pieces: list[np.ndarray], spacing: float = 0.002) -> "SilhouetteModel":
        """The model of a union of closed convex solids (the hand's links): one mesh of
        them all, ``pieces`` the vertex indices of each solid. Not convex as a whole: the
        outline test drops the contour samples that fall inside another piece's
        projection."""
        model = cls.__new__(cls)
        model._sample(vertices, triangles, spacing)
        model.convex = False
        model.outline_test = FINE_OUTLINE
        model._raster([model.vertices[p] for p in pieces])
        return model

    def _sample(self, vertices: ArrayLike, triangles: ArrayLike, spacing: float) -> None:
        """The mesh's faces, its crease edges and the contour samples along them."""
        if not spacing > 0:
            raise ValueError(f"spacing must be > 0 m; got {spacing!r}")
        self.vertices = np.asarray(vertices, dtype=float)
        self.triangles = np.asarray(triangles)
        corners = self.vertices[self.triangles]
        normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        keep = np.linalg.norm(normals, axis=1) > 1e-14
        self.triangles, corners, normals = self.triangles[keep], corners[keep], normals[keep]
        self.face_normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
        self.face_offsets = np.sum(self.face_normals * corners[:, 0], axis=1)

        edges, faces, thirds = self._edges()
        self.edge_vertices, self.edge_faces, self.edge_thirds = edges, faces, thirds
        lengths = np.linalg.norm(self.vertices[edges[:, 1]] - self.vertices[edges[:, 0]], axis=1)
        counts = np.maximum(1, np.ceil(lengths / spacing).astype(int))
        self.sample_edges = np.repeat(np.arange(len(edges)), counts)
        #: Each edge's samples are ``edge_sample_counts`` of them from
        #: ``edge_sample_starts``: ``sample_edges`` is sorted.
        self.edge_sample_starts = np.cumsum(counts) - counts
        self.edge_sample_counts = counts
        starts = np.repeat(self.edge_sample_starts, counts)
        fractions = (np.arange(counts.sum()) - starts + 0.5) / counts[self.sample_edges]
        a, b = self.vertices[edges[self.sample_edges, 0]], self.vertices[edges[self.sample_edges, 1]]
        #: Contour sample points (S, 3) in O, ``sample_edges`` (S,) their edges.
        self.points = a + fractions[:, None] * (b - a)
        #: The centre of the mesh's bounding box, in O, and the largest distance (m) of
        #: a vertex from it.
        self.center = 0.5 * (self.vertices.min(axis=0) + self.vertices.max(axis=0))
        self.radius = float(np.max(np.linalg.norm(self.vertices - self.center, axis=1)))

    def _raster(self, pieces: list[np.ndarray] | None) -> None:
        """What the outline test's raster is drawn from (see :meth:`rasterize`)."""
        #: The vertices (K, 3) the raster is drawn from, and either ``pieces``: index
        #: sets into them whose convex hulls are convex parts that cover the solid, or
        #: ``raster_triangles`` (T, 3): the mesh's own triangles, of which a raster draws
        #: those that face the camera (their union is the projected closed solid).
        self.raster_triangles: np.ndarray | None = None
        if pieces:
            self.raster_vertices = np.concatenate(pieces)
            ends = np.cumsum([len(p) for p in pieces])
            self.pieces = [np.arange(end - len(p), end) for p, end in zip(pieces, ends)]
        else:
            self.raster_vertices, self.raster_triangles = self.vertices, self.triangles
            self.pieces = []

    def _edges(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Edges (E, 2) between faces that are not coplanar, their two faces (E, 2),
        and each face's vertex off the edge (E, 2). Open edges get one face twice."""
        tri = self.triangles
        pairs = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
        third = np.concatenate([tri[:, 2], tri[:, 0], tri[:, 1]])
        face = np.tile(np.arange(len(tri)), 3)
        key = np.sort(pairs, axis=1)
        _, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
        if counts.max() > 2:
            raise ValueError("the object's mesh has an edge shared by more than two faces")
        order = np.argsort(inverse, kind="stable")
        first = np.searchsorted(inverse[order], np.arange(len(counts)))
        second = first + counts - 1
        i, j = order[first], order[second]
        faces = np.stack([face[i], face[j]], axis=1)
        thirds = np.stack([third[i], third[j]], axis=1)
        edges = pairs[i]
        crease = np.sum(self.face_normals[faces[:, 0]] * self.face_normals[faces[:, 1]],
                        axis=1) < 1 - 1e-9
        keep = crease | (counts == 1)
        return edges[keep], faces[keep], thirds[keep]

    def _revolution_pieces(self, obj: ParametricSurface) -> list[np.ndarray] | None:
        """For a solid of revolution, the frusta between consecutive profile knots."""
        if obj.profile is None:
            return None
        radius = np.hypot(self.vertices[:, 0], self.vertices[:, 1])
        knots = [np.flatnonzero((np.abs(radius - r) < 1e-9) & (np.abs(self.vertices[:, 2] - z)
                                                               < 1e-9))
                 for r, z in obj.profile]
        if any(len(k) == 0 for k in knots) or sum(map(len, knots)) != len(self.vertices):
            return None
        # A raster needs no more than about 64 vertices a piece (rings of 96 lose
        # under 0.2 mm at their widest).
        return [self.vertices[np.concatenate([a, b])][::max(1, (len(a) + len(b))
                                                          // MAX_PIECE_VERTICES)]
                for a, b in zip(knots[:-1], knots[1:])]

    def _extrusion_pieces(self, obj: ParametricSurface) -> list[np.ndarray] | None:
        """For an extrusion along z (``obj.section``), convex wedges whose union is the
        mesh's own solid: the mesh's outermost vertex at each of its angles about z makes
        a ring, :func:`~drake_grasp.objects.sdf.section_pieces` cuts it into convex
        pieces that meet along rays from the axis, and each wedge is the mesh's vertices
        at the angles of its piece with those on the axis (so the caps' chamfered rims
        are the mesh's, not a prism's). Extrusion 3's 9024 triangles become 17 wedges,
        and its cold start takes 1-2 s instead of 4.4 s."""
        from ..objects.sdf import section_pieces

        if obj.section is None:
            return None
        x, y, _ = self.vertices.T
        radius = np.hypot(x, y)
        rim = radius > 1e-9 * obj.size
        angle = np.where(rim, np.arctan2(y, x), 0.0)
        order = np.flatnonzero(rim)[np.lexsort((-radius[rim], np.round(angle[rim], 9)))]
        _, first = np.unique(np.round(angle[order], 9), return_index=True)
        ring = self.vertices[order[first], :2]
        pieces = section_pieces(ring)
        if len(pieces) == 1:                      # a convex ring: the mesh is one piece
            return [self.vertices]
        wedges = []
        for piece in pieces:
            start, end = (np.arctan2(corner[1], corner[0]) for corner in (piece[1], piece[-1]))
            span = (end - start) % (2 * np.pi)
            inside = rim & ((angle - start + 1e-9) % (2 * np.pi) <= span + 2e-9)
            wedges.append(self.vertices[inside | ~rim])
        return wedges

    def contour(self, camera_O: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """The contour samples seen from ``camera_O``, the camera centre (3,) in O: those
        on edges whose two faces face it differently (an open edge's one face counts
        twice, and its edge always is).

        Returns
        -------
        (samples, front) : ((N,) int, (N,) int)
            Indices into :attr:`points`, ascending, and for each the vertex, off its edge,
            of the edge's face that looks at the camera (it projects inside the outline).
        """
        camera = np.asarray(camera_O, dtype=float)
        if camera.shape != (3,):
            raise ValueError(f"camera_O must be a point (3,); got shape {camera.shape}")
        return _contour(self.face_normals, self.face_offsets, self.edge_faces,
                        self.edge_thirds, self.edge_sample_starts, self.edge_sample_counts,
                        camera)

    def image_normals(self, samples: np.ndarray, front: np.ndarray,
                      project: Projection) -> np.ndarray:
        """Outward unit normals (N, 2) of the projected outline at contour samples:
        perpendicular to each sample's projected edge, away from the projection of the
        edge's face that looks at the camera (``front``, from :meth:`contour`)."""
        ends = self.edge_vertices[self.sample_edges[samples]]
        a, b, c = project(self.vertices[np.concatenate([ends[:, 0], ends[:, 1], front])]
                          ).reshape(3, len(samples), 2)
        return edge_normals(a, b, c)

    def outline_tangents(self, samples: np.ndarray, front: np.ndarray,
                         camera_O: ArrayLike) -> np.ndarray:
        """Unit directions (N, 3), in O, of contour samples' edges, each oriented so that
        ``tangent × (point - camera_O)`` points out of the outline seen from
        ``camera_O`` (3,): away from the edge's face that looks at the camera (``front``,
        from :meth:`contour`). The image normal of a sample is then the projected
        tangent turned a quarter, to that side (:mod:`.estimation.lines`)."""
        return _outline_tangents(self.vertices, self.edge_vertices, self.sample_edges,
                                 self.points, np.asarray(samples, dtype=np.intp),
                                 np.asarray(front, dtype=np.intp),
                                 np.asarray(camera_O, dtype=float))

    def off_edges(self, samples: np.ndarray, edges: np.ndarray) -> np.ndarray:
        """Which of the contour ``samples`` (indices into :attr:`points`) lie on none of
        ``edges`` (indices into :attr:`edge_vertices`): a look-up in a table of the
        edges, not a search."""
        on = np.zeros(len(self.edge_vertices), dtype=bool)
        on[np.asarray(edges, dtype=np.intp)] = True
        return ~on[self.sample_edges[samples]]

    def contour_edges(self, camera_O: ArrayLike) -> np.ndarray:
        """Indices into :attr:`edge_vertices` of the contour generator seen from
        ``camera_O`` (3,) in O."""
        return np.unique(self.sample_edges[self.contour(camera_O)[0]])

    def rasterize(self, vertices_uv: ArrayLike, shape: tuple[int, int],
                  origin: ArrayLike = (0, 0)) -> np.ndarray:
        """The projected solid as a boolean image.

        Parameters
        ----------
        vertices_uv : (K, 2) array
            The projected :attr:`raster_vertices` (pixels; pixel centres at integers).
        shape : (h, w)
            Size of the raster.
        origin : (u0, v0)
            The image pixel at the raster's [0, 0].
        """
        raster = np.zeros(shape, dtype=np.uint8)
        fixed = np.round((np.asarray(vertices_uv) - origin) * (1 << _SHIFT)).astype(np.int32)
        for piece in self.pieces:
            outline = cv2.convexHull(fixed[piece])
            cv2.fillConvexPoly(raster, outline, 1, cv2.LINE_8, _SHIFT)
        if self.raster_triangles is not None:
            corners = fixed[self.raster_triangles]
            a, b = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
            # A face whose outward normal (its winding) looks at the camera has a negative
            # signed area in (u, v): counter-clockwise on screen, v down. A closed solid's
            # such faces cover its projection.
            facing = a[:, 0].astype(np.int64) * b[:, 1] - a[:, 1].astype(np.int64) * b[:, 0] <= 0
            for triangle in corners[facing]:
                cv2.fillConvexPoly(raster, triangle, 1, cv2.LINE_8, _SHIFT)
        return raster.astype(bool)

    def outline(self, samples: np.ndarray, front: np.ndarray, samples_uv: np.ndarray,
                project: Projection, shape: tuple[int, int]) -> np.ndarray:
        """Which contour samples lie on the outline of the projected solid.

        Every sample does for a convex solid. Otherwise a sample is kept when the point
        a probe's length outwards (away from the edge's front face) is off the raster of
        the projected solid and the point as far inwards is on it (the probe and the
        raster's scale: :attr:`outline_test`).

        Parameters
        ----------
        samples, front : (N,) int
            From :meth:`contour`.
        samples_uv : (N, 2)
            Their projections.
        project : callable
            ``project(points_O) -> (M, 2)`` pixels of points of O in this camera.
        shape : (h, w)
            The image size.
        """
        if self.convex or len(samples) == 0:
            return np.ones(len(samples), dtype=bool)
        normal = self.image_normals(samples, front, project)
        vertices_uv = project(self.raster_vertices)
        low = np.maximum(np.floor(np.min(vertices_uv, axis=0)).astype(int) - 3, 0)
        high = np.minimum(np.ceil(np.max(vertices_uv, axis=0)).astype(int) + 4,
                          [shape[1], shape[0]])
        if np.any(high <= low):
            return np.zeros(len(samples), dtype=bool)
        probe, scale = self.outline_test
        size = scale * (high - low)
        raster = self.rasterize(scale * (vertices_uv - low), (size[1], size[0]))
        return _probed(np.ascontiguousarray(samples_uv, dtype=float), normal, float(probe),
                       float(scale), low.astype(float), raster)
