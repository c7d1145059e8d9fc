"""The target of a grasp (sec. 8, eqs. 52-58): the hand pose and finger angles that put
the fingertips on the contacts.

``solve_target`` starts from the paper's closed form (the spread from eq. 52, each
finger's opening from eqs. 53-57, the hand pose M = M3 M2 M1 of eq. 58 aligning the
fingertip circle with the contact circle) and refines it by least squares on the CGA
forward kinematics within the joint limits, trying both ways of giving the two contacts
of the F1/F2 pair to F1 and F2. Where that leaves a fingertip off its contact, a pad
facing away, or any part of the hand in the object or below its table,
``refine_with_clearance`` solves again with the contacts free to slide on the surface and
the hand's depth in the object (by its signed distance) and below the table as residuals;
the grasp is kept if friction still closes it. The pose is a CGA motor M_OH (palm frame
H → object frame O); the math here never imports pydrake (``GraspTarget.X_OH`` converts
on demand).

Contact model: the outer link ends in a rounded tip, a cylinder of radius D3 about the
link's joint axis centred on x3' (the paper's x3, the end of the link axis). A fingertip
touches a contact P of outward normal N when x3' = P + D3 N, with the touching direction
-N on the pad's side of the finger (within 90° of the pad normal); its pad point (the
D-H tip) is where the tip touches a contact facing the pad squarely.
"""

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import OptimizeResult, brentq, least_squares

from ..cga import (Motor, circle_through, line, motor, motor_exp, to_matrix,
                   transform_points, translator)
from ..cga.kernels import EUCLIDEAN_BIVECTOR, INFINITY_VECTOR, bivector_from_vector
from ..cga.multivector import Multivector
from ..hand import BarrettKinematics, BarrettParams, decoupled
from ..hand.params import SPREAD_SIGNS
from ..objects.distance import SurfaceDistance
from ..objects.surface import ParametricSurface
from ..vectors import cross
from .candidates import GraspCandidate, ObjectModel
from .planner import object_model, support_plane, unit_up
from .styles import style_of

