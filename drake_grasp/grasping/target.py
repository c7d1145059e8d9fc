"""The target of a grasp (sec. 8, eqs. 52-58): the hand pose and finger angles that put
the fingertips on the contacts.

``solve_target`` starts from the paper's closed form (the spread from eq. 52, each
finger's opening from eqs. 53-57, the hand pose M = M3 M2 M1 of eq. 58 aligning the
fingertip circle with the contact circle) and refines it by least squares on the CGA
forward kinematics within the joint limits, trying both ways of giving the two contacts
of the F1/F2 pair to F1 and F2. The pose is a CGA motor M_OH (palm frame H → object
frame O); the math here never imports pydrake (``GraspTarget.X_OH`` converts on demand).

Contact model: the outer link ends in a rounded tip, a cylinder of radius D3 about the
link's joint axis centred on x3' (the paper's x3, the end of the link axis). A fingertip
touches a contact P of outward normal N when x3' = P + D3 N, with the touching direction
-N on the pad's side of the finger (within 90° of the pad normal); its pad point (the
D-H tip) is where the tip touches a contact facing the pad squarely.
"""

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq, least_squares

from ..cga import (Motor, circle_through, line, motor, motor_exp, to_matrix,
                   transform_points, translator)
from ..cga.kernels import EUCLIDEAN_BIVECTOR, INFINITY_VECTOR, bivector_from_vector
from ..cga.multivector import Multivector
from ..hand import BarrettKinematics, BarrettParams
from ..hand.params import SPREAD_SIGNS
from ..objects.mesh import distance_to_mesh, winding_numbers
from ..objects.surface import ParametricSurface
from .candidates import GraspCandidate, ObjectModel
from .planner import object_model, support_plane, unit_up

#: Largest fingertip-to-contact distance (m) of a feasible target.
RESIDUAL_LIMIT = 1e-3
#: Largest penetration (m) of the hand into the object at a feasible target.
PENETRATION_LIMIT = 1e-3
#: Largest angle (rad) between a pad's outward normal and the direction from the
#: rounded tip's centre to the contact: the pad's side or the tip's end, not its back.
PAD_ALIGNMENT_LIMIT = np.radians(90.0)
#: Largest |N · a_k|: how far a contact normal may leave its finger's closing plane
#: (0.05 is 2.9°) before the rounded tip's end, not its side, would meet it.
PLANE_LIMIT = 0.05
#: Default distance (m) of the pre-grasp pose behind the target, along
#: :func:`approach_direction` (styles 1 and 3) or the palm's back (style 2).
PREGRASP_DISTANCE = 0.08
#: How far (m) the pre-shaped fingers hold each rounded tip off its contact, along the
#: contact normal, with the palm at the target pose (see :func:`preshape`).
PRESHAPE_CLEARANCE = 0.02
#: Weight (per radian, relative to the object's size) of the pads' alignment with the
#: contact normals in the first refinement stage.
NORMAL_WEIGHT = 0.01
#: Weight of each contact normal's component along its finger's joint axis in the exact
#: stage (the tips' positions have weight 1 / size).
PLANE_WEIGHT = 1.0


