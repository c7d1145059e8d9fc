"""The target of a grasp (sec. 8, eqs. 52-58): the hand pose and finger angles that put
the fingertips on the contacts.

``solve_target`` starts from the paper's closed form (the spread from eq. 52, each
finger's opening from eqs. 53-57, the hand pose M = M3 M2 M1 of eq. 58 aligning the
fingertip circle with the contact circle) and refines it by least squares on the CGA
forward kinematics within the joint limits, trying both ways of giving the two contacts
of the F1/F2 pair to F1 and F2. The pose is a CGA motor M_OH (hand frame W → object
frame O); the math here never imports pydrake (``GraspTarget.X_OH`` converts on demand).
"""

from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import brentq, least_squares

from ..cga import (Motor, circle_through, line, motor, motor_exp, to_matrix,
                   transform_points, translator)
from ..cga.kernels import EUCLIDEAN_BIVECTOR, INFINITY_VECTOR, bivector_from_vector
from ..cga.multivector import Multivector
from ..hand import BarrettKinematics
from ..hand.params import SPREAD_SIGNS
from ..objects.mesh import distance_to_mesh, winding_numbers

#: Largest fingertip-to-contact distance (m) of a feasible target.
RESIDUAL_LIMIT = 1e-3
#: Largest penetration (m) of the hand into the object at a feasible target.
PENETRATION_LIMIT = 1e-3
#: Default distance (m) of the pre-grasp pose behind the target, along the palm normal.
PREGRASP_DISTANCE = 0.08
#: Weight (per radian, relative to metres) of the pads' alignment with the contact
#: normals in the first refinement stage.
NORMAL_WEIGHT = 0.01


@dataclass(frozen=True)
class GraspTarget:
    """The target of a grasp.

    Attributes
    ----------
    grasp : GraspCandidate
        The grasp, with its contacts in the finger order the target uses.
    M_OH : Motor
        The hand's palm frame W in the object frame O, as a CGA motor.
    q : (4,) array
        The target configuration (spread, inner_1, inner_2, inner_3), radians.
    M_OH_pregrasp : Motor
        The pre-grasp pose: backed off along the palm normal.
    q_pregrasp : (4,) array
        The pre-grasp configuration: the target's spread, fingers open.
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
    reason : str
        Why the target is not feasible ("" if it is).
    """

    grasp: object
    M_OH: Motor
    q: np.ndarray
    M_OH_pregrasp: Motor
    q_pregrasp: np.ndarray
    residuals: np.ndarray
    closed_form_residuals: np.ndarray
    pad_misalignment: np.ndarray
    penetration: float
    palm_gap: float
    feasible: bool
    reason: str

    @property
    def T_OH(self):
        """The target pose as a 4x4 homogeneous transform."""
        return to_matrix(self.M_OH)

    @property
    def X_OH(self):
        """The target pose as a pydrake RigidTransform."""
        from pydrake.math import RigidTransform

        return RigidTransform(self.T_OH)

    @property
    def X_OH_pregrasp(self):
        """The pre-grasp pose as a pydrake RigidTransform."""
        from pydrake.math import RigidTransform

        return RigidTransform(to_matrix(self.M_OH_pregrasp))


# ---- the paper's closed form ------------------------------------------------------------

def finger_reach(params, theta):
    """In-plane distance from a finger's spread axis to its pad point, and the pad point's
    height above W, at inner angle θ (outer θ/3): eq. (57) with the pad offset D3.

    Eq. (57) reads A1 + A2 cos(θ + Φ2) + A3 cos(4θ/3 + Φ2 + Φ3) for the end of the
    link axis; the pad point adds D3 across the outer link.
    """
    p = params
    inner, outer = theta + p.Phi2, 4.0 * theta / 3.0 + p.Phi2 + p.Phi3
    reach = p.A1 + p.A2 * np.cos(inner) + p.A3 * np.cos(outer) - p.D3 * np.sin(outer)
    height = p.Dw + p.A2 * np.sin(inner) + p.A3 * np.sin(outer) + p.D3 * np.cos(outer)
    return reach, height


def _solve_opening(params, distance):
    """The inner angle θ with finger_reach(θ) = distance (eq. 57), clamped to the range."""
    low, high = params.inner_range
    f = lambda theta: finger_reach(params, theta)[0] - distance  # noqa: E731
    if f(low) * f(high) > 0:
        return low if abs(f(low)) < abs(f(high)) else high
    return brentq(f, low, high, xtol=1e-12)


