"""Which grasp target the loop takes (sec. 9: "the style of grasping is automatically
chosen"), and the hand pose error ε that eq. 59 blends with.

Every target of the object's catalogue also stands for its copies under the symmetries
that keep the object standing as its grasps were planned (a cylinder turned over, a box
turned a quarter; for a solid of revolution the copies spun about its axis let the hand
take the grasp from the side it is on). The chooser takes the target, over all copies,
whose hand pose is nearest the hand's (smallest ε), among the palm's (style 2) when the
catalogue has one and ``palm_first`` is set; it keeps its choice until another is
nearer by more than ``hysteresis``, unless the object has moved or turned substantially
since (fig. 17), when it chooses afresh.
"""

from dataclasses import dataclass

import numpy as np

from ..cga import to_matrix
from ..fields import ConfigError, check, number, numbers
from ..grasping import TargetCatalog

#: The world's up: the object stands on a table whose normal it is.
UP = np.array([0.0, 0.0, 1.0])


@dataclass
class LookupConfig:
    """The target lookup's choice (GraspTargetLookup) and the scales of ε."""

    #: The styles (sec. 7) the lookup may choose: the catalogue is built with their
    #: searches, and the chooser keeps the targets whose contacts show one of them
    #: (``GraspTarget.style``: a parallel pinch is style 3).
    styles: list[int] = numbers([1, 2, 3], low=1, high=3, integer=True)
    #: Take only the style-2 targets (the palm on the object, sec. 7.2) when the styles
    #: allow them and the catalogue has one; the nearest of the others only when it has
    #: none. Under the hold test the palm's support keeps a tall object from turning out
    #: of the fingertips (docs/results.md, "The robust sweep, the palm first").
    palm_first: bool = True
    #: A new target is taken only when it is nearer than the chosen one by more than
    #: this (in ε).
    hysteresis: float = number(0.25, low=0.0)
    #: The object moved more than about this (m) or turned more than about this (rad)
    #: since the last choice (their pose error with these as scales exceeds 1): choose
    #: afresh.
    replan_distance: float = number(0.02, low=0.0, low_open=True, unit="m")
    replan_angle: float = number(float(np.radians(10.0)), low=0.0, low_open=True, unit="rad")
    #: The continuous part of a solid of revolution's (or a sphere's) symmetry is
    #: sampled every 360/spins degrees.
    spins: int = number(36, low=1, high=3600, integer=True)
    #: ε² = (Δp / position_scale)² + (Δθ / angle_scale)² (docs/conventions.md).
    position_scale: float = number(0.05, low=1e-3, high=10.0, unit="m")
    angle_scale: float = number(0.5, low=1e-3, high=10.0, unit="rad")

    def check_more(self, path: str) -> None:
        if not self.styles or len(set(self.styles)) != len(self.styles):
            raise ConfigError(f"{path}.styles must list distinct styles from 1, 2, 3; got "
                              f"{self.styles!r}")


def hand_pose_error(T_a: np.ndarray, T_b: np.ndarray, position_scale: float = 0.05,
                    angle_scale: float = 0.5) -> np.ndarray:
    """ε of eq. 59 between homogeneous transforms (..., 4, 4):
    sqrt((|Δp| / s_p)² + (Δθ / s_θ)²), Δθ the angle of the rotation between them.
    e^(-ε²) is 1 at the target and ≈ 0 far away.

    Examples
    --------
    >>> import numpy as np
    >>> shifted = np.eye(4)
    >>> shifted[0, 3] = 0.05
    >>> float(hand_pose_error(np.eye(4), shifted))
    1.0
    """
    dp = np.linalg.norm(T_a[..., :3, 3] - T_b[..., :3, 3], axis=-1)
    relative = np.einsum("...ji,...jk->...ik", T_a[..., :3, :3], T_b[..., :3, :3])
    cos = np.clip((np.trace(relative, axis1=-2, axis2=-1) - 1) / 2, -1, 1)
    return np.sqrt((dp / position_scale) ** 2 + (np.arccos(cos) / angle_scale) ** 2)