@dataclass(frozen=True)
class GraspTarget:
    """The target of a grasp.

    Attributes
    ----------
    grasp : GraspCandidate
        The grasp, with its contacts in the finger order the target uses.
    M_OH : Motor
        The hand's palm frame H in the object frame O, as a CGA motor.
    q : (4,) array
        The target configuration (spread, inner_1, inner_2, inner_3), radians.
    M_OH_pregrasp : Motor
        The pre-grasp pose: backed off from the target along :func:`approach_direction`
        (styles 1 and 3) or the palm normal (style 2).
    q_preshape : (4,) array
        The pre-grasp configuration (:func:`preshape`): the target's spread, each
        finger opened until its rounded tip stands PRESHAPE_CLEARANCE off its contact.
    residuals : (3,) array
        Distance (m) of each fingertip to its contact.
    closed_form_residuals : (3,) array
        The same for the paper's closed form alone (eqs. 52-58), before refinement.
    pad_misalignment : (3,) array
        Angle (rad) between each pad's outward normal and the contact's inward normal.
    penetration : float
        How deep (m) the palm or a finger link reaches into the object (0 if none).
    palm_gap : float
        Style 2: the distance (m) from the palm surface's centre to where it touches the
        object (0 by construction); NaN for styles 1 and 3.
    feasible : bool
        Fingertips within RESIDUAL_LIMIT of the contacts, no hand point deeper than
        PENETRATION_LIMIT in the object or below its table, every pad within
        PAD_ALIGNMENT_LIMIT of facing its contact.
    reason : str
        Why the target is not feasible ("" if it is).
    """

    grasp: GraspCandidate
    M_OH: Motor
    q: np.ndarray
    M_OH_pregrasp: Motor
    q_preshape: np.ndarray
    residuals: np.ndarray
    closed_form_residuals: np.ndarray
    pad_misalignment: np.ndarray
    penetration: float
    palm_gap: float
    feasible: bool
    reason: str

    @property
    def T_OH(self) -> np.ndarray:
        """The target pose as a 4x4 homogeneous transform."""
        return to_matrix(self.M_OH)

    @property
    def X_OH(self) -> Any:
        """The target pose as a pydrake RigidTransform."""
        from pydrake.math import RigidTransform

        return RigidTransform(self.T_OH)

    @property
    def X_OH_pregrasp(self) -> Any:
        """The pre-grasp pose as a pydrake RigidTransform."""
        from pydrake.math import RigidTransform

        return RigidTransform(to_matrix(self.M_OH_pregrasp))


# ---- the paper's closed form ------------------------------------------------------------

def finger_reach(params: BarrettParams,
                 theta: float | np.ndarray) -> tuple[float | np.ndarray, float | np.ndarray]:
    """In-plane distance from a finger's spread axis to x3 (the end of the outer link's
    axis, the rounded tip's centre), and its height above H, at inner angle θ (outer θ/3):
    eq. (57), x3'·e2 = A1 + A2 cos(θ + Φ2) + A3 cos(4θ/3 + Φ2 + Φ3)."""
    p = params
    inner, outer = theta + p.Phi2, 4.0 * theta / 3.0 + p.Phi2 + p.Phi3
    return (p.A1 + p.A2 * np.cos(inner) + p.A3 * np.cos(outer),
            p.Dw + p.A2 * np.sin(inner) + p.A3 * np.sin(outer))


def _solve_opening(params: BarrettParams, distance: float | np.floating[Any]) -> float:
    """The inner angle θ with finger_reach(θ) = distance (eq. 57), clamped to the range."""
    low, high = params.inner_range
    f = lambda theta: finger_reach(params, theta)[0] - distance  # noqa: E731
    if f(low) * f(high) > 0:
        return low if abs(f(low)) < abs(f(high)) else high
    return brentq(f, low, high, xtol=1e-12)


def closed_form(kinematics: BarrettKinematics, centres: np.ndarray,
                palm_side: np.ndarray) -> tuple[np.ndarray, Motor]:
    """The paper's target: (q, M_OH) from eqs. (52-58), putting x3' on ``centres``.

    Parameters
    ----------
    centres : (3, 3) array
        The points x3' must reach (rows F1, F2, F3), in O: P + D3 N for the rounded tips.
    palm_side : (3,) array
        A unit vector: the palm sits on this side of the contacts' plane.
    """
    p = kinematics.params
    P1, P2, P3 = centres
    Z_o = circle_through(P1, P2, P3)                  # Z_o* = P1 ∧ P2 ∧ P3
    c, n_o = Z_o.center, Z_o.normal
    # Eq. (52), with C_m the centre of the contact circle.
    u1, u3 = P1 - c, c - P3
    cos_beta = u1 @ u3 / (np.linalg.norm(u1) * np.linalg.norm(u3))
    beta = float(np.clip(np.arccos(np.clip(cos_beta, -1, 1)), *p.spread_range))
    # Eqs. (53-55): each finger's opening, from the hand frame the palm will take:
    # z from the palm towards the contacts (so away from palm_side), y towards P3.
    z = -n_o if palm_side @ n_o > 0 else n_o
    y = (P3 - c) - ((P3 - c) @ z) * z
    y /= np.linalg.norm(y)
    x = np.cross(y, z)
    q = np.zeros(4)
    q[0] = beta
    for k, P in enumerate(centres):
        planar = np.array([(P - c) @ x, (P - c) @ y])
        axis = np.array([SPREAD_SIGNS[k] * p.Aw, 0.0])
        q[1 + k] = _solve_opening(p, np.linalg.norm(planar - axis))
    # Eq. (58): M1 moves the fingertip circle's centre onto the contact circle's, M2 turns
    # its plane onto theirs (the hand's z onto z), M3 turns about the circle's axis until
    # X3 lies on P3. Applied in that order: M = M3 M2 M1.
    tips = kinematics.tip_centres(q)
    Z_h = circle_through(*tips)                       # Z_h* = X1 ∧ X2 ∧ X3
    M1 = translator(c - Z_h.center)
    n_h = Z_h.normal if Z_h.normal[2] > 0 else -Z_h.normal   # the hand's side: +z of H
    axis = np.cross(n_h, z)
    angle = np.arctan2(np.linalg.norm(axis), n_h @ z)
    if np.linalg.norm(axis) < 1e-12:                  # parallel, or opposite: a half turn
        axis = _perpendicular(z)
    M2 = motor(line(c, axis), angle)
    moved = transform_points(M2 * M1, tips[2])
    a, b = moved - c, P3 - c
    M3 = motor(line(c, z), np.arctan2(np.cross(a, b) @ z, a @ b))
    return q, M3 * M2 * M1


