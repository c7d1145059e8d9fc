"""CGA direct and differential kinematics of the Barrett hand, section 5 (eqs. 21-40).

All three fingers are one batch axis of size 3 (F1, F2, F3). For finger k, with r_k
and j_k of the D-H table (params.SPREAD_SIGNS, params.DIRECTION_SIGNS), the finger
points along d_k = -j_k e2 at zero spread and the paper's extended pose (eqs. 21-26)
becomes, in the palm frame W:

    x1o = r_k Aw e1 + A1 d_k + Dw e3,   x2o = x1o + A2 d_k,   x3o = x2o + A3 d_k,
    L1o = the spread axis through (r_k Aw, 0, 0), directed along r_k e3,
    L2o, L3o = the joint axes through x1o, x2o, directed along a_k = d_k × e3.

The paper writes these for a finger with d = e2 at x = Aw (then a = e1, its eq. 25).
Positive angles turn right-handed about each directed axis: they close the fingers
towards +z, and F1 and F2 spread in mirrored senses. The fingertip point x4o is the
outer link's pad point, D3 from x3o across the link on its inner side (+e3 in the
extended pose): the Barrett D-H tip frame.
"""

from dataclasses import dataclass

import numpy as np

from ..cga import Line, Multivector, down, line, motor, sandwich, up
from ..cga import kernels
from .params import DIRECTION_SIGNS, OUTER_RATIO, SPREAD_SIGNS, BarrettParams, check_configuration

_FINGERS = 3
#: d(joint angle)/d(q) for the three joints (spread, inner, outer) of each finger, (3, 3, 4).
_COUPLING = np.zeros((_FINGERS, 3, 4))
for _k in range(_FINGERS):
    _COUPLING[_k, 0, 0] = abs(SPREAD_SIGNS[_k])
    _COUPLING[_k, 1, 1 + _k] = 1.0
    _COUPLING[_k, 2, 1 + _k] = OUTER_RATIO