def closed_form(kinematics, contacts, palm_side):
    """The paper's target: (q, M_OH) from eqs. (52-58).

    Parameters
    ----------
    contacts : (3, 3) array
        P1, P2, P3 in O, rows F1, F2, F3.
    palm_side : (3,) array
        A unit vector: the palm sits on this side of the contacts' plane.
    """
    p = kinematics.params
    P1, P2, P3 = contacts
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
    for k, P in enumerate(contacts):
        planar = np.array([(P - c) @ x, (P - c) @ y])
        axis = np.array([SPREAD_SIGNS[k] * p.Aw, 0.0])
        q[1 + k] = _solve_opening(p, np.linalg.norm(planar - axis))
    # Eq. (58): M1 moves the fingertip circle's centre onto the contact circle's, M2 turns
    # its plane onto theirs (the hand's z onto z), M3 turns about the circle's axis until
    # X3 lies on P3. Applied in that order: M = M3 M2 M1.
    tips = kinematics.fingertip_positions(q)
    Z_h = circle_through(*tips)                       # Z_h* = X1 ∧ X2 ∧ X3
    M1 = translator(c - Z_h.center)
    n_h = Z_h.normal if Z_h.normal[2] > 0 else -Z_h.normal   # the hand's side: +z of W
    axis = np.cross(n_h, z)
    angle = np.arctan2(np.linalg.norm(axis), n_h @ z)
    if np.linalg.norm(axis) < 1e-12:                  # parallel, or opposite: a half turn
        axis = _perpendicular(z)
    M2 = motor(line(c, axis), angle)
    moved = transform_points(M2 * M1, tips[2])
    a, b = moved - c, P3 - c
    M3 = motor(line(c, z), np.arctan2(np.cross(a, b) @ z, a @ b))
    return q, M3 * M2 * M1


def _perpendicular(v):
    helper = np.array([1.0, 0, 0]) if abs(v[0]) < 0.9 else np.array([0, 1.0, 0])
    w = np.cross(v, helper)
    return w / np.linalg.norm(w)


# ---- refinement -------------------------------------------------------------------------

def _pose_update(delta):
    """Motors exp(δ) of 6-vectors δ = (ω, v) (..., 6): rotation vector ω, translation v
    (to first order; exactly a screw motion)."""
    values = np.zeros(delta.shape[:-1] + (32,))
    values[..., EUCLIDEAN_BIVECTOR] = -0.5 * bivector_from_vector(delta[..., :3])
    values[..., INFINITY_VECTOR] = -0.5 * delta[..., 3:]
    values[..., INFINITY_VECTOR + 1] = -0.5 * delta[..., 3:]
    return motor_exp(Multivector(values))


def _fingertips_in_object(kinematics, M, q):
    """Fingertips and pad normals (..., 3, 3) in O for motors M (...) and q (..., 4)."""
    tips, normals = kinematics.fingertip_frames(q)
    T = to_matrix(M)
    rotation = T[..., None, :3, :3]
    moved = np.einsum("...ij,...j->...i", rotation, tips) + T[..., None, :3, 3]
    return moved, np.einsum("...ij,...j->...i", rotation, normals)


def refine(kinematics, contacts, normals, M0, q0, size, step=1e-7):
    """Least squares on (pose, q) within joint limits: first fingertips on contacts with
    the pads facing the contacts (weighted), then the fingertips exactly. The pose is
    exp(δ) M0; Jacobians are forward differences evaluated as one batch."""
    p = kinematics.params
    low = np.concatenate([np.full(6, -np.inf), p.lower_limits])
    high = np.concatenate([np.full(6, np.inf), p.upper_limits])

    def residuals(X, weight):
        X = np.atleast_2d(X)
        M = _pose_update(X[:, :6]) * M0
        q = np.clip(X[:, 6:], p.lower_limits, p.upper_limits)
        tips, pads = _fingertips_in_object(kinematics, M, q)
        position = (tips - contacts).reshape(len(X), -1) / size
        if weight == 0:
            return position
        return np.concatenate([position, weight * (pads + normals).reshape(len(X), -1) / size],
                              axis=1)

    def jacobian(x, weight):
        # Step inside the bounds: backwards at an upper limit.
        h = np.where(x + step <= high, step, -step)
        X = x + np.diag(h)
        return ((residuals(X, weight) - residuals(x, weight)) / h[:, None]).T

    x = np.concatenate([np.zeros(6), np.clip(q0, p.lower_limits, p.upper_limits)])
    # A loose first stage (the pads' alignment only shapes the start), an exact second.
    for weight, tolerance, evaluations in ((NORMAL_WEIGHT, 1e-6, 30), (0.0, 1e-12, 80)):
        result = least_squares(
            lambda v, w=weight: residuals(v, w)[0], x, jac=lambda v, w=weight: jacobian(v, w),
            bounds=(low, high), xtol=tolerance, ftol=tolerance, gtol=tolerance,
            max_nfev=evaluations)
        x = result.x
    return _pose_update(x[:6]) * M0, x[6:]


