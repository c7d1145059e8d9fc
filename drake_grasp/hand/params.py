"""The Barrett BH8 hand's parameters, its configuration vector, and range checks.

Numbers from ../shared/reference/barrett-hand.md, in SI units. Every model of the hand
(the CGA kinematics, the SDF, later the grasp solver) reads its geometry from one
:class:`BarrettParams`, so changing a field changes all of them consistently.
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

#: Names of the four entries of a hand configuration q, in order.
JOINT_NAMES = ("spread", "inner_1", "inner_2", "inner_3")
#: Names of the seven entries of a decoupled configuration (the TorqueSwitch broken away):
#: the coupled four, then each finger's outer joint, relative to its inner link.
DECOUPLED_JOINT_NAMES = JOINT_NAMES + ("outer_1", "outer_2", "outer_3")
#: Reductions from each finger's motor (barrett-hand.md): to the inner joint, to the outer
#: joint relative to its inner link while the TorqueSwitch holds, and to the outer joint
#: once it has broken away (the inner link then stands still).
INNER_REDUCTION, OUTER_REDUCTION, BREAKAWAY_REDUCTION = 125.0, 375.0, 93.75
#: The outer joint of each finger turns at this ratio of its inner joint (coupled state).
OUTER_RATIO = INNER_REDUCTION / OUTER_REDUCTION
#: The outer joint turns at this ratio of the finger's command (its motor angle over
#: INNER_REDUCTION) once the TorqueSwitch has broken away: four times OUTER_RATIO.
BREAKAWAY_RATIO = INNER_REDUCTION / BREAKAWAY_REDUCTION
#: Per finger (F1, F2, F3): r of the Barrett D-H table (side of the spread axis, and the
#: sense of the spread rotation; F3 does not spread).
SPREAD_SIGNS = (-1, 1, 0)
#: Per finger: j of the Barrett D-H table; the finger points along -j e2 at zero spread.
DIRECTION_SIGNS = (1, 1, -1)


@dataclass(frozen=True)
class BarrettParams:
    """Geometry, joint ranges and link sizes of a Barrett BH8 hand (SI units).

    Kinematics (Barrett D-H, barrett-hand.md): ``Aw`` spread-axis offset, ``A1``
    spread axis to knuckle axis, ``A2`` inner link, ``A3`` outer link to the tip,
    ``D3`` tip offset across the outer link (towards the finger's inner side), ``Dw``
    height of the knuckle plane above the palm frame H, ``Phi2`` and ``Phi3`` the
    fixed offsets of joints 2 and 3 (the home pose, eqs. 27-28).

    Ranges (radians) bound the configuration q = (spread, inner_1, inner_2, inner_3), and
    ``outer_range`` each outer joint of a decoupled configuration (spread, inner_1..3,
    outer_1..3); it must hold the coupled range ``inner_range`` / 3 (the BH8's distal joint
    reaches about 48° while coupled; the 90° it may reach once broken away is this model's
    choice, docs/conventions.md).

    ``breakaway_torque`` (N m) is the inner joint's torque at which the TorqueSwitch
    breaks away: the inner link then stands where it is and the outer link alone closes,
    at BREAKAWAY_RATIO of the command (:mod:`drake_grasp.hand.torque_switch`).

    Link sizes shape the SDF's collision and visual geometry: ``palm_radius`` of the
    palm cylinder, ``palm_depth`` of the palm surface below the knuckle plane,
    ``finger_width`` across the links, ``pad_thickness`` of the rubber pads, whose
    surface on the outer link passes through the fingertip point.

    Examples
    --------
    >>> BarrettParams().A2
    0.07
    >>> BarrettParams(A3=0.055).A3
    0.055
    """

    Aw: float = 0.025
    A1: float = 0.050
    A2: float = 0.070
    A3: float = 0.050
    D3: float = 0.0095
    Dw: float = 0.084
    Phi2: float = float(np.radians(2.46))
    Phi3: float = float(np.radians(50.0))
    spread_range: tuple = (0.0, float(np.pi))
    inner_range: tuple = (0.0, float(np.radians(140.0)))
    outer_range: tuple = (0.0, float(np.pi / 2))
    breakaway_torque: float = 0.5
    palm_radius: float = 0.045
    palm_depth: float = 0.012
    finger_width: float = 0.023
    pad_thickness: float = 0.003

    def __post_init__(self) -> None:
        for name in ("Aw", "A1", "A2", "A3", "D3", "Dw", "Phi2", "Phi3", "palm_radius",
                     "palm_depth", "finger_width", "pad_thickness", "breakaway_torque"):
            value = getattr(self, name)
            if not np.isfinite(value) or (value <= 0 and name not in ("Aw", "Phi2", "Phi3")) \
                    or value < 0:
                raise ValueError(f"BarrettParams.{name} must be finite and > 0 (Aw, Phi2, "
                                 f"Phi3 may be 0); got {value!r}")
        if not self.pad_thickness < self.D3:
            raise ValueError(f"BarrettParams.pad_thickness must lie in (0, D3 = {self.D3}); "
                             f"got {self.pad_thickness}")
        if not self.Dw > 2 * self.palm_depth:
            raise ValueError(f"BarrettParams.Dw = {self.Dw} must exceed twice palm_depth "
                             f"({2 * self.palm_depth}): the palm plate lies below the knuckles")
        for name in ("spread_range", "inner_range", "outer_range"):
            value = getattr(self, name)
            try:
                low, high = (float(v) for v in value)
            except (TypeError, ValueError):
                raise ValueError(f"BarrettParams.{name} must be (low, high); got {value!r}") \
                    from None
            if not (np.isfinite(low) and np.isfinite(high) and 0 <= low < high <= np.pi):
                raise ValueError(f"BarrettParams.{name} must satisfy 0 <= low < high <= π "
                                 f"(radians); got {(low, high)}")
            object.__setattr__(self, name, (low, high))
        coupled = tuple(OUTER_RATIO * v for v in self.inner_range)
        low, high = self.outer_range
        if not (low <= coupled[0] + 1e-12 and high >= coupled[1] - 1e-12):
            raise ValueError(f"BarrettParams.outer_range {self.outer_range} must hold "
                             f"inner_range / 3 = ({coupled[0]:g}, {coupled[1]:g}): the coupled "
                             f"fingers reach it")

    @property
    def palm_plate_size(self) -> tuple[float, float, float]:
        """The palm plate's box (m): its length along x, width along y (76 x 46 mm with
        the default palm) and ``palm_depth``; its top is the palm surface, at
        ``Dw - palm_depth`` above H."""
        return (1.69 * self.palm_radius, 1.02 * self.palm_radius, self.palm_depth)

    @property
    def palm_top(self) -> float:
        """Height (m) of the palm surface (the plate's top) above the palm frame H."""
        return self.Dw - self.palm_depth

    @property
    def lower_limits(self) -> np.ndarray:
        """Lower bounds of q, (4,)."""
        return np.array([self.spread_range[0]] + [self.inner_range[0]] * 3)

    @property
    def upper_limits(self) -> np.ndarray:
        """Upper bounds of q, (4,)."""
        return np.array([self.spread_range[1]] + [self.inner_range[1]] * 3)

    @property
    def decoupled_lower_limits(self) -> np.ndarray:
        """Lower bounds of a decoupled configuration, (7,)."""
        return np.append(self.lower_limits, [self.outer_range[0]] * 3)

    @property
    def decoupled_upper_limits(self) -> np.ndarray:
        """Upper bounds of a decoupled configuration, (7,)."""
        return np.append(self.upper_limits, [self.outer_range[1]] * 3)


#: Tolerance (radians) by which a configuration may leave its range before it is
#: rejected: simulated joints overshoot their limits by small amounts.
RANGE_TOLERANCE = 1e-3


def check_configuration(q: ArrayLike, params: BarrettParams = BarrettParams(),
                        tolerance: float = RANGE_TOLERANCE) -> np.ndarray:
    """``q`` as a float array (..., 4), or a decoupled one (..., 7), checked to be finite
    and within params' ranges.

    Raises
    ------
    ValueError
        For a wrong shape, NaN or infinity, or an entry more than ``tolerance``
        outside its range; the message names the joint, the value and the range
        (and reminds that angles are radians).
    """
    q = np.asarray(q, dtype=float)
    if q.shape and q.shape[-1] == len(DECOUPLED_JOINT_NAMES):
        return check_within(q, params.decoupled_lower_limits, params.decoupled_upper_limits,
                            tolerance)
    return check_within(q, params.lower_limits, params.upper_limits, tolerance)


def decoupled(q: ArrayLike) -> np.ndarray:
    """The decoupled configuration (..., 7) of a coupled one (..., 4): each outer joint at
    OUTER_RATIO of its inner joint, where the TorqueSwitch holds."""
    q = np.asarray(q, dtype=float)
    if not q.shape or q.shape[-1] != len(JOINT_NAMES):
        raise ValueError(f"q must have shape (..., 4) for {JOINT_NAMES}; got {q.shape}")
    return np.concatenate([q, OUTER_RATIO * q[..., 1:]], axis=-1)


def check_within(q: ArrayLike, low: np.ndarray, high: np.ndarray,
                 tolerance: float = RANGE_TOLERANCE) -> np.ndarray:
    """``q`` (..., n) checked against explicit limits ``low``, ``high`` (n,): n = 4 for a
    configuration, 7 for a decoupled one; see :func:`check_configuration`."""
    q = np.asarray(q, dtype=float)
    n = len(low)
    names = JOINT_NAMES if n == len(JOINT_NAMES) else DECOUPLED_JOINT_NAMES
    if not q.shape or q.shape[-1] != n:
        decoupled_given = bool(q.shape) and q.shape[-1] == len(DECOUPLED_JOINT_NAMES)
        other = "" if n != len(JOINT_NAMES) or decoupled_given else (
            f", or (..., 7) for {DECOUPLED_JOINT_NAMES} where the joints are decoupled")
        raise ValueError(f"q must have shape (..., {n}) for {names}{other}; got {q.shape}")
    if not np.isfinite(q).all():
        index = tuple(int(i[0]) for i in np.nonzero(~np.isfinite(q)))
        raise ValueError(f"q has a non-finite entry {q[index]} ({names[index[-1]]}) "
                         f"at index {index}")
    outside = (q < low - tolerance) | (q > high + tolerance)
    if outside.any():
        index = tuple(int(i[0]) for i in np.nonzero(outside))
        joint = index[-1]
        raise ValueError(
            f"q[{', '.join(map(str, index))}] = {q[index]:g} rad ({names[joint]}) is "
            f"outside its range [{low[joint]:g}, {high[joint]:g}] rad; angles are in radians")
    return q
