"""The Barrett BH8 hand: parameters, encoder units, CGA kinematics, and the Drake model.

Section 5 of the paper (eqs. 21-40). The math modules never import pydrake; the Drake
functions (``add_barrett_hand``, ``set_hand_positions``, ``get_hand_positions``,
``hand_desired_state``) live in :mod:`drake_grasp.hand.model` and load pydrake only
when first used.
"""

from typing import TYPE_CHECKING, Any

from .encoders import COUNTS_PER_RADIAN, from_counts, to_counts
from .kinematics import BarrettKinematics, HandKinematics
from .params import (
    DECOUPLED_JOINT_NAMES,
    JOINT_NAMES,
    OUTER_RATIO,
    RANGE_TOLERANCE,
    BarrettParams,
    check_configuration,
    decoupled,
)

if TYPE_CHECKING:
    from .model import (add_barrett_hand, get_hand_positions, hand_desired_state, hand_frames,
                        set_hand_positions)

_MODEL_NAMES = ("add_barrett_hand", "set_hand_positions", "get_hand_positions",
                "hand_desired_state", "hand_frames")


def __getattr__(name: str) -> Any:
    if name in _MODEL_NAMES:
        from . import model

        return getattr(model, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["BarrettParams", "BarrettKinematics", "HandKinematics", "JOINT_NAMES",
           "DECOUPLED_JOINT_NAMES", "OUTER_RATIO", "RANGE_TOLERANCE", "check_configuration",
           "decoupled", "to_counts",
           "from_counts", "COUNTS_PER_RADIAN", *_MODEL_NAMES]