# ---- penetration ------------------------------------------------------------------------

def hand_surface_points(kinematics, q):
    """Points (n, 3) in W on the surfaces of the hand that face an object: the palm
    plate's top and each finger link's pad side (away from the fingertip itself)."""
    p = kinematics.params
    hand = kinematics.forward(q)
    top = p.Dw - p.palm_depth
    gx, gy = np.meshgrid(np.linspace(-0.8, 0.8, 5) * p.palm_radius,
                         np.linspace(-0.45, 0.45, 3) * p.palm_radius)
    palm = np.stack([gx.ravel(), gy.ravel(), np.full(gx.size, top)], axis=-1)
    points = [palm]
    for k in range(3):
        x1, x2, x3 = hand.joint_points[k]
        pad = (hand.fingertips[k] - x3) / p.D3            # the outer link's inner normal
        axis = hand.axes.direction[k, 1]
        inner_normal = np.cross(axis, (x2 - x1) / np.linalg.norm(x2 - x1))
        # Orient the inner link's normal like the outer one's (same side of the finger).
        outer_normal = np.cross(axis, (x3 - x2) / np.linalg.norm(x3 - x2))
        if outer_normal @ pad < 0:
            inner_normal = -inner_normal
        for start, end, normal, stop in ((x1, x2, inner_normal, 1.0), (x2, x3, pad, 0.6)):
            for f in np.linspace(0.15, stop, 5):
                points.append((start + f * (end - start) + p.D3 * normal)[None])
    return np.concatenate(points)


def penetration(obj, kinematics, M_OH, q, mesh=None, support=None):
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
        inside = winding_numbers(points, vertices, triangles) > 0.5
        if inside.any():
            depth = max(depth, float(distance_to_mesh(points[inside], vertices,
                                                      triangles).max()))
    return depth


# ---- the target -------------------------------------------------------------------------

