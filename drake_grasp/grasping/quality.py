"""Grasp quality as GraspIt! defines it: the grasp wrench space of point contacts with
Coulomb friction, force closure, the Ferrari-Canny epsilon (L1) and the hull volume.

Each contact pushes along its inward normal with unit normal force; its friction cone
(coefficient μ) is linearised by ``FRICTION_EDGES`` edges f = -N + μ (cos φ T1 + sin φ T2).
A wrench is (f, (p - c) × f / λ), with c the object's centre of mass and λ the torque
scale: the object's largest distance from c to its surface, so torques and forces are
comparable (documented in docs/conventions.md).
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import ConvexHull, QhullError

FRICTION_EDGES = 8


@dataclass(frozen=True)
class GraspQuality:
    """Quality of a grasp.

    Attributes
    ----------
    force_closure : bool
        The origin lies strictly inside the grasp wrench space.
    epsilon : float
        Ferrari-Canny L1 quality: the distance from the origin to the hull's boundary
        (0 without force closure).
    volume : float
        The six-dimensional volume of the hull (0 if it is flat).
    """

    force_closure: bool
    epsilon: float
    volume: float


def tangent_frames(normals: ArrayLike) -> np.ndarray:
    """Two unit tangents (..., 2, 3) orthogonal to each unit normal (..., 3)."""
    normals = np.asarray(normals, dtype=float)
    helper = np.where(np.abs(normals[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    first = np.cross(normals, helper)
    first /= np.linalg.norm(first, axis=-1, keepdims=True)
    second = np.cross(normals, first)
    return np.stack([first, second], axis=-2)


def contact_wrenches(contacts: ArrayLike, normals: ArrayLike, friction: float,
                     center: ArrayLike, torque_scale: float,
                     edges: int = FRICTION_EDGES) -> np.ndarray:
    """The primitive wrenches (k · edges, 6) of contacts (k, 3) with outward normals (k, 3).

    With ``friction = 0`` each contact gives its one normal wrench.
    """
    contacts, normals = np.asarray(contacts, float), np.asarray(normals, float)
    if friction < 0 or not np.isfinite(friction):
        raise ValueError(f"friction must be finite and >= 0; got {friction!r}")
    if not torque_scale > 0:
        raise ValueError(f"torque_scale must be > 0; got {torque_scale!r}")
    if friction == 0:
        forces = -normals[:, None, :]
    else:
        tangents = tangent_frames(normals)
        phi = 2 * np.pi * np.arange(edges) / edges
        ring = np.cos(phi)[:, None] * tangents[:, None, 0] + np.sin(phi)[:, None] * tangents[
            :, None, 1]
        forces = -normals[:, None, :] + friction * ring
    arms = (contacts - center)[:, None, :]
    torques = np.cross(arms, forces) / torque_scale
    return np.concatenate([forces, torques], axis=-1).reshape(-1, 6)


def wrench_space_quality(wrenches: ArrayLike, tol: float = 1e-10) -> GraspQuality:
    """Force closure, epsilon and volume of the convex hull of wrenches (m, 6)."""
    wrenches = np.asarray(wrenches, dtype=float)
    if len(wrenches) < 7 or np.linalg.matrix_rank(wrenches, tol=1e-9) < 6:
        return GraspQuality(False, 0.0, 0.0)
    try:
        hull = ConvexHull(wrenches)
    except QhullError:
        return GraspQuality(False, 0.0, 0.0)
    # Facets satisfy n·w + d <= 0 inside, with unit n: the origin's distance is -d.
    distances = -hull.equations[:, -1]
    closure = bool(np.all(distances > tol))
    return GraspQuality(closure, float(distances.min()) if closure else 0.0, float(hull.volume))


def grasp_quality(contacts: ArrayLike, normals: ArrayLike, friction: float, center: ArrayLike,
                  torque_scale: float) -> GraspQuality:
    """:class:`GraspQuality` of point contacts with friction (see the module docstring)."""
    return wrench_space_quality(contact_wrenches(contacts, normals, friction, center,
                                                 torque_scale))
