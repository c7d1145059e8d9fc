"""CGA direct and differential kinematics of the Barrett hand, section 5 (eqs. 21-40).

All three fingers are one batch axis of size 3 (F1, F2, F3). For finger k, with r_k
and j_k of the D-H table (params.SPREAD_SIGNS, params.DIRECTION_SIGNS), the finger
points along d_k = -j_k e2 at zero spread and the paper's extended pose (eqs. 21-26)
becomes, in the palm frame H:

    x1o = r_k Aw e1 + A1 d_k + Dw e3,   x2o = x1o + A2 d_k,   x3o = x2o + A3 d_k,
    L1o = the spread axis through (r_k Aw, 0, 0), directed along r_k e3,
    L2o, L3o = the joint axes through x1o, x2o, directed along a_k = d_k × e3.

The paper writes these for a finger with d = e2 at x = Aw (then a = e1, its eq. 25).
Positive angles turn right-handed about each directed axis: they close the fingers
towards +z, and F1 and F2 spread in mirrored senses. The fingertip point x4o is the
outer link's pad point, D3 from x3o across the link on its inner side (+e3 in the
extended pose): the Barrett D-H tip frame.

A configuration q is (spread, inner_1, inner_2, inner_3), each outer joint at a third of
its inner joint (the TorqueSwitch's coupling); every method also takes a decoupled one,
(spread, inner_1..3, outer_1..3) with each outer angle relative to its inner link, as
the fingers stand once the TorqueSwitch has broken away (``params.decoupled``).
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..cga import (Line, Motor, Multivector, coordinates, from_coordinates, line, motor,
                   sandwich, up)
from ..cga.points import point_weight
from ..cga import kernels
from .params import (DECOUPLED_JOINT_NAMES, DIRECTION_SIGNS, OUTER_RATIO, SPREAD_SIGNS,
                     BarrettParams, check_configuration)

_FINGERS = 3
if OUTER_RATIO != 1.0 / 3.0:
    raise ImportError(f"BarrettKinematics.fingertip_positions uses the triple-angle formulas "
                      f"of the 1/3 coupling; OUTER_RATIO is {OUTER_RATIO}")
#: d(joint angle)/d(q) for the three joints (spread, inner, outer) of each finger of a
#: decoupled configuration (spread, inner_1..3, outer_1..3), (3, 3, 7), and of a coupled
#: one (spread, inner_1..3), (3, 3, 4): the first times d(decoupled q)/d(q).
_DECOUPLED = np.zeros((_FINGERS, 3, len(DECOUPLED_JOINT_NAMES)))
for _k in range(_FINGERS):
    _DECOUPLED[_k, 0, 0] = abs(SPREAD_SIGNS[_k])
    _DECOUPLED[_k, 1, 1 + _k] = 1.0
    _DECOUPLED[_k, 2, 4 + _k] = 1.0
_COUPLING = _DECOUPLED @ np.vstack([np.eye(4), np.hstack([np.zeros((3, 1)),
                                                          OUTER_RATIO * np.eye(3)])])


def _joint_map(q: np.ndarray) -> np.ndarray:
    """d(joint angle)/d(q) of a checked configuration: _COUPLING or _DECOUPLED."""
    return _DECOUPLED if q.shape[-1] == len(DECOUPLED_JOINT_NAMES) else _COUPLING


@dataclass(frozen=True)
class HandKinematics:
    """The hand at one configuration (or a batch), in the palm frame H.

    Attributes
    ----------
    fingertips : (..., 3, 3) array
        Fingertip (pad) points, per finger (F1, F2, F3) and xyz.
    joint_points : (..., 3, 3, 3) array
        Per finger: the knuckle point x1' (on the inner joint axis), the outer joint
        point x2', and the end of the outer link's axis x3' (eqs. 35-37).
    axes : Line, shape (..., 3, 3)
        Per finger the current spread, inner and outer axes L1', L2', L3' (eqs. 38-39).
        F3 has no spread joint; its L1' is the fixed line it would turn about.
    """

    fingertips: np.ndarray
    joint_points: np.ndarray
    axes: Line


class BarrettKinematics:
    """CGA forward and differential kinematics of the Barrett hand (eqs. 21-40).

    Parameters
    ----------
    params : BarrettParams

    Examples
    --------
    >>> kinematics = BarrettKinematics()
    >>> kinematics.fingertip_positions([0.0, 0.0, 0.0, 0.0]).shape
    (3, 3)
    """

    def __init__(self, params: BarrettParams = BarrettParams()) -> None:
        self.params = params
        p = params
        r = np.array(SPREAD_SIGNS, dtype=float)
        d = -np.array(DIRECTION_SIGNS, dtype=float)[:, None] * np.array([0.0, 1.0, 0.0])
        base = np.stack([r * p.Aw, np.zeros(3), np.full(3, p.Dw)], axis=-1)
        up_z = np.array([0.0, 0.0, 1.0])
        # Extended pose, eqs. (21-26), one row per finger.
        x1o = base + p.A1 * d
        x2o = x1o + p.A2 * d
        x3o = x2o + p.A3 * d
        x4o = x3o + p.D3 * up_z
        spread_direction = np.where(r[:, None] == 0, 1.0, r[:, None]) * up_z
        L1o = line(base * [1, 1, 0], spread_direction)
        joint_direction = np.cross(d, up_z)
        L2o = line(x1o, joint_direction)
        L3o = line(x2o, joint_direction)
        # Home pose, eqs. (27-31).
        M2o = motor(L2o, p.Phi2)
        M3o = motor(L3o, p.Phi3)
        home = M2o * M3o
        #: Home-pose points (3, 4) per finger: x1, x2, x3 and the pad tip x4, as Points.
        self.home_points = Multivector(np.stack([
            up(x1o).values, sandwich(M2o, up(x2o)).values, sandwich(home, up(x3o)).values,
            sandwich(home, up(x4o)).values], axis=1))
        #: Home-pose axes L1, L2, L3 (eq. 31), Line of shape (3, 3).
        self.home_axes = Line(np.stack([L1o.values, L2o.values,
                                        sandwich(M2o, L3o).values], axis=1))
        self._tip_form = _tip_quadratic_form(self.home_axes, self.home_points[:, 3])
        self._end_form = _tip_quadratic_form(self.home_axes, self.home_points[:, 2])
        motor(self.home_axes, 0.0)  # checks that every axis is a unit line
        self._axis_coordinates = coordinates(self.home_axes)      # (finger, joint, 8)

    def _joint_motors(self, angles: np.ndarray) -> np.ndarray:
        """Motors (..., 3, 3, 32) of the joints at ``angles`` (..., 3, 3), eqs. (32-34):
        M = cos(θ/2) - sin(θ/2) L on the home axes (as :func:`motor`, whose line
        checks ran once in the constructor)."""
        half = 0.5 * angles
        m = -np.sin(half)[..., None] * self._axis_coordinates
        m[..., 0] += np.cos(half)
        return from_coordinates(m).values

    def joint_angles(self, q: ArrayLike) -> np.ndarray:
        """The angles (..., 3, 3) of each finger's spread, inner and outer joints (rad).

        Spread for F1 and F2 (mirrored through the axes' directions), 0 for F3;
        outer = inner / 3 for a configuration (..., 4), the given outer angles for a
        decoupled one (..., 7).
        """
        q = check_configuration(q, self.params)
        return np.einsum("kjq,...q->...kj", _joint_map(q), q)

    def forward(self, q: ArrayLike) -> HandKinematics:
        """The hand at configuration q, eqs. (32-39), with dense CGA products.

        Parameters
        ----------
        q : (..., 4) or (..., 7) array_like
            (spread, inner_1, inner_2, inner_3) in radians, or a decoupled configuration.

        Returns
        -------
        HandKinematics
        """
        angles = self.joint_angles(q)
        axes = self.home_axes.values                               # (finger, joint, 32)
        joints = self._joint_motors(angles)
        M1, M2, M3 = (Motor(joints[..., j, :]) for j in range(3))
        M12 = M1 * M2
        M123 = M12 * M3
        # Eqs. (35-37), and the pad tip moved like x3: one motor per home point.
        point_motors = Motor(np.stack([M1.values, M12.values, M123.values, M123.values],
                                      axis=-2))
        moved = sandwich(point_motors, self.home_points)
        # Motors keep points null and of weight 1: x = X's Euclidean part / its weight.
        positions = moved.values[..., 1:4] / point_weight(moved)[..., None]
        # Eqs. (38-39): L2' = M1 L2 M̃1, L3' = M1 M2 L3 M̃2 M̃1; L1' = L1.
        moved_axes = sandwich(Motor(np.stack([M1.values, M12.values], axis=-2)),
                              Line(axes[:, 1:]))
        current_axes = np.concatenate([np.broadcast_to(axes[:, :1], moved_axes.values.shape[
            :-2] + (1, 32)), moved_axes.values], axis=-2)
        return HandKinematics(fingertips=positions[..., 3, :],
                              joint_points=positions[..., :3, :],
                              axes=Line(current_axes))

    def fingertip_positions(self, q: ArrayLike) -> np.ndarray:
        """Fingertip (pad) points (..., 3, 3) in H at configurations q (..., 4) or decoupled
        ones (..., 7).

        The same CGA chain as :meth:`forward` (eq. 37 applied to the pad point),
        evaluated fast: with M_j = c_j - s_j L_j (c, s the cosine and sine of half
        the joint angle), M1 M2 M3 X M̃3 M̃2 M̃1 is a quadratic form in the eight
        products w = (c1 or s1)(c2 or s2)(c3 or s3), whose coefficients P_m X P̃_n
        (P_m the matching products of -L_j) are computed once with the dense algebra.
        """
        return self._quadratic_points(q, self._tip_form)

    def fingertip_frames(self, q: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Fingertip points and the pads' outward unit normals, each (..., 3, 3).

        The normal is (x4' - x3') / D3: the pad point's offset across the outer link
        (the z axis of the SDF's ``finger_k_tip`` frame). Both points come from the
        fast quadratic forms of :meth:`fingertip_positions`.
        """
        if not self.params.D3 > 0:
            raise ValueError("fingertip_frames() needs D3 > 0 (the pad's offset)")
        tips = self._quadratic_points(q, self._tip_form)
        ends = self._quadratic_points(q, self._end_form)
        return tips, (tips - ends) / self.params.D3

    def tip_centres(self, q: ArrayLike) -> np.ndarray:
        """x3' (..., 3, 3): the end of each outer link's axis, the centre of its rounded
        tip (the paper's x3, eq. 37), by the fast quadratic form."""
        return self._quadratic_points(q, self._end_form)

    def _quadratic_points(self, q: ArrayLike, form: np.ndarray) -> np.ndarray:
        q = check_configuration(q, self.params)
        flat = q.reshape(-1, q.shape[-1]).T                          # (4 or 7, n)
        n = flat.shape[1]
        c0, s0 = np.cos(0.5 * flat[0]), np.sin(0.5 * flat[0])         # spread
        if len(flat) == len(DECOUPLED_JOINT_NAMES):
            c2, s2 = np.cos(0.5 * flat[1:4]), np.sin(0.5 * flat[1:4])
            c3, s3 = np.cos(0.5 * flat[4:]), np.sin(0.5 * flat[4:])
        else:
            c3, s3 = np.cos((0.5 * OUTER_RATIO) * flat[1:]), np.sin((0.5 * OUTER_RATIO) * flat[1:])
            # The inner half-angle is three outer ones (OUTER_RATIO = 1/3, checked at import).
            c2, s2 = c3 * (4 * c3 * c3 - 3), s3 * (3 - 4 * s3 * s3)
        c1, s1 = np.empty((3, n)), np.empty((3, n))
        spreads = _COUPLING[:, 0, 0][:, None] == 1                   # F3 does not spread
        c1[:] = np.where(spreads, c0, 1.0)
        s1[:] = np.where(spreads, s0, 0.0)
        w = np.empty((3, 8, n))
        for i, first in enumerate((c1 * c2, c1 * s2, s1 * c2, s1 * s2)):
            np.multiply(first, c3, out=w[:, 2 * i])
            np.multiply(first, s3, out=w[:, 2 * i + 1])
        partial = np.matmul(form, w).reshape(3, 8, 4, n)             # Σ_m G[4p+c, m] w_m
        homogeneous = np.einsum("kpcn,kpn->nkc", partial, w)         # Σ_p ... w_p
        points = homogeneous[..., :3] / homogeneous[..., 3:]
        return points.reshape(q.shape[:-1] + (3, 3))

    def fingertip_jacobian(self, q: ArrayLike) -> np.ndarray:
        """d(fingertip)/dq, (..., 3, 3, 4): finger, xyz, q entry; eq. (40). For a decoupled
        configuration (..., 7), (..., 3, 3, 7).

        Each joint's column is the fingertip point contracted with that joint's
        current axis, X'⌋L_j' (the velocity of a point turning about L_j' at unit
        rate), and the couplings fold in: spread drives F1 and F2, inner_k drives
        finger k's inner joint at 1 and its outer joint at 1/3 (or each joint its own
        column, decoupled). The paper's
        coefficients -2/35, 1/125, 1/375 are these rates in degrees per BH8-262
        count, with its spread axis directed the other way.
        """
        hand = self.forward(q)                            # checks q
        q = np.asarray(q, dtype=float)
        tips = up(hand.fingertips)
        tip_values = np.broadcast_to(tips.values[..., None, :], hand.axes.values.shape)
        rates = kernels.bilinear(tip_values, hand.axes.values, kernels.S_LEFT_CONTRACTION)
        per_joint = rates[..., 1:4]                       # (..., finger, joint, xyz)
        return np.einsum("...kjx,kjq->...kxq", per_joint, _joint_map(q))

    def fingertip_velocities(self, q: ArrayLike, qdot: ArrayLike) -> np.ndarray:
        """Fingertip velocities (..., 3, 3) at q for joint rates qdot (..., 4), or
        (..., 7) at a decoupled q, eq. (40)."""
        n = np.shape(q)[-1] if np.ndim(q) else 4          # q itself is checked below
        qdot = np.asarray(qdot, dtype=float)
        if not qdot.shape or qdot.shape[-1] != n or not np.isfinite(qdot).all():
            raise ValueError(f"qdot must be a finite array of shape (..., {n}), as q; got "
                             f"{qdot!r}")
        return np.einsum("...kxq,...q->...kx", self.fingertip_jacobian(q), qdot)


def _tip_quadratic_form(axes: Line, tips: Multivector) -> np.ndarray:
    """Per finger, G (32, 8) with G[4p + c, m] the c-th of (x, y, z, weight) of
    P_m X P̃_p, where P_m, m = 4a + 2b + d, is the product of the a-th, b-th and d-th
    of (1, -L_j) for j = 1, 2, 3 (M_j = c_j 1 + s_j (-L_j))."""
    one = Multivector.scalar(np.ones(_FINGERS))
    factors = [[one, -axes[:, j]] for j in range(3)]
    products = [factors[0][a] * factors[1][b] * factors[2][d]
                for a in range(2) for b in range(2) for d in range(2)]
    form = np.zeros((_FINGERS, 8, 4, 8))
    for m, Pm in enumerate(products):
        left = Pm * tips
        for p, Pp in enumerate(products):
            X = (left * ~Pp).values
            form[:, p, :3, m] = X[:, 1:4]
            form[:, p, 3, m] = X[:, 5] - X[:, 4]          # -X·e∞, the weight
    return form.reshape(_FINGERS, 32, 8)