def _palm_sides(grasp, up):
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
    plane π1 (z_W = -n(π1), the palm surface's centre on ``palm.touch``, x_W along the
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
    T[:3, 3] = palm.touch - (p.Dw - p.palm_depth) * z
    M = from_matrix(T)
    vertices, triangles = mesh
    angles = np.linspace(*p.inner_range, 71)
    q = np.zeros(4)
    for k in range(3):
        def tips(theta):
            configuration = np.zeros((np.size(theta), 4))
            configuration[:, 1 + k] = theta
            return transform_points(M, kinematics.fingertip_positions(configuration)[:, k])
        inside = winding_numbers(tips(angles), vertices, triangles) > 0.5
        first = int(np.argmax(inside))
        if not inside[first] or first == 0:
            return None
        low, high = angles[first - 1], angles[first]
        for _ in range(30):                         # bisection onto the surface
            middle = 0.5 * (low + high)
            if winding_numbers(tips(middle), vertices, triangles)[0] > 0.5:
                high = middle
            else:
                low = middle
        q[1 + k] = low
    landed, _ = _fingertips_in_object(kinematics, M, q)
    return M, q, landed, penetration(obj, kinematics, M, q, mesh=mesh, support=support)


def _landed_grasp(obj, grasp, landed, friction):
    """The style-2 grasp with its finger contacts where the fingers landed."""
    from .planner import object_model
    from .styles import _balance, _evaluate, _refine

    model = object_model(obj)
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


def solve_target(obj, grasp, hand=None, pregrasp_distance=PREGRASP_DISTANCE,
                 up=(0.0, 0.0, 1.0), on_table=True, mesh=None, friction=0.5):
    """The :class:`GraspTarget` of ``grasp`` on ``obj``.

    Parameters
    ----------
    obj : ParametricSurface
    grasp : GraspCandidate
    hand : BarrettKinematics, optional
        Defaults to ``BarrettKinematics()``.
    pregrasp_distance : float
        How far (m) the pre-grasp pose backs off along the palm normal.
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

    Returns
    -------
    GraspTarget
        ``feasible`` when every fingertip is within 1 mm of its contact and the hand
        reaches no more than 1 mm into the object (or below its support); ``reason``
        says why not. Both palm sides (styles 1 and 3) and both ways of giving the F1/F2
        pair's contacts to F1 and F2 are tried, the preferred side first.
    """
    kinematics = hand or BarrettKinematics()
    if not (np.isfinite(pregrasp_distance) and pregrasp_distance >= 0):
        raise ValueError(f"pregrasp_distance must be finite and >= 0; got {pregrasp_distance!r}")
    up = np.asarray(up, dtype=float) / np.linalg.norm(up)
    support = None
    if on_table:
        lowest = float((obj.points(*obj.sample(24, 48)).reshape(-1, 3) @ up).min())
        support = (up, lowest)
    if mesh is None and obj.closed:
        mesh = obj.mesh(32)
    if grasp.palm is not None:
        return _palm_target(obj, kinematics, grasp, mesh, support, pregrasp_distance, friction)
    best = None
    for side in _palm_sides(grasp, up):
        starts = []
        for order in ([0, 1, 2], [1, 0, 2]):
            contacts = grasp.contacts[order]
            q0, M0 = closed_form(kinematics, contacts, side)
            closed_tips, _ = _fingertips_in_object(kinematics, M0, q0)
            starts.append((np.linalg.norm(closed_tips - contacts, axis=-1), order, q0, M0))
        starts.sort(key=lambda start: start[0].max())
        for attempt, (closed_residuals, order, q0, M0) in enumerate(starts):
            contacts, normals = grasp.contacts[order], grasp.normals[order]
            M, q = refine(kinematics, contacts, normals, M0, q0, obj.size)
            tips, pads = _fingertips_in_object(kinematics, M, q)
            residuals = np.linalg.norm(tips - contacts, axis=-1)
            depth = penetration(obj, kinematics, M, q, mesh=mesh, support=support)
            score = max(residuals.max() - RESIDUAL_LIMIT, 0) + max(depth - PENETRATION_LIMIT, 0)
            candidate = (score, order, M, q, residuals, closed_residuals, depth,
                         np.arccos(np.clip(np.sum(-pads * normals, axis=-1), -1, 1)))
            if best is None or candidate[0] < best[0]:
                best = candidate
            # The other F1/F2 assignment can only help a fingertip that misses.
            if best[0] == 0 or residuals.max() <= RESIDUAL_LIMIT:
                break
        if best[0] == 0:
            break
    _, order, M, q, residuals, closed_residuals, depth, misalignment = best
    reasons = []
    if residuals.max() > RESIDUAL_LIMIT:
        reasons.append(f"a fingertip stays {1000 * residuals.max():.1f} mm from its contact "
                       f"(limit {1000 * RESIDUAL_LIMIT:.0f} mm): the hand cannot reach it")
    if depth > PENETRATION_LIMIT:
        reasons.append(f"the hand reaches {1000 * depth:.1f} mm into the object or below "
                       "its support")
    palm_normal = to_matrix(M)[:3, 2]
    M_pregrasp = translator(-pregrasp_distance * palm_normal) * M
    q_pregrasp = np.array([q[0], 0.0, 0.0, 0.0])
    ordered = replace(grasp, params=grasp.params[order], contacts=grasp.contacts[order],
                      normals=grasp.normals[order], forces=grasp.forces[order])
    return GraspTarget(ordered, M, q, M_pregrasp, q_pregrasp, residuals, closed_residuals,
                       misalignment, depth, np.nan, not reasons, "; ".join(reasons))


def _palm_target(obj, kinematics, grasp, mesh, support, pregrasp_distance, friction):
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
    landed_grasp = _landed_grasp(obj, grasp, landed, friction)
    tips, pads = _fingertips_in_object(kinematics, M, q)
    residuals = np.linalg.norm(tips - landed_grasp.contacts, axis=-1)
    q0, M0 = closed_form(kinematics, landed_grasp.contacts, grasp.palm.normal)
    closed_tips, _ = _fingertips_in_object(kinematics, M0, q0)
    misalignment = np.arccos(np.clip(np.sum(-pads * landed_grasp.normals, -1), -1, 1))
    T = to_matrix(M)
    palm_centre = T[:3, :3] @ [0.0, 0.0, kinematics.params.Dw - kinematics.params.palm_depth] \
        + T[:3, 3]
    palm_gap = float(np.linalg.norm(palm_centre - grasp.palm.touch))
    reasons = []
    if residuals.max() > RESIDUAL_LIMIT:
        reasons.append(f"a fingertip stays {1000 * residuals.max():.1f} mm from the surface")
    if depth > PENETRATION_LIMIT:
        reasons.append(f"closing on the object, the hand reaches {1000 * depth:.1f} mm into "
                       "it (the inner links meet it before the pads: the real hand's "
                       "TorqueSwitch would stop them)")
    M_pregrasp = translator(pregrasp_distance * (-palm_normal)) * M
    return GraspTarget(landed_grasp, M, q, M_pregrasp, np.zeros(4), residuals,
                       np.linalg.norm(closed_tips - landed_grasp.contacts, axis=-1),
                       misalignment, depth, palm_gap, not reasons, "; ".join(reasons))


__all__ = ["GraspTarget", "solve_target", "closed_form", "refine", "finger_reach",
           "penetration", "hand_surface_points", "RESIDUAL_LIMIT", "PENETRATION_LIMIT",
           "PREGRASP_DISTANCE"]
