"""Triangle meshes of objects: grids of H, solids of revolution, boxes, and the mass
properties of a closed mesh (volume integrals by the divergence theorem)."""

import os
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import ConvexHull

if TYPE_CHECKING:
    from .surface import ParametricSurface


def _weld(vertices: np.ndarray, triangles: np.ndarray,
          tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Merge vertices closer than ``tol``; drop triangles that collapse."""
    keys = np.round(vertices / tol).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    triangles = inverse.reshape(-1)[triangles]
    keep = ((triangles[:, 0] != triangles[:, 1]) & (triangles[:, 1] != triangles[:, 2])
            & (triangles[:, 0] != triangles[:, 2]))
    return vertices[first], triangles[keep]


def grid_mesh(surface: "ParametricSurface", n_s: int,
              n_t: int) -> tuple[np.ndarray, np.ndarray]:
    """Triangles of H over an (n_s + 1) × (n_t + 1) grid of [0, 1]², welded.

    Seams (t = 0 and t = 1 meeting) and poles (a row collapsing to a point) are welded,
    so a closed surface gives a closed mesh. Triangles face eq. (42)'s outward normal.
    """
    s, t = np.meshgrid(np.linspace(0, 1, n_s + 1), np.linspace(0, 1, n_t + 1), indexing="ij")
    vertices = surface.points(s, t).reshape(-1, 3)
    index = np.arange((n_s + 1) * (n_t + 1)).reshape(n_s + 1, n_t + 1)
    a, b = index[:-1, :-1].ravel(), index[1:, :-1].ravel()
    c, d = index[1:, 1:].ravel(), index[:-1, 1:].ravel()
    triangles = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    if surface.orientation == 1:
        # These triangles wind along ∂H/∂s × ∂H/∂t; eq. (42) with orientation +1
        # points the other way.
        triangles = triangles[:, ::-1]
    size = surface.size
    if not size > 0:
        raise ValueError(f"surface {surface.name!r} has zero size: there is nothing to mesh")
    return _weld(vertices, triangles, tol=1e-9 * size)


def revolution_mesh(profile: ArrayLike, segments: int) -> tuple[np.ndarray, np.ndarray]:
    """Closed mesh of the solid of revolution of a profile (n, 2) of (radius, height).

    The profile runs from the axis (radius 0) to the axis; each knot becomes a ring of
    ``segments`` vertices (one vertex on the axis), so rims and corners are exact.
    """
    profile = np.asarray(profile, dtype=float)
    angles = 2 * np.pi * np.arange(segments) / segments
    rings: list[np.ndarray] = []
    vertex_rows: list[Any] = []
    for radius, height in profile:
        start = len(vertex_rows)
        if radius == 0:
            vertex_rows.append([0.0, 0.0, height])
            rings.append(np.full(segments, start))
        else:
            vertex_rows.extend(np.stack([radius * np.cos(angles), radius * np.sin(angles),
                                         np.full(segments, height)], axis=1))
            rings.append(start + np.arange(segments))
    blocks = []
    for lower, upper in zip(rings[:-1], rings[1:]):
        nxt = np.roll(np.arange(segments), -1)
        # Counter-clockwise seen from outside when the profile runs bottom → top.
        blocks.append(np.stack([lower, lower[nxt], upper[nxt]], 1))
        blocks.append(np.stack([lower, upper[nxt], upper], 1))
    vertices = np.array(vertex_rows)
    triangles = np.concatenate(blocks)
    keep = ((triangles[:, 0] != triangles[:, 1]) & (triangles[:, 1] != triangles[:, 2])
            & (triangles[:, 0] != triangles[:, 2]))
    return vertices, triangles[keep]


def box_mesh(size: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Closed mesh of a box of edge lengths ``size`` centred at the origin, outward."""
    half = np.asarray(size, dtype=float) / 2
    hull = ConvexHull(np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1)
                                for z in (-1, 1)]) * half)
    return hull_mesh(hull.points, hull)


