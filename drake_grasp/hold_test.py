"""The hold test of the field's grasp protocols (DexGraspNet's gravity from six
directions, BODex's pushes along ±x, ±y, ±z; field-anchors.md), as it is run here.

After the lift and the hold, an extra force of ``force`` × (the object's mass × g) acts
on the object's centre of mass along +x, -x, +y, -y, +z, -z of the world in turn, for
``duration`` s each (the sequencer's ``test`` phase). The grasp passes when the object
moves less than ``max_slip`` and turns less than ``max_turn`` against the palm over the
whole test, measured from its pose in the palm when the test began. No pydrake here:
:class:`~drake_grasp.systems.HoldTestForce` applies the force in the diagram and
:func:`drake_grasp.run.run_grasp` measures the motion with :class:`HoldTestRecord`.
"""

from dataclasses import dataclass, field

import numpy as np

from .fields import number
from .objects import Symmetry

#: The directions of the test's force (world frame), in the order they are applied.
DIRECTIONS = (("+x", (1.0, 0.0, 0.0)), ("-x", (-1.0, 0.0, 0.0)), ("+y", (0.0, 1.0, 0.0)),
              ("-y", (0.0, -1.0, 0.0)), ("+z", (0.0, 0.0, 1.0)), ("-z", (0.0, 0.0, -1.0)))
#: Standard gravity (m/s²), the force's unit per kilogram.
GRAVITY = 9.81


@dataclass
class HoldTestConfig:
    """The hold test (the module's docstring); off unless ``enabled``."""

    enabled: bool = False
    #: The force's magnitude as a multiple of the object's weight (mass × g).
    force: float = number(1.0, low=0.0, low_open=True, high=20.0)
    #: Seconds of each of the six directions (at least 0.5: a run samples the object
    #: every 0.1 s).
    duration: float = number(1.0, low=0.5, high=60.0, unit="s")
    #: The test passes if the object's centre moves less than this (m) against the palm ...
    max_slip: float = number(0.01, low=0.0, low_open=True, high=1.0, unit="m")
    #: ... and it turns less than this (rad) against the palm.
    max_turn: float = number(float(np.radians(5.0)), low=0.0, low_open=True,
                             high=float(np.pi), unit="rad")

    @property
    def total_time(self) -> float:
        """The test's length (s): six directions of ``duration``; 0 when not enabled."""
        return len(DIRECTIONS) * self.duration if self.enabled else 0.0


def direction_at(config: HoldTestConfig, elapsed: float) -> int | None:
    """The index into :data:`DIRECTIONS` of the force ``elapsed`` s into the test; None
    before it or after it."""
    if not config.enabled or elapsed < 0 or elapsed >= config.total_time:
        return None
    return min(int(elapsed // config.duration), len(DIRECTIONS) - 1)


def force_at(config: HoldTestConfig, elapsed: float, mass: float) -> np.ndarray:
    """The test's force (N, world frame, (3,)) on an object of ``mass`` kg, ``elapsed`` s
    into the test; zero outside it."""
    k = direction_at(config, elapsed)
    if k is None:
        return np.zeros(3)
    return config.force * mass * GRAVITY * np.asarray(DIRECTIONS[k][1])


@dataclass
class HoldTestRecord:
    """The object's motion against the palm during the test, sample by sample.

    Parameters
    ----------
    config : HoldTestConfig
    centre : (3,) array
        The point of the object (object frame) whose motion counts as its slip.
    """

    config: HoldTestConfig
    centre: np.ndarray
    #: T_HO (4x4) when the test began (the caller sets it: the last pose of the hold).
    start: np.ndarray | None = None
    slips: list[float] = field(default_factory=lambda: [0.0] * len(DIRECTIONS))
    turns: list[float] = field(default_factory=lambda: [0.0] * len(DIRECTIONS))
    samples: list[int] = field(default_factory=lambda: [0] * len(DIRECTIONS))

    def __post_init__(self) -> None:
        # Symmetry.difference: the turn between two poses and the distance their
        # ``centre`` moved.
        self._difference = Symmetry(center=np.asarray(self.centre, dtype=float)).difference

    def add(self, elapsed: float, T_HO: np.ndarray) -> None:
        """Record the object's pose in the palm, T_HO (4x4), ``elapsed`` s into the test,
        against :attr:`start`."""
        k = direction_at(self.config, elapsed)
        if k is None or self.start is None:
            return
        turn, slip = self._difference(self.start, T_HO)
        self.slips[k] = max(self.slips[k], slip)
        self.turns[k] = max(self.turns[k], turn)
        self.samples[k] += 1

    @property
    def complete(self) -> bool:
        """Whether every direction was sampled."""
        return all(self.samples)

    def summary(self) -> dict:
        """``{passed, worst_slip_m, worst_turn_rad, per_direction}`` (the result JSON's
        ``hold_test``): passed only if every direction was applied and sampled and the
        object's worst slip and turn stayed under the limits."""
        worst_slip, worst_turn = max(self.slips), max(self.turns)
        passed = (self.complete and worst_slip < self.config.max_slip
                  and worst_turn < self.config.max_turn)
        return {"passed": bool(passed), "worst_slip_m": worst_slip,
                "worst_turn_rad": worst_turn, "complete": self.complete,
                "per_direction": [{"direction": name, "slip_m": slip, "turn_rad": turn}
                                  for (name, _), slip, turn, n in
                                  zip(DIRECTIONS, self.slips, self.turns, self.samples)
                                  if n]}


__all__ = ["HoldTestConfig", "HoldTestRecord", "DIRECTIONS", "GRAVITY", "direction_at",
           "force_at"]
