"""``plan_grasps``: every style's grasps of an object, best first (sec. 7)."""

from collections.abc import Iterable

import numpy as np
from numpy.typing import ArrayLike

from ..hand import BarrettParams
from ..objects.mesh import is_closed, mass_properties
from ..objects.surface import ParametricSurface
from .candidates import GraspCandidate, GraspPlan, ObjectModel
from .reach import MARGIN, hand_reach
from .styles import KEEP, style1, style2, style3, tip_above_support

#: Surface samples (s × t) that the searches start from.
SAMPLES = (32, 64)


def object_model(obj: ParametricSurface,
                 samples: tuple[int, int] = SAMPLES) -> ObjectModel:
    """The :class:`ObjectModel` of a surface: samples, centre of mass, torque scale, L_p.

    For a closed solid the centre of mass and the principal axis (the axis of least
    inertia) come from its mesh; for an open surface from eq. (45) and the samples' PCA.
    Where the least inertia is shared by several axes (a sphere, a disk's plane) L_p is
    the object-frame axis in that space, z first, then x, then y.
    """
    s, t = obj.sample(*samples)
    params = np.stack([s.ravel(), t.ravel()], axis=-1)
    points = obj.points(params[:, 0], params[:, 1])
    normals = obj.normals(params[:, 0], params[:, 1])
    vertices, triangles = obj.mesh(48)
    if obj.closed and is_closed(triangles):
        properties = mass_properties(vertices, triangles)
        center, spread = properties.centroid, properties.inertia
        values, vectors = np.linalg.eigh(spread)          # least inertia first
    else:
        center = obj.center_of_mass()
        values, vectors = np.linalg.eigh(np.cov((points - center).T))
        values, vectors = -values[::-1], vectors[:, ::-1]    # largest spread first
    tied = vectors[:, np.abs(values - values[0]) <= 0.01 * np.abs(values).max()]
    for axis in (np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])):
        projected = tied @ (tied.T @ axis)
        if np.linalg.norm(projected) > 0.5:
            principal = projected / np.linalg.norm(projected)
            break
    torque_scale = float(np.linalg.norm(points - center, axis=-1).max())
    extent = np.ptp((points - center) @ vectors, axis=0)
    return ObjectModel(obj, params, points, normals, center, torque_scale, principal, extent)


def unit_up(up: ArrayLike) -> np.ndarray:
    """``up`` as a unit 3-vector; a ValueError for a zero, non-finite or misshapen one."""
    vector = np.asarray(up, dtype=float)
    norm = np.linalg.norm(vector) if vector.shape == (3,) else 0.0
    if not (np.all(np.isfinite(vector)) and norm > 0):
        raise ValueError(f"up must be a finite, non-zero 3-vector; got {up!r}")
    return vector / norm


def support_plane(obj: ParametricSurface,
                  up: ArrayLike = (0.0, 0.0, 1.0)) -> tuple[np.ndarray, float]:
    """(up, height): the plane through the lowest point of ``obj`` along the unit ``up``
    (the table it stands on), over the vertices of ``obj.mesh(24)`` (they include a
    sphere's poles, which the sample grid misses by 0.1 mm)."""
    up = unit_up(up)
    vertices, _ = obj.mesh(24)
    return up, float((vertices @ up).min())


def plan_grasps(obj: ParametricSurface, styles: Iterable[int] = (1, 2, 3),
                hand: BarrettParams = BarrettParams(), friction: float = 0.5,
                support: tuple[ArrayLike, float] | None = None,
                model: ObjectModel | None = None) -> GraspPlan:
    """Grasps of ``obj`` in each requested style, best first.

    Parameters
    ----------
    obj : ParametricSurface
    styles : iterable of {1, 2, 3}
    hand : BarrettParams
        The hand whose apertures bound the contacts.
    friction : float
        Coulomb coefficient of the quality metric (0 gives frictionless contacts).
    support : (up, height), optional
        A plane the object stands on (see :func:`support_plane`). Grasps with a contact
        that the hand's rounded fingertip (radius D3) could only touch from below it are
        left out, and style-1 rings are placed above it.
    model : ObjectModel, optional
        ``object_model(obj)``, if the caller has it already.

    Returns
    -------
    GraspPlan
        A list of :class:`GraspCandidate` ordered by force closure, then epsilon; its
        ``reasons`` say why a requested style has none.

    Examples
    --------
    >>> from drake_grasp.objects import make_object
    >>> plan = plan_grasps(make_object("cylinder"), styles=(1,))
    >>> plan[0].style, bool(plan[0].quality.force_closure)
    (1, True)
    """
    styles = tuple(styles)
    if not styles or any(style not in (1, 2, 3) for style in styles):
        raise ValueError(f"styles must be a non-empty subset of (1, 2, 3); got {styles}")
    if not (np.isfinite(friction) and friction >= 0):
        raise ValueError(f"friction must be finite and >= 0; got {friction!r}")
    if model is None:
        model = object_model(obj)
    elif model.surface is not obj:
        raise ValueError(f"model is of {model.surface.name}, not of {obj.name}")
    reach = hand_reach(hand)
    reasons: dict[int, str] = {}
    assert model.extent is not None          # object_model always computes it
    narrowest = float(model.extent.min())
    if narrowest > reach.max_aperture - MARGIN:
        reason = (f"the object is too big for the hand: its narrowest width "
                  f"{1000 * narrowest:.0f} mm exceeds the hand's opening "
                  f"{1000 * (reach.max_aperture - MARGIN):.0f} mm")
        return GraspPlan([], {style: reason for style in styles}, obj.name)
    tip_support: tuple[np.ndarray, float, float] | None = None
    if support is not None:
        up, height = support
        if not np.isfinite(height):
            raise ValueError(f"the support's height must be finite; got {height!r}")
        tip_support = (unit_up(up), float(height), hand.D3)
    candidates: list[GraspCandidate] = []
    searches = {1: lambda: style1(model, friction, reach, tip_support),
                2: lambda: style2(model, friction, reach, 2 * hand.Aw),
                3: lambda: style3(model, friction, reach, tip_support)}
    for style in styles:
        found, reason = searches[style]()
        if tip_support is not None and found:
            found = [c for c in found
                     if tip_above_support(c.contacts, c.normals, tip_support).all()]
            if not found:
                reason = ("every grasp found of this style has a contact that a fingertip "
                          "could only touch from below the support")
        if not found:
            reasons[style] = reason
        ranked = sorted(found, key=lambda c: (not c.quality.force_closure, -c.quality.epsilon))
        candidates.extend(ranked[:KEEP])
    candidates.sort(key=lambda c: (not c.quality.force_closure, -c.quality.epsilon))
    return GraspPlan(candidates, reasons, obj.name)