def _perpendicular(v: np.ndarray) -> np.ndarray:
    helper = np.array([1.0, 0, 0]) if abs(v[0]) < 0.9 else np.array([0, 1.0, 0])
    w = np.cross(v, helper)
    return w / np.linalg.norm(w)


# ---- refinement -------------------------------------------------------------------------

def _pose_update(delta: np.ndarray) -> Motor:
    """Motors exp(δ) of 6-vectors δ = (ω, v) (..., 6): rotation vector ω, translation v
    (to first order; exactly a screw motion)."""
    values = np.zeros(delta.shape[:-1] + (32,))
    values[..., EUCLIDEAN_BIVECTOR] = -0.5 * bivector_from_vector(delta[..., :3])
    values[..., INFINITY_VECTOR] = -0.5 * delta[..., 3:]
    values[..., INFINITY_VECTOR + 1] = -0.5 * delta[..., 3:]
    return motor_exp(Multivector(values))


def _fingertips_in_object(kinematics: BarrettKinematics, M: Motor,
                          q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rounded-tip centres x3' and pad normals (..., 3, 3) in O for motors M (...) and
    q (..., 4)."""
    tips, normals = kinematics.fingertip_frames(q)
    tips = tips - kinematics.params.D3 * normals     # x3' = the pad point - D3 n
    T = to_matrix(M)
    rotation = T[..., None, :3, :3]
    moved = np.einsum("...ij,...j->...i", rotation, tips) + T[..., None, :3, 3]
    return moved, np.einsum("...ij,...j->...i", rotation, normals)


def joint_axes(q: ArrayLike, params: BarrettParams) -> np.ndarray:
    """Each finger's flexion axis direction (..., 3, 3) in H: the finger closes in the
    plane orthogonal to it. F1 and F2 turn with the spread (mirrored), F3 does not."""
    from ..hand.params import DIRECTION_SIGNS

    spread = np.asarray(q)[..., 0]
    axes = []
    for k in range(3):
        angle = SPREAD_SIGNS[k] * spread
        home = -DIRECTION_SIGNS[k]          # a_k = d_k × e3 = -j_k e1 at zero spread
        axes.append(np.stack([home * np.cos(angle), home * np.sin(angle),
                              np.zeros_like(angle)], axis=-1))
    return np.stack(axes, axis=-2)


def refine(kinematics: BarrettKinematics, contacts: np.ndarray, normals: np.ndarray, M0: Motor,
           q0: np.ndarray, size: float, step: float = 1e-7) -> tuple[Motor, np.ndarray]:
    """Least squares on (pose, q) within joint limits: the rounded tips' centres onto
    ``contacts`` (the points P + D3 N), with each contact normal in its finger's closing
    plane (N · a_k = 0: the rounded tip's side meets it, not its end) - weighted with the
    pads facing the contacts in a first stage, then with the tips exactly. The pose is
    exp(δ) M0; Jacobians are forward differences evaluated as one batch."""
    p = kinematics.params
    low = np.concatenate([np.full(6, -np.inf), p.lower_limits])
    high = np.concatenate([np.full(6, np.inf), p.upper_limits])

    def residuals(X: np.ndarray, weights: tuple[float, float]) -> np.ndarray:
        pad_weight, plane_weight = weights
        X = np.atleast_2d(X)
        M = _pose_update(X[:, :6]) * M0
        q = np.clip(X[:, 6:], p.lower_limits, p.upper_limits)
        tips, pads = _fingertips_in_object(kinematics, M, q)
        rotation = to_matrix(M)[..., None, :3, :3]
        axes = np.einsum("...ij,...j->...i", rotation, joint_axes(q, p))
        parts = [(tips - contacts).reshape(len(X), -1) / size,
                 plane_weight * np.sum(axes * normals, axis=-1)]
        if pad_weight:
            parts.append(pad_weight * (pads + normals).reshape(len(X), -1))
        return np.concatenate(parts, axis=1)

    def jacobian(x: np.ndarray, weights: tuple[float, float]) -> np.ndarray:
        # Step inside the bounds: backwards at an upper limit.
        h = np.where(x + step <= high, step, -step)
        X = x + np.diag(h)
        return ((residuals(X, weights) - residuals(x, weights)) / h[:, None]).T

    x = np.concatenate([np.zeros(6), np.clip(q0, p.lower_limits, p.upper_limits)])
    # A loose first stage (the pads' alignment only shapes the start), an exact second.
    for weights, tolerance, evaluations in (((NORMAL_WEIGHT, PLANE_WEIGHT), 1e-6, 40),
                                            ((0.0, PLANE_WEIGHT), 1e-12, 80)):
        result = least_squares(
            lambda v, w=weights: residuals(v, w)[0], x,
            jac=lambda v, w=weights: jacobian(v, w), bounds=(low, high), xtol=tolerance,
            ftol=tolerance, gtol=tolerance, max_nfev=evaluations)
        x = result.x
    return _pose_update(x[:6]) * M0, x[6:]


def approach_direction(M_OH: Motor, normals: np.ndarray, up: ArrayLike) -> np.ndarray:
    """The unit direction the hand backs off along from the target to its pre-grasp: of
    the palm's back (−z_H) and ``up`` (in the object frame O: a tipped object would be
    approached along its own axis), the one along which the contacts' normals gain
    most (the larger min_k d·N_k; the palm's back on a tie). Backing off along it, no
    rounded tip moves towards its contact's tangent plane, or the least one does: a ring
    on the side of a standing object is approached from above, along the side (its palm
    is tilted 9-13° and F3's tip came in through the side by up to 1.9 mm), a sphere's
    tilted ring along the palm's normal."""
    up = unit_up(up)
    back = -to_matrix(M_OH)[:3, 2]
    if (normals @ up).min() > (normals @ back).min() + 1e-9:
        return up
    return back


def preshape(kinematics: BarrettKinematics, M_OH: Motor, q: np.ndarray, contacts: np.ndarray,
             normals: np.ndarray, clearance: float = PRESHAPE_CLEARANCE) -> np.ndarray:
    """The pre-grasp configuration: the target's spread, each finger opened (its inner
    joint lowered from the target's) as little as puts its rounded tip ``clearance`` off
    its contact along the contact normal, the palm at the target pose; fully open where
    no opening does. A hand so shaped descends with its tips outside the object's side,
    and the fingers of eq. 59 close from here: a thin object (the disk) is taken by its
    rim, not swept from above."""
    p = kinematics.params
    q_open = np.array(q, dtype=float)
    for k in range(3):
        angles = np.linspace(p.lower_limits[1 + k], q[1 + k], 91)
        configurations = np.tile(q, (len(angles), 1))
        configurations[:, 1 + k] = angles
        centres = transform_points(M_OH, kinematics.tip_centres(configurations)[:, k])
        gap = (centres - contacts[k]) @ normals[k] - p.D3
        clear = np.flatnonzero(gap >= clearance)
        q_open[1 + k] = angles[clear[-1]] if len(clear) else angles[0]
    return q_open


# ---- penetration ------------------------------------------------------------------------

def _box_surface(extents: Sequence[tuple[float, float]], frame: np.ndarray,
                 count: tuple[int, int, int] = (5, 3, 3)) -> np.ndarray:
    """Points (n, 3) on the six faces of a box given by extents ((x0, x1), (y0, y1),
    (z0, z1)) in a frame (origin, x, y, z axes as a (4, 3) array), ``count`` per axis."""
    axes = [np.linspace(low, high, n) for (low, high), n in zip(extents, count)]
    points = []
    for axis in range(3):
        others = [a for a in range(3) if a != axis]
        grid = np.meshgrid(axes[others[0]], axes[others[1]], indexing="ij")
        for value in extents[axis]:
            local = np.zeros((grid[0].size, 3))
            local[:, axis] = value
            local[:, others[0]], local[:, others[1]] = grid[0].ravel(), grid[1].ravel()
            points.append(local)
    local = np.concatenate(points)
    return frame[0] + local @ frame[1:]


def hand_surface_points(kinematics: BarrettKinematics, q: ArrayLike) -> np.ndarray:
    """Points (n, 3) in H on the hand's collision geometry as the SDF builds it: the palm
    plate and the palm body's cylinder, every face of each finger link's box (body and
    pad), and the rounded tips (the knuckles, below the palm's top, are left out), so that
    a part reaching into an object shows, wherever on it it does."""
    from ..hand.sdf import finger_link_extents

    p = kinematics.params
    hand = kinematics.forward(q)
    top = p.palm_top
    # The palm plate (its top and sides) and the palm body's cylinder.
    length, width, depth = p.palm_plate_size
    plate = ((-length / 2, length / 2), (-width / 2, width / 2), (top - depth, top))
    points = [_box_surface(plate, np.vstack([np.zeros(3), np.eye(3)]), count=(7, 5, 2))]
    angle, height = np.meshgrid(np.linspace(0, 2 * np.pi, 16, endpoint=False),
                                np.linspace(0.0, top - depth, 4))
    points.append(np.stack([p.palm_radius * np.cos(angle.ravel()),
                            p.palm_radius * np.sin(angle.ravel()), height.ravel()], axis=-1))
    extents = finger_link_extents(p)
    for k in range(3):
        x1, x2, x3 = hand.joint_points[k]
        pad = (hand.fingertips[k] - x3) / p.D3            # the outer link's inner normal
        z = hand.axes.direction[k, 1]
        for origin, end, name in ((x1, x2, "inner"), (x2, x3, "outer")):
            x = (end - origin) / np.linalg.norm(end - origin)
            y = np.cross(z, x)
            if np.cross(z, (x3 - x2) / np.linalg.norm(x3 - x2)) @ pad < 0:
                y = -y                                    # the pad side is +y
            frame = np.stack([origin, x, y, np.cross(x, y)])
            points.append(_box_surface(extents[name], frame))
        # The rounded tip: the half cylinder of radius D3 about the joint axis at x3'.
        angle, height = np.meshgrid(np.linspace(-np.pi / 2, np.pi / 2, 9),
                                    np.linspace(-0.5, 0.5, 3) * p.finger_width)
        local = np.stack([p.D3 * np.cos(angle.ravel()), p.D3 * np.sin(angle.ravel()),
                          height.ravel()], axis=-1)
        points.append(x3 + local @ frame[1:])
    return np.concatenate(points)


def penetration(obj: ParametricSurface, kinematics: BarrettKinematics, M_OH: Motor,
                q: ArrayLike, mesh: tuple[np.ndarray, np.ndarray] | None = None,
                support: tuple[np.ndarray, float] | None = None) -> float:
    """The deepest (m) any hand surface point of :func:`hand_surface_points` lies inside
    the object's closed mesh (its distance to the mesh; ``mesh`` defaults to
    ``obj.mesh(32)``), or below the support plane ``support = (up, height)`` (points p
    with p·up < height); 0 if none."""
    points = transform_points(M_OH, hand_surface_points(kinematics, q))
    depth = 0.0
    if support is not None:
        up, height = support
        depth = max(depth, float(np.max(height - points @ up, initial=0.0)))
    if obj.closed:
        vertices, triangles = mesh if mesh is not None else obj.mesh(32)
        # Only points inside the mesh's bounding box can be inside the mesh.
        near = np.all((points >= vertices.min(axis=0)) & (points <= vertices.max(axis=0)),
                      axis=1)
        candidates = points[near]
        inside = winding_numbers(candidates, vertices, triangles) > 0.5
        if inside.any():
            depth = max(depth, float(distance_to_mesh(candidates[inside], vertices,
                                                      triangles).max()))
    return depth


# ---- the target -------------------------------------------------------------------------

def _palm_sides(grasp: GraspCandidate, up: np.ndarray) -> list[np.ndarray]:
    """The sides of the contacts' plane the palm may take, preferred first: the palm's own
    normal for style 2; otherwise both, the one more along ``up`` first (an object on a
    table is grasped from above rather than through the table)."""
    if grasp.palm is not None:
        return [grasp.palm.normal]
    normal = np.cross(grasp.contacts[1] - grasp.contacts[0], grasp.contacts[2] - grasp.contacts[0])
    normal /= np.linalg.norm(normal)
    return [normal, -normal] if normal @ up >= 0 else [-normal, normal]


def _palm_on_object(obj, kinematics, grasp, mesh, support):
    """Style 2's target (sec. 7.2): the palm on the object, aligned with the three points'
    plane π1 (z_H = -n(π1), the palm surface's centre on ``palm.touch``, x_H along the
    F1-F2 pair), then each finger closes (spread 0) until its pad point meets the surface.

    Returns (M_OH, q, landed (3, 3), depth), or None if a finger closes on nothing."""
    from ..cga import from_matrix

    p = kinematics.params
    palm = grasp.palm
    z = -palm.normal
    pair = grasp.contacts[1] - grasp.contacts[0]
    x = pair - (pair @ z) * z
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3] = np.stack([x, np.cross(z, x), z], axis=1)
    T[:3, 3] = palm.touch - p.palm_top * z
    M = from_matrix(T)
    vertices, triangles = mesh

    def clearance(points):
        """Signed distance of rounded-tip centres to the surface, less the tip radius."""
        distance = distance_to_mesh(points, vertices, triangles)
        inside = winding_numbers(points, vertices, triangles) > 0.5
        return np.where(inside, -distance, distance) - p.D3

    angles = np.linspace(p.inner_range[0], p.inner_range[1], 71)
    q = np.zeros(4)
    for k in range(3):
        def centres(theta):
            configuration = np.zeros((np.size(theta), 4))
            configuration[:, 1 + k] = theta
            return transform_points(M, kinematics.tip_centres(configuration)[:, k])
        touching = clearance(centres(angles)) <= 0
        first = int(np.argmax(touching))
        if not touching[first] or first == 0:
            return None
        low, high = angles[first - 1], angles[first]
        for _ in range(20):                         # bisection onto the surface
            middle = 0.5 * (low + high)
            if clearance(centres(middle))[0] <= 0:
                high = middle
            else:
                low = middle
        q[1 + k] = low
    landed, _ = _fingertips_in_object(kinematics, M, q)
    return M, q, landed, penetration(obj, kinematics, M, q, mesh=mesh, support=support)


def _landed_grasp(model, grasp, landed, friction):
    """The style-2 grasp with its finger contacts where the fingers landed."""
    from .styles import _balance, _evaluate, _refine

    obj = model.surface
    start = model.params[np.argmin(np.linalg.norm(model.points[None] - landed[:, None],
                                                  axis=-1), axis=1)][None]
    params, _ = _refine(model, start, lambda pts, nrm, rows: ((pts - landed) /
                                                              obj.size).reshape(len(pts), -1))
    params = params[0]
    contacts, normals = _evaluate(model, params)
    palm = grasp.palm
    forces = _balance(model, np.vstack([contacts, palm.points]),
                      np.vstack([normals, palm.normals]))
    from .styles import _candidate

    return _candidate(model, 2, params, forces[:3], friction, palm, palm_forces=forces[3:])


def solve_target(obj: ParametricSurface, grasp: GraspCandidate,
                 hand: BarrettKinematics | None = None,
                 pregrasp_distance: float = PREGRASP_DISTANCE, up: ArrayLike = (0.0, 0.0, 1.0),
                 on_table: bool = True, mesh: tuple[np.ndarray, np.ndarray] | None = None,
                 friction: float = 0.5, model: ObjectModel | None = None) -> GraspTarget:
    """The :class:`GraspTarget` of ``grasp`` on ``obj``.

    Parameters
    ----------
    obj : ParametricSurface
    grasp : GraspCandidate
    hand : BarrettKinematics, optional
        Defaults to ``BarrettKinematics()``.
    pregrasp_distance : float
        How far (m) the pre-grasp pose backs off (see :func:`approach_direction`).
    up : (3,) array
        The object frame's "up": the palm prefers the side of the contacts along it.
    on_table : bool
        The object stands on a support plane through its lowest point (along ``up``):
        the hand must not reach below it.
    mesh : (vertices, triangles), optional
        The object's mesh for the penetration check (``obj.mesh(32)`` by default).
    friction : float
        For the quality of a style-2 grasp, whose finger contacts are where the fingers
        land (the palm is placed first).
    model : ObjectModel, optional
        The planner's model of ``obj`` (computed for style 2 if not given).

    Returns
    -------
    GraspTarget
        ``feasible`` when every rounded tip is within 1 mm of its target, the hand
        reaches no more than 1 mm into the object (or below its support), every contact
        meets a pad's side or a tip's end and lies in its finger's closing plane;
        ``reason`` says why not. Both palm sides (styles 1 and 3) and both ways of giving
        the F1/F2 pair's contacts to F1 and F2 are tried, the preferred side first.
    """
    kinematics = hand or BarrettKinematics()
    if not (np.isfinite(pregrasp_distance) and pregrasp_distance >= 0):
        raise ValueError(f"pregrasp_distance must be finite and >= 0; got {pregrasp_distance!r}")
    up = unit_up(up)
    support = support_plane(obj, up) if on_table else None
    if mesh is None and obj.closed:
        mesh = obj.mesh(32)
    if grasp.palm is not None:
        return _palm_target(obj, kinematics, grasp, mesh, support, pregrasp_distance, friction,
                            model)
    best = None
    for side in _palm_sides(grasp, up):
        starts = []
        for order in ([0, 1, 2], [1, 0, 2]):
            centres = grasp.contacts[order] + kinematics.params.D3 * grasp.normals[order]
            q0, M0 = closed_form(kinematics, centres, side)
            closed_tips, _ = _fingertips_in_object(kinematics, M0, q0)
            starts.append((np.linalg.norm(closed_tips - centres, axis=-1), order, q0, M0))
        starts.sort(key=lambda start: start[0].max())
        if support is not None and best is not None:
            # A palm that starts below the table is not expected to end above it (the
            # refinement moves the pose by 15-25 mm): skip this side, to save time.
            palm = to_matrix(starts[0][3])[:3, 3]
            if palm @ support[0] < support[1]:
                continue
        for closed_residuals, order, q0, M0 in starts:
            contacts, normals = grasp.contacts[order], grasp.normals[order]
            centres = contacts + kinematics.params.D3 * normals
            M, q = refine(kinematics, centres, normals, M0, q0, obj.size)
            tips, pads = _fingertips_in_object(kinematics, M, q)
            residuals = np.linalg.norm(tips - centres, axis=-1)
            depth = penetration(obj, kinematics, M, q, mesh=mesh, support=support)
            misalignment = np.arccos(np.clip(np.sum(-pads * normals, axis=-1), -1, 1))
            axes = joint_axes(q, kinematics.params) @ to_matrix(M)[:3, :3].T
            off_plane = float(np.abs(np.sum(axes * normals, axis=-1)).max())
            score = (max(residuals.max() - RESIDUAL_LIMIT, 0) + max(depth - PENETRATION_LIMIT, 0)
                     + 0.01 * max(misalignment.max() - PAD_ALIGNMENT_LIMIT, 0)
                     + 0.01 * max(off_plane - PLANE_LIMIT, 0))
            candidate = (score, order, M, q, residuals, closed_residuals, depth, misalignment,
                         off_plane)
            if best is None or candidate[0] < best[0]:
                best = candidate
            # Try the other F1/F2 assignment only when a fingertip misses (a heuristic to
            # save time: when the tips reach, the other assignment was not seen to help).
            if best[0] == 0 or residuals.max() <= RESIDUAL_LIMIT:
                break
        assert best is not None              # every side tries at least one start
        if best[0] == 0:
            break
    assert best is not None                  # the first side is never skipped
    _, order, M, q, residuals, closed_residuals, depth, misalignment, off_plane = best
    reasons = []
    if residuals.max() > RESIDUAL_LIMIT:
        reasons.append(f"a fingertip stays {1000 * residuals.max():.1f} mm from its contact "
                       f"(limit {1000 * RESIDUAL_LIMIT:.0f} mm): the hand cannot reach it")
    if depth > PENETRATION_LIMIT:
        reasons.append(f"the hand reaches {1000 * depth:.1f} mm into the object or below "
                       "its support")
    if misalignment.max() > PAD_ALIGNMENT_LIMIT:
        reasons.append(f"a pad meets its contact at {np.degrees(misalignment.max()):.0f}° "
                       f"(limit {np.degrees(PAD_ALIGNMENT_LIMIT):.0f}°): the finger's back "
                       "would touch")
    if off_plane > PLANE_LIMIT:
        reasons.append(f"a contact normal leaves its finger's closing plane (|N·a| = "
                       f"{off_plane:.2f}, limit {PLANE_LIMIT})")
    back = approach_direction(M, grasp.normals, up)
    M_pregrasp = translator(pregrasp_distance * back) * M
    q_preshape = preshape(kinematics, M, q, grasp.contacts[order], grasp.normals[order])
    ordered = replace(grasp, params=grasp.params[order], contacts=grasp.contacts[order],
                      normals=grasp.normals[order], forces=grasp.forces[order])
    return GraspTarget(ordered, M, q, M_pregrasp, q_preshape, residuals, closed_residuals,
                       misalignment, depth, np.nan, not reasons, "; ".join(reasons))


def _palm_target(obj, kinematics, grasp, mesh, support, pregrasp_distance, friction,
                 model=None):
    """Style 2: the palm on the object first, the fingers closed onto it."""
    if mesh is None:
        raise ValueError("a style-2 target needs a closed object (its mesh)")
    landing = _palm_on_object(obj, kinematics, grasp, mesh, support)
    palm_normal = -grasp.palm.normal
    if landing is None:
        return GraspTarget(grasp, translator(np.zeros(3)), np.zeros(4), translator(
            np.zeros(3)), np.zeros(4), np.full(3, np.inf), np.full(3, np.nan),
            np.full(3, np.nan), 0.0, np.nan, False,
            "with the palm on the object, a finger closes without touching it")
    M, q, landed, depth = landing
    landed_grasp = _landed_grasp(model or object_model(obj), grasp, landed, friction)
    tips, pads = _fingertips_in_object(kinematics, M, q)
    centres = landed_grasp.contacts + kinematics.params.D3 * landed_grasp.normals
    residuals = np.linalg.norm(tips - centres, axis=-1)
    q0, M0 = closed_form(kinematics, centres, grasp.palm.normal)
    closed_tips, _ = _fingertips_in_object(kinematics, M0, q0)
    misalignment = np.arccos(np.clip(np.sum(-pads * landed_grasp.normals, -1), -1, 1))
    T = to_matrix(M)
    palm_centre = T[:3, :3] @ [0.0, 0.0, kinematics.params.palm_top] + T[:3, 3]
    palm_gap = float(np.linalg.norm(palm_centre - grasp.palm.touch))
    reasons = []
    if residuals.max() > RESIDUAL_LIMIT:
        reasons.append(f"a fingertip stays {1000 * residuals.max():.1f} mm from the surface")
    if depth > PENETRATION_LIMIT:
        reasons.append(f"closing on the object, the hand reaches {1000 * depth:.1f} mm into "
                       "it (the inner links meet it before the pads: the real hand's "
                       "TorqueSwitch would stop them)")
    if misalignment.max() > PAD_ALIGNMENT_LIMIT:
        reasons.append(f"a pad meets the object at {np.degrees(misalignment.max()):.0f}°")
    M_pregrasp = translator(pregrasp_distance * (-palm_normal)) * M
    q_preshape = preshape(kinematics, M, q, landed_grasp.contacts, landed_grasp.normals)
    return GraspTarget(landed_grasp, M, q, M_pregrasp, q_preshape, residuals,
                       np.linalg.norm(closed_tips - centres, axis=-1),
                       misalignment, depth, palm_gap, not reasons, "; ".join(reasons))


__all__ = ["GraspTarget", "solve_target", "closed_form", "refine", "finger_reach",
           "penetration", "hand_surface_points", "preshape", "approach_direction",
           "RESIDUAL_LIMIT", "PENETRATION_LIMIT", "PREGRASP_DISTANCE", "PRESHAPE_CLEARANCE"]
