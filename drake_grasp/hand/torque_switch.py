"""The BH8's TorqueSwitch: how one motor per finger drives its inner and outer joints.

Each finger's command c is its motor angle over INNER_REDUCTION (radians of the inner
joint while the clutch holds). Coupled, the inner joint is driven to c and the outer
joint, relative to its inner link, to OUTER_RATIO c (the 125:1 and 375:1 reductions of
barrett-hand.md). When the object loads the inner joint with the breakaway torque, the
clutch slips: the inner link stands where it is, pressed with that torque, and the outer
joint alone keeps closing at BREAKAWAY_RATIO of the command (the 93.75:1 reduction, four
times its coupled rate). With c_b the command at the breakaway, the drive is then

    inner → c_b,   outer → OUTER_RATIO c_b + BREAKAWAY_RATIO (c − c_b),

continuous with the coupled drive at c = c_b. The clutch re-engages when the command
opens back below c_b. This is GraspIt!'s kinematic breakaway (field-anchors.md), with the
inner link held at the command of its breakaway, so that it keeps its torque on the
object as the real, non-backdrivable worm drive does.

No pydrake here: :class:`drake_grasp.systems.TorqueSwitch` holds the state in a diagram.
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .params import BREAKAWAY_RATIO, OUTER_RATIO

_FINGERS = 3


@dataclass(frozen=True)
class FingerDrive:
    """The desired inner and outer angles (3,) and rates (3,) of the three fingers."""

    inner: np.ndarray
    inner_rate: np.ndarray
    outer: np.ndarray
    outer_rate: np.ndarray


def _fingers(name: str, value: ArrayLike) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.shape != (_FINGERS,):
        raise ValueError(f"{name} must have shape (3,), one entry per finger; got "
                         f"{array.shape}")
    return array


def finger_drive(command: ArrayLike, rate: ArrayLike, broken: ArrayLike,
                 command_at_break: ArrayLike) -> FingerDrive:
    """The joints' desired angles and rates for the fingers' commands (3,) and command
    rates (3,), given which fingers' clutches have broken away (3,) and at what command
    (3,; ignored where not broken)."""
    command, rate = _fingers("command", command), _fingers("rate", rate)
    at_break = _fingers("command_at_break", command_at_break)
    slipping = _fingers("broken", broken).astype(bool) & (command > at_break)
    return FingerDrive(
        inner=np.where(slipping, at_break, command),
        inner_rate=np.where(slipping, 0.0, rate),
        outer=np.where(slipping, OUTER_RATIO * at_break + BREAKAWAY_RATIO * (command - at_break),
                       OUTER_RATIO * command),
        outer_rate=np.where(slipping, BREAKAWAY_RATIO, OUTER_RATIO) * rate)


def command_for(joints: ArrayLike) -> np.ndarray:
    """The motor command (..., 4) that leaves the fingers at the decoupled configuration
    ``joints`` (..., 7) closing from open: c = inner + (outer − OUTER_RATIO inner) /
    BREAKAWAY_RATIO, where a finger broke away at its inner angle (c = inner where
    outer = inner / 3, the clutch holding).

    Examples
    --------
    >>> command_for([0.0, 0.6, 0.6, 0.9, 0.2, 0.6, 0.3]).round(3).tolist()
    [0.0, 0.6, 0.9, 0.9]
    """
    joints = np.asarray(joints, dtype=float)
    if not joints.shape or joints.shape[-1] != 7:
        raise ValueError(f"joints must have shape (..., 7) (spread, inner_1..3, outer_1..3); "
                         f"got {joints.shape}")
    inner, outer = joints[..., 1:4], joints[..., 4:7]
    return np.concatenate([joints[..., :1], inner + (outer - OUTER_RATIO * inner)
                           / BREAKAWAY_RATIO], axis=-1)


def switch_update(broken: ArrayLike, command_at_break: ArrayLike, command: ArrayLike,
                  inner_load: ArrayLike, breakaway_torque: float
                  ) -> tuple[np.ndarray, np.ndarray]:
    """The clutches' next state (broken (3,) bool, command at the breakaway (3,)).

    A holding clutch breaks away where the contacts' torque on the inner joint (3,; N m,
    against closing positive) reaches ``breakaway_torque``, latching the command; a
    broken one re-engages where the command has opened back below the latched one.
    """
    broken = _fingers("broken", broken).astype(bool)
    at_break = _fingers("command_at_break", command_at_break)
    command, torque = _fingers("command", command), _fingers("inner_load", inner_load)
    breaking = ~broken & (torque >= breakaway_torque)
    engaging = broken & (command < at_break)
    return (broken | breaking) & ~engaging, np.where(breaking, command, at_break)


__all__ = ["FingerDrive", "command_for", "finger_drive", "switch_update"]