if TYPE_CHECKING:
    from .wrap import Wrap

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
#: Weight (over the object's size) of each hand point's depth inside the object or below
#: its support in :func:`refine_with_clearance`.
CLEARANCE_WEIGHT = 3.0
#: How far (m) :func:`refine_with_clearance` holds the palm and the links off the object,
#: and the whole hand off its support (the rounded tips touch the object).
LINK_CLEARANCE = 0.5e-3
#: Weight (over the object's size) of the contacts' drift from where the planner put them,
#: in :func:`refine_with_clearance`.
DRIFT_WEIGHT = 0.05
#: :func:`refine_with_clearance` turns each pad to face its contact within this angle
#: (rad), with weight PAD_WEIGHT per unit of cosine.
PAD_FACING = np.radians(80.0)
PAD_WEIGHT = 0.1
#: Deeper (m) than this in the object or below its table, a target that meets every limit
#: is solved again by :func:`refine_with_clearance` (shallower is the refinement's own
#: rounding: the cylinder's style-3 targets end 2e-9 m in, and sliding them took 3 s for
#: 0.6 µm).
SLIDE_DEPTH = 1e-5
#: Most residual evaluations of each round of :func:`refine_with_clearance`.
CLEARANCE_EVALUATIONS = 60
#: The hand points a round of :func:`refine_with_clearance` watches: those nearer (m) than
#: this to the object or the support where the round starts (beyond their margins).
WATCH_DISTANCE = 0.005
#: A round of :func:`refine_with_clearance` stops once the hand is placed: every rounded
#: tip within PLACED_TIPS (m) of its contact, every contact normal within PLACED_PLANE of
#: its finger's closing plane, every pad facing its contact, and no watched point more
#: than PLACED_DEPTH (m) inside its margin; further steps would only trade the contacts'
#: drift against the rest.
PLACED_TIPS = 1e-4
PLACED_PLANE = 0.01
PLACED_DEPTH = 0.25e-3
#: ... or once it stalls: its cost fell by less than STALL_DECREASE (relative) over its
#: last STALL_ITERATIONS iterations.
STALL_ITERATIONS = 8
STALL_DECREASE = 0.01
#: Most rounds of :func:`refine_with_clearance`: a round ends by solving; the next one
#: starts only if a point it did not watch ended inside, and watches it too.
CLEARANCE_ROUNDS = 4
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
        The target configuration (spread, inner_1, inner_2, inner_3), radians: the
        fingers' motor commands (see ``wrap``).
    M_OH_pregrasp : Motor
        The pre-grasp pose: backed off from the target along :func:`approach_direction`
        (styles 1 and 3) or the palm normal (style 2).
    q_preshape : (4,) array
        The pre-grasp configuration, α_a of eq. 59 (:func:`preshape`): the target's
        spread, each finger opened until its rounded tip stands PRESHAPE_CLEARANCE off
        its contact; for style 2 the open hand (spread 0, the fingers straight), which
        reaches least towards the object while the hand turns to it on the approach.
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
    contacts_moved : float
        How far (m) :func:`refine_with_clearance` slid the contacts from where the planner
        put them (0 where the hand takes the planner's contacts as they are, and for a
        target found hand first, which has no planner's contacts).
    hand_first : bool
        Found by closing the hand on the object (:mod:`drake_grasp.grasping.closing`)
        rather than from the planner's contacts; its ``closed_form_residuals`` are NaN.
    wrap : Wrap or None
        Style 2: the fingers wrapped on the object as the TorqueSwitch closes them
        (:mod:`drake_grasp.grasping.wrap`), with every contact; then ``q`` is the motor
        command that stops them there and ``residuals`` each finger's last part's
        distance to the surface. None for styles 1 and 3.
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
    contacts_moved: float = 0.0
    hand_first: bool = False
    wrap: "Wrap | None" = None

    @property
    def q_reach(self) -> np.ndarray:
        """α_t of eq. 59 before the grasp is latched: q, but for style 2 the wrap's
        pre-shape (``wrap.q_open``, clear of the object all the way in): a wrap's fingers
        close only once the palm is on the object (:class:`~drake_grasp.grasping.wrap.Wrap`)."""
        return self.wrap.q_open if self.wrap is not None else self.q

    @property
    def joints(self) -> np.ndarray:
        """Where the target leaves the hand's joints, a decoupled configuration (7,): the
        wrap's for style 2, else q's with each outer joint at a third of its inner."""
        return self.wrap.joints if self.wrap is not None else decoupled(self.q)

    @property
    def style(self) -> int:
        """The grasp's style as its contacts show it (:func:`.styles.style_of`): a
        parallel pinch is style 3 even where the search for style 1 found it."""
        return style_of(self.grasp)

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


def _margins(parts: np.ndarray) -> np.ndarray:
    """How far (m) each hand point is held off the object: the rounded tips touch it,
    every other part keeps LINK_CLEARANCE."""
    return np.where(parts == "tip", 0.0, LINK_CLEARANCE)


def _object_gap(distance: SurfaceDistance, points: np.ndarray,
                margins: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Hand points' clearance (m) from the object beyond their margins (negative: too
    deep), and its gradient (the surface's normal)."""
    phi, normal = distance(points)
    return phi - margins, normal


def _support_gap(support: tuple[np.ndarray, float],
                 points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Hand points' clearance (m) above the support beyond LINK_CLEARANCE (the tips too
    are held off it), and its gradient (up)."""
    up, height = support
    return points @ up - height - LINK_CLEARANCE, np.broadcast_to(up, points.shape)


def _named(part: str) -> str:
    """A hand part with its article: "an inner link", "a tip"."""
    return f"{'an' if part[0] in 'io' else 'a'} {part}"


def _surface_params_near(model: ObjectModel, points: np.ndarray) -> np.ndarray:
    """The (s, t) (k, 2) of the surface points nearest ``points`` (k, 3): from the nearest
    of the model's samples, by the planner's Levenberg-Marquardt."""
    from .styles import _refine

    start = model.params[np.argmin(np.linalg.norm(model.points[None] - points[:, None],
                                                  axis=-1), axis=1)][None]
    params, _ = _refine(model, start, lambda pts, nrm, rows: (
        (pts - points) / model.surface.size).reshape(len(pts), -1))
    return params[0]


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


def refine_with_clearance(kinematics: BarrettKinematics, surface: ParametricSurface,
                          distance: SurfaceDistance | None, params0: np.ndarray, M0: Motor,
                          q0: np.ndarray, support: tuple[np.ndarray, float] | None = None,
                          step: float = 1e-7) -> tuple[Motor, np.ndarray, np.ndarray]:
    """Least squares on (pose, q, the contacts' (s, t)) that brings the rounded tips onto
    contacts free to slide on the surface while it keeps the hand out of the object and
    above its support.

    The residuals: each rounded tip's centre on H(s, t) + D3 N(s, t) (N of eq. 42), each
    contact normal in its finger's closing plane, each pad facing its contact within
    PAD_FACING, and, weighted by CLEARANCE_WEIGHT, how deep each point of
    :func:`hand_surface_points` lies inside the object (by its signed ``distance``) or
    below ``support`` - the palm and the links held LINK_CLEARANCE off the object, the
    rounded tips touching it, the whole hand LINK_CLEARANCE above the support - plus a
    weak pull (DRIFT_WEIGHT) of the contacts towards where ``params0`` put them. The pose
    is exp(δ) M0; the Jacobian takes forward differences of every residual but the
    depths, whose rows are the distance's gradient (the surface normal) times the hand
    points' differences.

    Only the hand points within WATCH_DISTANCE of the object or the support where a round
    starts are residuals of that round; a round that ends with a point it did not watch
    inside is followed by one that watches it too (at most CLEARANCE_ROUNDS). The object's
    own points in the hand's boxes (the other side of :func:`deepest_part`) are not
    residuals: a rim that reaches between the hand's points is found by the check, not
    pushed out here.

    Returns (M_OH, q, params (3, 2)).
    """
    p = kinematics.params
    size = surface.size
    periodic = surface.periodic_t
    start = surface.points(params0[:, 0], params0[:, 1])
    open_t = -np.inf if periodic else 0.0
    low = np.concatenate([np.full(6, -np.inf), p.lower_limits, np.tile([0.0, open_t], 3)])
    high = np.concatenate([np.full(6, np.inf), p.upper_limits,
                           np.tile([1.0, -open_t if periodic else 1.0], 3)])
    facing_floor = np.cos(PAD_FACING)

    def contacts_at(U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        u = U.reshape(U.shape[:-1] + (3, 2))
        s, t = u[..., 0], (u[..., 1] % 1.0 if periodic else u[..., 1])
        return surface.points(s, t), surface.normals(s, t)

    def fitted(X: np.ndarray) -> np.ndarray:
        """The residuals other than the depths, for rows X (R, 16); the surface is
        evaluated once per distinct row of contact parameters."""
        M = _pose_update(X[:, :6]) * M0
        q = X[:, 6:10]
        distinct, row = np.unique(X[:, 10:], axis=0, return_inverse=True)
        contacts, normals = (values[row.ravel()] for values in contacts_at(distinct))
        tips, pads = _fingertips_in_object(kinematics, M, q)
        rotation = to_matrix(M)[..., None, :3, :3]
        axes = np.einsum("...ij,...j->...i", rotation, joint_axes(q, p))
        facing = np.sum(-pads * normals, axis=-1)
        return np.concatenate([
            (tips - contacts - p.D3 * normals).reshape(len(X), -1) / size,
            PLANE_WEIGHT * np.sum(axes * normals, axis=-1),
            PAD_WEIGHT * np.maximum(facing_floor - facing, 0.0),
            DRIFT_WEIGHT * (contacts - start).reshape(len(X), -1) / size], axis=1)

    local, frame, parts = _hand_surface_table(p)
    margins = _margins(parts)

    def frames_at(x: np.ndarray) -> np.ndarray:
        """The hand's part frames (11, F, 4, 4) in O at x and at x plus a step along each
        pose and joint coordinate (the contacts do not move the hand)."""
        F = _hand_frames(kinematics, x[6:10] + np.vstack([np.zeros(4), step * np.eye(4)]))
        T = to_matrix(_pose_update(x[:6]) * M0)
        turned = to_matrix(_pose_update(x[:6] + step * np.eye(6)) * M0)
        return np.concatenate([T @ F[:1], turned[:, None] @ F[0], T @ F[1:]])

    def object_gap(points: np.ndarray, chosen: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        assert distance is not None
        return _object_gap(distance, points, margins[chosen])

    def support_gap(points: np.ndarray, chosen: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        assert support is not None
        return _support_gap(support, points)

    obstacles = [gap for gap, present in ((object_gap, distance is not None),
                                          (support_gap, support is not None)) if present]

    def depths(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The depth residuals of the watched points and their Jacobian (m, 16)."""
        frames = frames_at(x)
        rows, J = [np.zeros(0)], [np.zeros((0, 16))]
        for gap_of, chosen in zip(obstacles, watched):
            moved = _placed(frames, local[chosen], frame[chosen])       # (11, m, 3)
            gap, gradient = gap_of(moved[0], chosen)
            inside = gap < 0
            J_rows = np.zeros((len(gap), 16))
            J_rows[:, :10] = -np.einsum("mi,kmi->mk", np.where(inside[:, None], gradient, 0.0),
                                        (moved[1:] - moved[0]) / step)
            rows.append(np.maximum(-gap, 0.0))
            J.append(J_rows)
        return (CLEARANCE_WEIGHT * np.concatenate(rows) / size,
                CLEARANCE_WEIGHT * np.concatenate(J) / size)

    last_depths: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}

    def depths_at(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """depths(x), computed once: least_squares asks for the residuals at x and then
        for the Jacobian at the same x."""
        key = x.tobytes()
        if key not in last_depths:
            last_depths.clear()
            last_depths[key] = depths(x)
        return last_depths[key]

    def residuals(x: np.ndarray) -> np.ndarray:
        return np.concatenate([fitted(x[None])[0], depths_at(x)[0]])

    def jacobian(x: np.ndarray) -> np.ndarray:
        h = np.where(x + step <= high, step, -step)
        at_x, *stepped = fitted(np.vstack([x, x + np.diag(h)]))
        J_fitted = ((np.array(stepped) - at_x) / h[:, None]).T
        return np.vstack([J_fitted, depths_at(x)[1]])

    x = np.concatenate([np.zeros(6), np.clip(q0, p.lower_limits, p.upper_limits),
                        np.asarray(params0, dtype=float).ravel()])
    x = np.clip(x, low, high)
    everything = np.arange(len(local))
    watched = [np.zeros(0, dtype=int)] * len(obstacles)
    for attempt in range(CLEARANCE_ROUNDS):
        T = to_matrix(_pose_update(x[:6]) * M0)
        points = _placed(T @ _hand_frames(kinematics, x[6:10]), local, frame)
        clearance = [gap_of(points, everything)[0] for gap_of in obstacles]
        if attempt and all(np.isin(np.flatnonzero(c < 0), w).all()
                           for c, w in zip(clearance, watched)):
            break                  # nothing left out of the last round is inside
        watched = [np.union1d(w, np.flatnonzero(c < WATCH_DISTANCE))
                   for c, w in zip(clearance, watched)]
        last_depths.clear()                 # they were of the points watched before
        x = least_squares(residuals, x, jac=jacobian, bounds=(low, high), xtol=1e-10,
                          ftol=1e-10, gtol=1e-10, max_nfev=CLEARANCE_EVALUATIONS,
                          callback=_placed_or_stalled(size)).x
    params = x[10:].reshape(3, 2).copy()
    if periodic:
        params[:, 1] %= 1.0
    return _pose_update(x[:6]) * M0, x[6:10], params


#: The rows of refine_with_clearance's residuals: the tips (9), the closing planes (3),
#: the pads' facing (3), the contacts' drift (9), then the depths.
_TIP_ROWS, _PLANE_ROWS, _PAD_ROWS, _DEPTH_ROWS = (slice(0, 9), slice(9, 12), slice(12, 15),
                                                  slice(24, None))


def _placed_or_stalled(size: float) -> Callable[[OptimizeResult], None]:
    """A least_squares callback for :func:`refine_with_clearance` (residuals in its
    order) that stops the solve once the hand is placed or the solve stalls (see
    PLACED_TIPS and STALL_ITERATIONS)."""
    costs: list[float] = []

    def callback(intermediate_result: OptimizeResult) -> None:
        r = intermediate_result.fun
        tips = np.linalg.norm(r[_TIP_ROWS].reshape(3, 3), axis=1) * size
        deepest = r[_DEPTH_ROWS].max(initial=0.0) * size / CLEARANCE_WEIGHT
        if (tips.max() <= PLACED_TIPS and np.abs(r[_PLANE_ROWS]).max() <= PLACED_PLANE
                and r[_PAD_ROWS].max() <= 0.0 and deepest <= PLACED_DEPTH):
            raise StopIteration
        costs.append(float(intermediate_result.cost))
        if (len(costs) > STALL_ITERATIONS
                and costs[-1 - STALL_ITERATIONS] - costs[-1]
                < STALL_DECREASE * costs[-1 - STALL_ITERATIONS]):
            raise StopIteration

    return callback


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
                 count: tuple[int, int, int] = (29, 3, 9)) -> np.ndarray:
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


@functools.lru_cache(maxsize=8)
def _hand_surface_table(params: BarrettParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The points of :func:`hand_surface_points` in their parts' own frames (n, 3), the
    frame of :func:`_hand_frames` each is in (n,), and the part it is on (n,). The frames:
    the palm's (H), a knuckle's (from its spread axis at z_H = Dw, x towards the inner
    joint, z along z_H), one link box's (for the inner and the outer link), and the
    rounded tip's (the outer link's axes at x3')."""
    from ..hand.sdf import finger_link_extents, knuckle_size

    p = params
    top = p.palm_top
    length, width, depth = p.palm_plate_size
    plate = ((-length / 2, length / 2), (-width / 2, width / 2), (top - depth, top))
    angle, height = np.meshgrid(np.linspace(0, 2 * np.pi, 16, endpoint=False),
                                np.linspace(0.0, top - depth, 4))
    palm = np.concatenate([
        _box_surface(plate, np.vstack([np.zeros(3), np.eye(3)]), count=(13, 9, 2)),
        np.stack([p.palm_radius * np.cos(angle.ravel()), p.palm_radius * np.sin(angle.ravel()),
                  height.ravel()], axis=-1)])
    identity = np.vstack([np.zeros(3), np.eye(3)])
    along, across, down = knuckle_size(p)
    knuckle = _box_surface(((0.0, along), (-across / 2, across / 2), (-down, 0.0)), identity,
                           count=(9, 9, 9))
    extents = finger_link_extents(p)
    inner, outer = (_box_surface(extents[name], identity) for name in ("inner", "outer"))
    angle, height = np.meshgrid(np.linspace(-np.pi / 2, np.pi / 2, 9),
                                np.linspace(-0.5, 0.5, 3) * p.finger_width)
    tip = np.stack([p.D3 * np.cos(angle.ravel()), p.D3 * np.sin(angle.ravel()), height.ravel()],
                   axis=-1)
    pieces = [(palm, "palm")]
    for k in range(3):
        if SPREAD_SIGNS[k]:
            pieces.append((knuckle, "knuckle"))
        pieces += [(inner, "inner link"), (outer, "outer link"), (tip, "tip")]
    local = np.concatenate([points for points, _ in pieces])
    frame = np.concatenate([np.full(len(points), i) for i, (points, _) in enumerate(pieces)])
    parts = np.concatenate([np.full(len(points), name) for points, name in pieces])
    return local, frame, parts


def _hand_frames(kinematics: BarrettKinematics, q: ArrayLike) -> np.ndarray:
    """The frames (..., F, 4, 4) in H of the parts of :func:`_hand_surface_table` for
    configurations q (..., 4) or decoupled ones (..., 7), in its order: the palm, then per finger its knuckle (F1
    and F2: it turns with the spread about its axis at (±Aw, 0, Dw)), its inner and outer
    link boxes (x along the link, +y the pad side) and its rounded tip (the outer link's
    axes at x3')."""
    p = kinematics.params
    q = np.asarray(q, dtype=float)
    hand = kinematics.forward(q)

    def unit(v: np.ndarray) -> np.ndarray:
        return v / np.linalg.norm(v, axis=-1, keepdims=True)

    def frame(origin: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        T = np.zeros(origin.shape[:-1] + (4, 4))
        T[..., :3, 0], T[..., :3, 1], T[..., :3, 2] = x, y, cross(x, y)
        T[..., :3, 3], T[..., 3, 3] = origin, 1.0
        return T

    frames = [np.broadcast_to(np.eye(4), q.shape[:-1] + (4, 4))]
    up = np.broadcast_to([0.0, 0.0, 1.0], q.shape[:-1] + (3,))
    for k in range(3):
        x1, x2, x3 = (hand.joint_points[..., k, j, :] for j in range(3))
        if SPREAD_SIGNS[k]:
            axis = np.array([SPREAD_SIGNS[k] * p.Aw, 0.0, p.Dw])
            along = unit((x1 - axis) * [1.0, 1.0, 0.0])
            frames.append(frame(np.broadcast_to(axis, along.shape), along, cross(up, along)))
        pad = (hand.fingertips[..., k, :] - x3) / p.D3     # the outer link's inner normal
        z = hand.axes.direction[..., k, 1, :]
        flip = np.where(np.sum(cross(z, unit(x3 - x2)) * pad, axis=-1) < 0, -1.0, 1.0)
        for origin, end in ((x1, x2), (x2, x3)):
            x = unit(end - origin)
            frames.append(frame(origin, x, flip[..., None] * cross(z, x)))
        frames.append(frame(x3, frames[-1][..., :3, 0], frames[-1][..., :3, 1]))
    return np.stack(frames, axis=-3)


def _placed(frames: np.ndarray, local: np.ndarray, frame: np.ndarray) -> np.ndarray:
    """Points (..., n, 3): each local point (n, 3) in its frame of frames (..., F, 4, 4),
    ``frame`` (n,) sorted (as :func:`_hand_surface_table` gives it); one matrix product
    per frame."""
    placed = np.empty(frames.shape[:-3] + local.shape)
    bounds = np.searchsorted(frame, np.arange(frames.shape[-3] + 1))
    for f, (first, end) in enumerate(zip(bounds[:-1], bounds[1:])):
        T = frames[..., f, :, :]
        placed[..., first:end, :] = (local[first:end] @ np.swapaxes(T[..., :3, :3], -1, -2)
                                     + T[..., None, :3, 3])
    return placed


def hand_surface_points(kinematics: BarrettKinematics,
                        q: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Points (..., n, 3) in H on the hand's collision geometry as the SDF builds it, for
    configurations q (..., 4): the palm plate and the palm body's cylinder, the knuckles
    of F1 and F2 (they stand 12 mm proud of the palm's surface), every face of each finger
    link's box (body and pad, 2.5-3 mm apart), and the rounded tips, so that a part
    reaching into an object shows, wherever on it it does; and (n,) the part each point is
    on: "palm", "knuckle", "inner link", "outer link" or "tip" (the parts meant to
    touch)."""
    local, frame, parts = _hand_surface_table(kinematics.params)
    return _placed(_hand_frames(kinematics, q), local, frame), parts


def penetration(distance: SurfaceDistance | None, kinematics: BarrettKinematics, M_OH: Motor,
                q: ArrayLike, support: tuple[np.ndarray, float] | None = None) -> float:
    """The deepest (m) any hand surface point of :func:`hand_surface_points` lies inside
    the object (by its signed ``distance``; None for an open surface, which has no
    inside) or below the support plane ``support = (up, height)`` (points p with
    p·up < height), or any point of the object's surface inside one of the hand's boxes
    (see :func:`deepest_part`); 0 if none."""
    return deepest_part(distance, kinematics, M_OH, q, support)[0]


@functools.lru_cache(maxsize=8)
def _hand_boxes(params: BarrettParams) -> list[tuple[int, np.ndarray, np.ndarray, str]]:
    """(frame of :func:`_hand_frames`, low corner, high corner, part) of each box of the
    hand's collision geometry: the palm plate, the knuckles and the link boxes."""
    from ..hand.sdf import finger_link_extents, knuckle_size

    _, frame, parts = _hand_surface_table(params)
    length, width, depth = params.palm_plate_size
    top = params.palm_top
    along, across, down = knuckle_size(params)
    extents = finger_link_extents(params)
    corners = {"palm": ((-length / 2, -width / 2, top - depth), (length / 2, width / 2, top)),
               "knuckle": ((0.0, -across / 2, -down), (along, across / 2, 0.0)),
               "inner link": tuple(zip(*extents["inner"])),
               "outer link": tuple(zip(*extents["outer"]))}
    return [(int(f), np.array(corners[part][0]), np.array(corners[part][1]), part)
            for part in corners for f in np.unique(frame[parts == part])]


def _object_in_boxes(distance: SurfaceDistance, kinematics: BarrettKinematics, M_OH: Motor,
                     q: ArrayLike) -> tuple[float, str]:
    """How deep the object's surface (its samples and its mesh's vertices: see
    :meth:`SurfaceDistance.near`) lies inside the boxes of :func:`_hand_boxes` at (M_OH, q),
    and in which part: the other side of the check, for the object's rims and corners that
    reach between the hand's own samples."""
    frames = to_matrix(M_OH) @ _hand_frames(kinematics, q)
    deepest, part = 0.0, ""
    for f, low, high, name in _hand_boxes(kinematics.params):
        T = frames[f]
        centre, half = (low + high) / 2, (high - low) / 2
        nearby = distance.near(T[:3, :3] @ centre + T[:3, 3], float(np.linalg.norm(half)))
        if not len(nearby):
            continue
        local = (nearby - T[:3, 3]) @ T[:3, :3]
        inside = float(-(np.abs(local - centre) - half).max(axis=-1).min())
        if inside > deepest:                          # > 0: inside the box, this deep
            deepest, part = inside, name
    return deepest, part


def deepest_part(distance: SurfaceDistance | None, kinematics: BarrettKinematics, M_OH: Motor,
                 q: ArrayLike, support: tuple[np.ndarray, float] | None = None
                 ) -> tuple[float, str]:
    """(depth, where) of :func:`penetration`: where the deepest point is, e.g. "a knuckle
    into the object", "a tip below the table" ("" when nothing is inside). Both sides are
    checked: the hand's surface points in the object, and the object's surface samples in
    the hand's boxes (an edge of the object can reach between the hand's points)."""
    points, parts = hand_surface_points(kinematics, q)
    points = transform_points(M_OH, points)
    depths = {}
    if support is not None:
        up, height = support
        depths["table"] = (height - points @ up, parts)
    if distance is not None:
        depths["object"] = (-distance(points)[0], parts)
        inside, part = _object_in_boxes(distance, kinematics, M_OH, q)
        if inside > 0:
            depths["object's edge"] = (np.array([inside]), np.array([part]))
    depth, where = 0.0, ""
    for other, (values, names) in depths.items():
        if len(values) and values.max() > depth:
            part = names[np.argmax(values)]
            into = "below the table" if other == "table" else "into the object"
            depth, where = float(values.max()), f"{_named(part)} {into}"
    return depth, where


@dataclass(frozen=True)
class _Fit:
    """How well a hand configuration takes a grasp's contacts."""

    residuals: np.ndarray          # (3,) rounded tip to contact, m
    depth: float                   # deepest hand point in the object or below its support
    where: str                     # which part, into what (see deepest_part)
    misalignment: np.ndarray       # (3,) pad normal to inward contact normal, rad
    off_plane: float               # largest |N·a_k|
    score: float                   # 0 when every limit is met


def _measure(kinematics: BarrettKinematics, M: Motor, q: np.ndarray, contacts: np.ndarray,
             normals: np.ndarray, distance: SurfaceDistance | None,
             support: tuple[np.ndarray, float] | None) -> _Fit:
    centres = contacts + kinematics.params.D3 * normals
    tips, pads = _fingertips_in_object(kinematics, M, q)
    residuals = np.linalg.norm(tips - centres, axis=-1)
    depth, where = deepest_part(distance, kinematics, M, q, support)
    misalignment = np.arccos(np.clip(np.sum(-pads * normals, axis=-1), -1, 1))
    axes = joint_axes(q, kinematics.params) @ to_matrix(M)[:3, :3].T
    off_plane = float(np.abs(np.sum(axes * normals, axis=-1)).max())
    score = (max(residuals.max() - RESIDUAL_LIMIT, 0) + max(depth - PENETRATION_LIMIT, 0)
             + 0.01 * max(misalignment.max() - PAD_ALIGNMENT_LIMIT, 0)
             + 0.01 * max(off_plane - PLANE_LIMIT, 0))
    return _Fit(residuals, depth, where, misalignment, off_plane, score)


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


def solve_target(obj: ParametricSurface, grasp: GraspCandidate,
                 hand: BarrettKinematics | None = None,
                 pregrasp_distance: float = PREGRASP_DISTANCE, up: ArrayLike = (0.0, 0.0, 1.0),
                 on_table: bool = True, distance: SurfaceDistance | None = None,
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
    distance : SurfaceDistance, optional
        The object's signed distance, for the refinement's clearance and the penetration
        check (``SurfaceDistance(obj)`` by default for a closed surface).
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
    if distance is None and obj.closed:
        distance = SurfaceDistance(obj)
    if grasp.palm is not None:
        return _palm_target(obj, kinematics, grasp, distance, support, pregrasp_distance, friction,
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
            fit = _measure(kinematics, M, q, contacts, normals, distance, support)
            candidate = (fit, order, M, q, closed_residuals, grasp)
            if best is None or fit.score < best[0].score:
                best = candidate
            # Try the other F1/F2 assignment only when a fingertip misses (a heuristic to
            # save time: when the tips reach, the other assignment was not seen to help).
            if fit.score == 0 or fit.residuals.max() <= RESIDUAL_LIMIT:
                break
        assert best is not None              # every side tries at least one start
        if best[0].score == 0:
            break
    assert best is not None                  # the first side is never skipped
    fit, order, M, q, closed_residuals, grasp = best
    grasp = replace(grasp, params=grasp.params[order], contacts=grasp.contacts[order],
                    normals=grasp.normals[order], forces=grasp.forces[order])
    reasons, moved = [], 0.0
    if fit.score > 0 or fit.depth > SLIDE_DEPTH:
        # The planner's contacts cannot be taken as they are, or only with the hand in
        # the object or its support: let them slide on the surface while the hand keeps
        # clear of both.
        M_slid, q_slid, params = refine_with_clearance(kinematics, obj, distance, grasp.params,
                                                       M, q, support)
        contacts, normals = obj.points(*params.T), obj.normals(*params.T)
        slid = _measure(kinematics, M_slid, q_slid, contacts, normals, distance, support)
        if slid.score < fit.score or (slid.score == 0 and slid.depth < fit.depth):
            from .styles import _balance, _candidate

            model = model or object_model(obj)
            held = _candidate(model, grasp.style, params, _balance(model, contacts, normals),
                              friction)
            if held.quality.force_closure:
                moved = float(np.linalg.norm(contacts - grasp.contacts, axis=-1).max())
                fit, M, q, grasp = slid, M_slid, q_slid, held
            elif slid.score == 0:
                far = np.linalg.norm(contacts - grasp.contacts, axis=-1).max()
                reasons.append(f"the contacts the hand reaches clear of the object (moved up "
                               f"to {1000 * far:.0f} mm) lose force closure")
    return _assembled(kinematics, grasp, fit, M, q, closed_residuals, pregrasp_distance, up,
                      reasons, moved)


def _assembled(kinematics: BarrettKinematics, grasp: GraspCandidate, fit: _Fit, M: Motor,
               q: np.ndarray, closed_residuals: np.ndarray, pregrasp_distance: float,
               up: np.ndarray, reasons: list[str], moved: float = 0.0) -> GraspTarget:
    """The GraspTarget of a hand configuration (M, q) measured as ``fit``: feasible when
    ``fit`` meets every limit and ``reasons`` is empty, with its pre-grasp and pre-shape."""
    residuals, depth, misalignment, off_plane = (fit.residuals, fit.depth, fit.misalignment,
                                                 fit.off_plane)
    reasons = list(reasons)
    if residuals.max() > RESIDUAL_LIMIT:
        reasons.append(f"a fingertip stays {1000 * residuals.max():.1f} mm from its contact "
                       f"(limit {1000 * RESIDUAL_LIMIT:.0f} mm): the hand cannot reach it")
    if depth > PENETRATION_LIMIT:
        reasons.append(f"{fit.where} reaches {1000 * depth:.1f} mm deep (limit "
                       f"{1000 * PENETRATION_LIMIT:.0f} mm)")
    if misalignment.max() > PAD_ALIGNMENT_LIMIT:
        reasons.append(f"a pad meets its contact at {np.degrees(misalignment.max()):.0f}° "
                       f"(limit {np.degrees(PAD_ALIGNMENT_LIMIT):.0f}°): the finger's back "
                       "would touch")
    if off_plane > PLANE_LIMIT:
        reasons.append(f"a contact normal leaves its finger's closing plane (|N·a| = "
                       f"{off_plane:.2f}, limit {PLANE_LIMIT})")
    back = approach_direction(M, grasp.normals, up)
    M_pregrasp = translator(pregrasp_distance * back) * M
    q_preshape = preshape(kinematics, M, q, grasp.contacts, grasp.normals)
    return GraspTarget(grasp, M, q, M_pregrasp, q_preshape, residuals, closed_residuals,
                       misalignment, depth, np.nan, not reasons, "; ".join(reasons), moved)


def _palm_target(obj, kinematics, grasp, distance, support, pregrasp_distance, friction,
                 model=None):
    """Style 2: the palm on the object, the fingers wrapped on it as the TorqueSwitch
    closes them (:mod:`drake_grasp.grasping.wrap`); the hand's x axis along the principal
    axis first, then across it."""
    from .wrap import MAX_STANDOFF, _HandOnObject, palm_pose, wrap_fingers, wrapped_grasp

    if distance is None:
        raise ValueError("a style-2 target needs a closed object (its inside)")
    model = model or object_model(obj)
    hand = _HandOnObject(kinematics, distance, support)
    axis = model.principal_axis
    first = None
    for x_axis in (axis, np.cross(axis, grasp.palm.normal)):
        placed = palm_pose(grasp.palm, x_axis, hand, spread=0.0)
        if placed is None:
            reason = (f"with the palm on the object, the open hand is not clear of it within "
                      f"{1000 * MAX_STANDOFF:.0f} mm")
        elif not placed[1]:
            reason = "with the palm over the object, the open fingers meet it before the palm"
        else:
            wrap = wrap_fingers(kinematics, placed[0], 0.0, hand, PRESHAPE_CLEARANCE,
                                pregrasp_distance)
            if not isinstance(wrap, str):
                landed = wrapped_grasp(model, wrap, grasp.palm, friction)
                target = _wrapped_target(kinematics, landed, wrap, distance, support,
                                         pregrasp_distance)
                if target.feasible:
                    return target
                first = first or target
                continue
            reason = wrap
        first = first or GraspTarget(
            grasp, translator(np.zeros(3)), np.zeros(4), translator(np.zeros(3)), np.zeros(4),
            np.full(3, np.inf), np.full(3, np.nan), np.full(3, np.nan), 0.0, np.nan, False,
            reason)
    return first


def _wrapped_target(kinematics, grasp, wrap, distance, support, pregrasp_distance):
    """The GraspTarget of a :class:`~drake_grasp.grasping.wrap.Wrap`, checked: every
    finger touches, no part deeper than PENETRATION_LIMIT, every pad facing its contact,
    force closure with all the contacts."""
    M, joints = wrap.M_OH, wrap.joints
    depth, where = deepest_part(distance, kinematics, M, joints, support)
    _, pads = _fingertips_in_object(kinematics, M, joints)
    misalignment = np.arccos(np.clip(np.sum(-pads * wrap.finger_normals, -1), -1, 1))
    T = to_matrix(M)
    palm_centre = T[:3, :3] @ [0.0, 0.0, kinematics.params.palm_top] + T[:3, 3]
    palm_gap = float(np.linalg.norm(palm_centre - grasp.palm.touch))
    reasons = []
    if wrap.finger_gaps.max() > RESIDUAL_LIMIT:
        reasons.append(f"a finger stays {1000 * wrap.finger_gaps.max():.1f} mm off the surface")
    if depth > PENETRATION_LIMIT:
        reasons.append(f"with the palm on the object, {where} reaches {1000 * depth:.1f} mm "
                       f"deep (limit {1000 * PENETRATION_LIMIT:.0f} mm)")
    if misalignment.max() > PAD_ALIGNMENT_LIMIT:
        reasons.append(f"a pad meets the object at {np.degrees(misalignment.max()):.0f}°")
    if not grasp.quality.force_closure:
        reasons.append("the palm's, the links' and the tips' contacts are not force closure")
    M_pregrasp = translator(pregrasp_distance * grasp.palm.normal) * M
    open_hand = np.array([wrap.joints[0], *kinematics.params.lower_limits[1:]])
    return GraspTarget(grasp, M, wrap.q, M_pregrasp, open_hand, wrap.finger_gaps,
                       np.full(3, np.nan), misalignment, depth, palm_gap, not reasons,
                       "; ".join(reasons), wrap=wrap)


__all__ = ["GraspTarget", "solve_target", "closed_form", "refine", "refine_with_clearance",
           "finger_reach", "penetration", "hand_surface_points", "preshape", "approach_direction",
           "RESIDUAL_LIMIT", "PENETRATION_LIMIT", "PREGRASP_DISTANCE", "PRESHAPE_CLEARANCE"]