@dataclass(frozen=True)
class TargetChoice:
    """A chosen target: its index among the chooser's targets (``TargetChooser.styles``
    gives their styles: the catalogue's of the allowed styles, in order, or only its
    style-2 ones with the palm first), the object's pose T_WO when it was chosen, and the
    symmetry transform S (4x4) of O it is taken through (the target's hand pose is
    T_WO S T_OH)."""

    index: int
    T_WO: np.ndarray
    S: np.ndarray


class TargetChooser:
    """Chooses among a catalogue's targets and gives the chosen one's poses and ε.

    Parameters
    ----------
    catalog : TargetCatalog
        The object's targets, with the symmetry they were planned under.
    config : LookupConfig
    """

    def __init__(self, catalog: TargetCatalog, config: LookupConfig | None = None) -> None:
        self.config = check(config if config is not None else LookupConfig(), "lookup")
        targets = [t for t in catalog.targets if t.style in self.config.styles]
        if not targets:
            raise ConfigError(f"the target catalogue of {catalog.object_name!r} has no "
                              f"feasible target of the styles {self.config.styles} "
                              f"(lookup.styles): {catalog.reasons}")
        if self.config.palm_first and any(t.style == 2 for t in targets):
            targets = [t for t in targets if t.style == 2]
        self.symmetry = catalog.symmetry
        self.styles = np.array([t.style for t in targets], dtype=int)
        self.T_OH = np.array([t.T_OH for t in targets])
        self.T_OH_pregrasp = np.array([to_matrix(t.M_OH_pregrasp) for t in targets])
        self.q_target = np.array([t.q for t in targets])
        self.q_reach = np.array([t.q_reach for t in targets])
        self.q_preshape = np.array([t.q_preshape for t in targets])
        # The continuous turns, sampled once: the lookup chooses every control tick.
        self._spins = self.symmetry.spin_rotations(self.config.spins, UP)

    def epsilon(self, T_WH_target: np.ndarray, T_WH: np.ndarray) -> np.ndarray:
        """ε of eq. 59 with the configured scales (:func:`hand_pose_error`)."""
        return hand_pose_error(T_WH_target, T_WH, self.config.position_scale,
                               self.config.angle_scale)

    def copies(self, T_WO: np.ndarray) -> np.ndarray:
        """The symmetry transforms S (k, 4, 4) each target is also taken through with the
        object at T_WO (:meth:`~drake_grasp.objects.Symmetry.copies`)."""
        return self.symmetry.copies(T_WO[:3, :3], UP, self._spins)

    def choose(self, T_WO: np.ndarray, T_WH: np.ndarray,
               previous: TargetChoice | None = None) -> TargetChoice:
        """The target for the object at T_WO and the hand at T_WH: the nearest (smallest
        ε) over every target and copy, unless ``previous`` is still within
        ``hysteresis`` of it and the object has not moved substantially since."""
        S = self.copies(T_WO)
        errors = self.epsilon(T_WO @ S[:, None] @ self.T_OH[None], T_WH)      # (k, n)
        k, best = np.unravel_index(int(np.argmin(errors)), errors.shape)
        fresh = TargetChoice(int(best), T_WO, S[k])
        if previous is None:
            return fresh
        moved = hand_pose_error(T_WO, previous.T_WO, self.config.replan_distance,
                                self.config.replan_angle) > 1.0
        current = self.epsilon(self.target(previous, T_WO), T_WH)
        if moved or errors[k, best] < current - self.config.hysteresis:
            return fresh
        return previous

    def target(self, choice: TargetChoice, T_WO: np.ndarray) -> np.ndarray:
        """The chosen target's hand pose T_WH (4x4) with the object at T_WO."""
        return T_WO @ choice.S @ self.T_OH[choice.index]

    def pregrasp(self, choice: TargetChoice, T_WO: np.ndarray) -> np.ndarray:
        """The chosen target's pre-grasp hand pose (4x4) with the object at T_WO."""
        return T_WO @ choice.S @ self.T_OH_pregrasp[choice.index]


__all__ = ["LookupConfig", "TargetChoice", "TargetChooser", "hand_pose_error", "UP"]