@dataclass(frozen=True)
class HandKinematics:
    """The hand at one configuration (or a batch), in the palm frame W.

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

    def __init__(self, params=BarrettParams()):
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
        self._tip_quadratic = _tip_quadratic_form(self.home_axes, self.home_points[:, 3])

    def joint_angles(self, q):
        """The angles (..., 3, 3) of each finger's spread, inner and outer joints (rad).

        Spread for F1 and F2 (mirrored through the axes' directions), 0 for F3;
        outer = inner / 3 (the coupled TorqueSwitch state).
        """
        return np.einsum("kjq,...q->...kj", _COUPLING, check_configuration(q, self.params))

    def forward(self, q):
        """The hand at configuration q, eqs. (32-39), with dense CGA products.

        Parameters
        ----------
        q : (..., 4) array_like
            (spread, inner_1, inner_2, inner_3) in radians.

        Returns
        -------
        HandKinematics
        """
        angles = self.joint_angles(q)
        axes = self.home_axes.values                               # (finger, joint, 32)
        M1, M2, M3 = (motor(Line(axes[:, j]), angles[..., j]) for j in range(3))
        M12 = M1 * M2
        M123 = M12 * M3
        points = self.home_points.values
        moved = [sandwich(M1, Multivector(points[:, 0])),      # eq. (35)
                 sandwich(M12, Multivector(points[:, 1])),     # eq. (36)
                 sandwich(M123, Multivector(points[:, 2])),    # eq. (37)
                 sandwich(M123, Multivector(points[:, 3]))]    # the pad tip, as eq. (37)
        current_axes = np.stack(np.broadcast_arrays(
            axes[:, 0],                                        # L1' = L1
            sandwich(M1, Line(axes[:, 1])).values,             # eq. (39)
            sandwich(M12, Line(axes[:, 2])).values,            # eq. (38)
        ), axis=-2)
        positions = [down(X) for X in moved]
        return HandKinematics(fingertips=positions[3],
                              joint_points=np.stack(positions[:3], axis=-2),
                              axes=Line(current_axes))

    def fingertip_positions(self, q):
        """Fingertip (pad) points (..., 3, 3) in W at configurations q (..., 4).

        The same CGA chain as :meth:`forward` (eq. 37 applied to the pad point),
        evaluated fast: with M_j = c_j - s_j L_j (c, s the cosine and sine of half
        the joint angle), M1 M2 M3 X M̃3 M̃2 M̃1 is a quadratic form in the eight
        products w = c1 c2 c3, c1 c2 s3, ..., s1 s2 s3, whose coefficients
        P_m X P̃_n (P_m the matching products of -L_j) are computed once with the
        dense algebra.
        """
        half = 0.5 * self.joint_angles(q)
        w = _half_angle_products(np.cos(half), np.sin(half))
        quadratic = (w[..., :, None] * w[..., None, :]).reshape(w.shape[:-1] + (64,))
        homogeneous = np.einsum("...kn,knc->...kc", quadratic, self._tip_quadratic)
        return homogeneous[..., :3] / homogeneous[..., 3:]

    def fingertip_jacobian(self, q):
        """d(fingertip)/dq, (..., 3, 3, 4): finger, xyz, q entry; eq. (40).

        Each joint's column is the fingertip point contracted with that joint's
        current axis, X'⌋L_j' (the velocity of a point turning about L_j' at unit
        rate), and the couplings fold in: spread drives F1 and F2, inner_k drives
        finger k's inner joint at 1 and its outer joint at 1/3. The paper's
        coefficients -2/35, 1/125, 1/375 are these rates in degrees per BH8-262
        count, with its spread axis directed the other way.
        """
        hand = self.forward(q)
        tips = up(hand.fingertips)
        tip_values = np.broadcast_to(tips.values[..., None, :], hand.axes.values.shape)
        rates = kernels.bilinear(tip_values, hand.axes.values, kernels.S_LEFT_CONTRACTION)
        per_joint = rates[..., 1:4]                       # (..., finger, joint, xyz)
        return np.einsum("...kjx,kjq->...kxq", per_joint, _COUPLING)

    def fingertip_velocities(self, q, qdot):
        """Fingertip velocities (..., 3, 3) at q for joint rates qdot (..., 4), eq. (40)."""
        qdot = np.asarray(qdot, dtype=float)
        if not qdot.shape or qdot.shape[-1] != 4 or not np.isfinite(qdot).all():
            raise ValueError(f"qdot must be a finite array of shape (..., 4); got {qdot!r}")
        return np.einsum("...kxq,...q->...kx", self.fingertip_jacobian(q), qdot)


def _half_angle_products(c, s):
    """The eight products of (c_j or s_j) over j = 1, 2, 3, (..., 3, 8), index a·4 + b·2 + c."""
    pairs = np.stack([c, s], axis=-1)                 # (..., finger, joint, 2)
    first = pairs[..., 0, :, None, None]
    second = pairs[..., 1, None, :, None]
    third = pairs[..., 2, None, None, :]
    return (first * second * third).reshape(pairs.shape[:-2] + (8,))


def _tip_quadratic_form(axes, tips):
    """Coefficients (3, 64, 4): Euclidean part and weight of P_m X P̃_n per finger."""
    one = Multivector.scalar(np.ones(_FINGERS))
    factors = [[one, -axes[:, j]] for j in range(3)]  # M_j = c_j (1) + s_j (-L_j)
    products = []
    for a in range(2):
        for b in range(2):
            for c in range(2):
                products.append(factors[0][a] * factors[1][b] * factors[2][c])
    form = np.zeros((_FINGERS, 8, 8, 4))
    for m, Pm in enumerate(products):
        left = Pm * tips
        for n, Pn in enumerate(products):
            X = (left * ~Pn).values
            form[:, m, n, :3] = X[:, 1:4]
            form[:, m, n, 3] = X[:, 5] - X[:, 4]          # -X·e∞, the weight
    return form.reshape(_FINGERS, 64, 4)