def hull_mesh(points: np.ndarray,
              hull: ConvexHull | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The convex hull of points as an outward mesh (vertices, triangles)."""
    hull = hull or ConvexHull(points)
    triangles = hull.simplices.copy()
    normals = np.cross(points[triangles[:, 1]] - points[triangles[:, 0]],
                       points[triangles[:, 2]] - points[triangles[:, 0]])
    flip = np.sum(normals * hull.equations[:, :3], axis=-1) < 0
    triangles[flip] = triangles[flip][:, ::-1]
    used = np.unique(triangles)
    remap = np.full(len(points), -1)
    remap[used] = np.arange(len(used))
    return points[used], remap[triangles]


def is_closed(triangles: np.ndarray) -> bool:
    """Whether every edge of the mesh is shared by exactly two triangles."""
    edges = np.sort(np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]],
                                    triangles[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    return bool(np.all(counts == 2))


@dataclass(frozen=True)
class MassProperties:
    """Volume (m³), centre of mass (3,) and inertia about it (3, 3), for density 1."""

    volume: float
    centroid: np.ndarray
    inertia: np.ndarray

    def scaled(self, mass: float) -> np.ndarray:
        """The inertia (3, 3) about the centroid for a body of the given mass."""
        return self.inertia * (mass / self.volume)


def mass_properties(vertices: np.ndarray, triangles: np.ndarray) -> MassProperties:
    """Volume, centroid and inertia of a closed, outward mesh (unit density).

    Sums the signed tetrahedra (origin, a, b, c) with their exact second moments.

    Raises
    ------
    ValueError
        If the mesh is not closed or encloses no positive volume (inward or flat).
    """
    if not is_closed(triangles):
        raise ValueError("mass_properties() needs a closed mesh (every edge shared by two "
                         "triangles)")
    a, b, c = (vertices[triangles[:, i]] for i in range(3))
    volumes = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0
    volume = volumes.sum()
    if not volume > 0:
        raise ValueError(f"mesh encloses volume {volume:g} m³; it must be closed and outward")
    centroid = (volumes[:, None] * (a + b + c) / 4.0).sum(0) / volume
    # Second moments of each tetrahedron about the origin: ∫ x xᵀ dV.
    vertex_sum = a + b + c
    outer = (np.einsum("ni,nj->nij", a, a) + np.einsum("ni,nj->nij", b, b)
             + np.einsum("ni,nj->nij", c, c) + np.einsum("ni,nj->nij", vertex_sum, vertex_sum))
    second = (volumes[:, None, None] * outer / 20.0).sum(0)
    second_about_centroid = second - volume * np.outer(centroid, centroid)
    inertia = np.trace(second_about_centroid) * np.eye(3) - second_about_centroid
    return MassProperties(float(volume), centroid, inertia)


def winding_numbers(points: np.ndarray, vertices: np.ndarray,
                    triangles: np.ndarray) -> np.ndarray:
    """Generalised winding numbers (P,) of a closed, outward mesh at points (P, 3): 1
    inside, 0 outside (the solid angles of the triangles, Van Oosterom-Strackee)."""
    a, b, c = (vertices[triangles[:, i]][None] - points[:, None] for i in range(3))
    la, lb, lc = (np.linalg.norm(v, axis=-1) for v in (a, b, c))
    numerator = np.einsum("pfi,pfi->pf", a, np.cross(b, c))
    denominator = (la * lb * lc + np.einsum("pfi,pfi->pf", a, b) * lc
                   + np.einsum("pfi,pfi->pf", b, c) * la + np.einsum("pfi,pfi->pf", c, a) * lb)
    return 2 * np.arctan2(numerator, denominator).sum(axis=1) / (4 * np.pi)


def distance_to_mesh(points: np.ndarray, vertices: np.ndarray,
                     triangles: np.ndarray) -> np.ndarray:
    """Unsigned distance (P,) from points (P, 3) to the nearest point of a triangle mesh:
    the closest point of each triangle (its face, an edge or a vertex), minimised."""
    a, b, c = (vertices[triangles[:, i]][None] for i in range(3))       # (1, F, 3)
    p = points[:, None]                                                  # (P, 1, 3)
    ab, ac = b - a, c - a
    normal = np.cross(ab, ac)
    area2 = np.sum(normal * normal, axis=-1)
    # Barycentric coordinates of the projection onto each triangle's plane.
    ap = p - a
    d1, d2 = np.sum(ab * ap, -1), np.sum(ac * ap, -1)
    d00, d01, d11 = np.sum(ab * ab, -1), np.sum(ab * ac, -1), np.sum(ac * ac, -1)
    denominator = np.where(area2 > 0, d00 * d11 - d01 * d01, 1.0)
    v = (d11 * d1 - d01 * d2) / denominator
    w = (d00 * d2 - d01 * d1) / denominator
    inside = (v >= 0) & (w >= 0) & (v + w <= 1) & (area2 > 0)
    plane = np.abs(np.sum(ap * normal, -1)) / np.sqrt(np.where(area2 > 0, area2, 1.0))

    def segment(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        direction = y - x
        t = np.clip(np.sum((p - x) * direction, -1) / np.maximum(
            np.sum(direction * direction, -1), 1e-300), 0.0, 1.0)
        return np.linalg.norm(p - x - t[..., None] * direction, axis=-1)

    edges = np.minimum(np.minimum(segment(a, b), segment(b, c)), segment(c, a))
    return np.where(inside, plane, edges).min(axis=1)


def write_obj(path: str | os.PathLike[str], vertices: np.ndarray,
              triangles: np.ndarray) -> None:
    """Write a Wavefront OBJ file (1-based faces) with one normal per face (flat shading:
    Drake's VTK renderer needs normals)."""
    corners = vertices[triangles]
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    normals /= np.maximum(np.linalg.norm(normals, axis=-1, keepdims=True), 1e-300)
    with open(path, "w") as f:
        f.write("# drake_grasp object mesh\n")
        for v in vertices:
            f.write(f"v {v[0]:.9g} {v[1]:.9g} {v[2]:.9g}\n")
        for n in normals:
            f.write(f"vn {n[0]:.6g} {n[1]:.6g} {n[2]:.6g}\n")
        for k, tri in enumerate(triangles + 1, start=1):
            f.write(f"f {tri[0]}//{k} {tri[1]}//{k} {tri[2]}//{k}\n")
