"""The phases of a grasp (sec. 9) and how the commanded palm pose moves through them.

wait (until the object is found) → approach (to the pre-grasp) → reach (to the target)
→ close (hold while the fingers close) → lift (by ``lift_height``) → hold → test (the
hold test's ``test_time``, when there is one: :mod:`drake_grasp.hold_test`) → done; and
from reach back to approach when the target leaves the reach's corridor.

Every control period the commanded palm pose moves towards the phase's goal: along the
straight screw between them by at most the phase's speed (m/s) and ``turn_speed``
(rad/s), or, before the latch, as a mover given to :meth:`GraspPhases.step` takes it
(the receding-horizon servo of :mod:`drake_grasp.servo` follows that screw clear of the
object, within limits of its own). The goals
follow the target lookup, so a new estimate, or a new choice of target, changes the
path. From ``close`` on the grasp is latched: the goal is the target at the moment the
hand reached it, carried during the close at the object's estimated velocity (still, if
it is not moving: the palm itself waits and catches up in the lift), and the fingers
close on the target angles and squeeze.
"""

from collections.abc import Callable
from dataclasses import dataclass
from enum import IntEnum

import numpy as np
from scipy.spatial.transform import Rotation

from ..cga import rotation_matrix
from ..fields import check, number


class Phase(IntEnum):
    """The phases of a grasp, in order (their values are the ``phase`` port's)."""

    WAIT = 0
    APPROACH = 1
    REACH = 2
    CLOSE = 3
    LIFT = 4
    HOLD = 5
    TEST = 6
    DONE = 7

    @property
    def label(self) -> str:
        """The phase's name in lower case: "approach"."""
        return self.name.lower()


@dataclass
class SequencerConfig:
    """The wrist's speeds and the phases' times and goals (GraspSequencer)."""

    #: Speed (m/s) of the approach to the pre-grasp pose.
    approach_speed: float = number(0.15, low=0.0, low_open=True, high=1.0, unit="m/s")
    #: Speed (m/s) of the reach from the pre-grasp to the target, and of the lift.
    reach_speed: float = number(0.05, low=0.0, low_open=True, high=1.0, unit="m/s")
    #: Turning speed (rad/s) of the palm in every phase.
    turn_speed: float = number(0.8, low=0.0, low_open=True, high=10.0, unit="rad/s")
    #: Seconds the fingers get to close before the lift.
    close_time: float = number(1.2, low=0.0, low_open=True, high=60.0, unit="s")
    #: How far (m) the grasped object is lifted.
    lift_height: float = number(0.10, low=0.0, low_open=True, high=0.5, unit="m")
    #: Seconds of the final hold.
    hold_time: float = number(2.0, low=0.0, low_open=True, high=600.0, unit="s")
    #: A goal counts as reached within this distance (m) and angle (rad).
    reached_distance: float = number(0.002, low=0.0, low_open=True, unit="m")
    reached_angle: float = number(float(np.radians(1.0)), low=0.0, low_open=True, unit="rad")
    #: During the reach the palm keeps within this distance (m) of the straight line from
    #: the chosen target's pre-grasp to the target, and within ``corridor_angle`` (rad) of
    #: its orientation; when the target moves further (the object was moved, or another
    #: target was chosen), the hand goes back to approach the new pre-grasp instead of
    #: cutting across to it.
    corridor: float = number(0.01, low=0.0, low_open=True, high=0.1, unit="m")
    corridor_angle: float = number(float(np.radians(5.0)), low=0.0, low_open=True,
                                   high=float(np.pi), unit="rad")


@dataclass(frozen=True)
class SequencerState:
    """Where the grasp stands: its phase, since when (s), the commanded palm pose T_WH
    (4x4), and the goal latched at the grasp (4x4; None before ``close``)."""

    phase: Phase
    since: float
    T_WH: np.ndarray
    T_WH_latched: np.ndarray | None = None

    @property
    def latched(self) -> bool:
        """Whether the grasp is latched (from ``close`` on): the fingers squeeze."""
        return self.phase >= Phase.CLOSE


def screw_step(T_from: np.ndarray, T_to: np.ndarray, max_distance: float, max_angle: float,
               reached: tuple[float, float]) -> tuple[np.ndarray, bool]:
    """T_from (4x4) moved towards T_to by at most ``max_distance`` (m) and ``max_angle``
    (rad), both parts scaled alike so the path is straight; and whether T_from had already
    reached T_to (within ``reached`` = (distance, angle)): a phase ends the tick after its
    goal is reached."""
    R_from, R_to = T_from[:3, :3], T_to[:3, :3]
    rotation = Rotation.from_matrix(R_from.T @ R_to).as_rotvec()
    angle = float(np.linalg.norm(rotation))
    distance = float(np.linalg.norm(T_to[:3, 3] - T_from[:3, 3]))
    fraction = min(1.0, max_distance / max(distance, 1e-12), max_angle / max(angle, 1e-12))
    out = np.eye(4)
    out[:3, 3] = T_from[:3, 3] + fraction * (T_to[:3, 3] - T_from[:3, 3])
    out[:3, :3] = R_from
    if angle > 0:
        out[:3, :3] = R_from @ rotation_matrix(rotation, fraction * angle)
    return out, distance <= reached[0] and angle <= reached[1]


#: A mover: (phase, T_from, goal, max_distance, max_angle) → the next commanded pose
#: (4x4), a step of about max_distance (m) and max_angle (rad) on the way to goal.
Mover = Callable[[Phase, np.ndarray, np.ndarray, float, float], np.ndarray]


class GraspPhases:
    """The phase machine of a grasp, stepped once per control period.

    Parameters
    ----------
    config : SequencerConfig
    period : float
        The control period (s).
    test_time : float
        Seconds of the ``test`` phase after the hold (the hold test's); 0 for none.
    """

    def __init__(self, config: SequencerConfig, period: float, test_time: float = 0.0) -> None:
        if not period > 0:
            raise ValueError(f"period must be > 0 s; got {period!r}")
        if not test_time >= 0:
            raise ValueError(f"test_time must be >= 0 s; got {test_time!r}")
        self.config = check(config, "sequencer")
        self.period = float(period)
        self.test_time = float(test_time)

    def start(self, T_WH: np.ndarray) -> SequencerState:
        """The state before the first step: waiting, the palm commanded where it is."""
        return SequencerState(Phase.WAIT, 0.0, np.asarray(T_WH, dtype=float))

    def step(self, state: SequencerState, time: float, found: bool,
             T_WH_pregrasp: np.ndarray, T_WH_target: np.ndarray,
             object_velocity: np.ndarray | None = None,
             move: Mover | None = None) -> SequencerState:
        """The state one period on, at ``time`` (s): the commanded pose moved towards the
        phase's goal, and the next phase once the goal is reached (or its time is up).

        ``found``: whether the object's pose estimate is trusted; ``T_WH_pregrasp``,
        ``T_WH_target``: the chosen target's hand poses (4x4) now; ``object_velocity``:
        the object's estimated velocity (m/s, (3,)), which carries the latched goal during
        the close; ``move``: how the commanded pose steps towards the goal before the
        latch (:data:`Mover`; the straight screw if None)."""
        config = self.config
        phase, since = state.phase, state.since
        if phase == Phase.REACH and not self.in_corridor(state.T_WH, T_WH_pregrasp,
                                                         T_WH_target):
            phase, since = Phase.APPROACH, time       # back to the new pre-grasp
        speed = {Phase.APPROACH: config.approach_speed, Phase.REACH: config.reach_speed,
                 Phase.LIFT: config.reach_speed}.get(phase, 0.0)
        goal = state.T_WH
        if phase == Phase.APPROACH:
            goal = T_WH_pregrasp
        elif phase == Phase.REACH:
            goal = T_WH_target
        elif phase in (Phase.CLOSE, Phase.LIFT, Phase.HOLD, Phase.TEST):
            assert state.T_WH_latched is not None     # latched when the reach ended
            goal = state.T_WH_latched
            if phase == Phase.LIFT:
                goal = goal.copy()
                goal[2, 3] += config.lift_height
        T_WH, reached = screw_step(state.T_WH, goal, speed * self.period,
                                   config.turn_speed * self.period,
                                   (config.reached_distance, config.reached_angle))
        if move is not None and phase in (Phase.APPROACH, Phase.REACH):
            T_WH = move(phase, state.T_WH, goal, speed * self.period,
                        config.turn_speed * self.period)
        latched = state.T_WH_latched
        if phase == Phase.CLOSE and object_velocity is not None and latched is not None:
            latched = latched.copy()               # the grasp's goal follows the object
            latched[:3, 3] += np.asarray(object_velocity, dtype=float)[:3] * self.period
        if phase == Phase.WAIT and found:
            phase, since = Phase.APPROACH, time
        elif phase == Phase.APPROACH and reached:
            phase, since = Phase.REACH, time
        elif phase == Phase.REACH and reached:
            phase, since, latched = Phase.CLOSE, time, goal.copy()
        elif phase == Phase.CLOSE and time - since >= config.close_time:
            phase, since = Phase.LIFT, time
        elif phase == Phase.LIFT and reached:
            phase, since, latched = Phase.HOLD, time, goal.copy()
        elif phase == Phase.HOLD and time - since >= config.hold_time:
            phase, since = (Phase.TEST if self.test_time > 0 else Phase.DONE), time
        elif phase == Phase.TEST and time - since >= self.test_time:
            phase, since = Phase.DONE, time
        return SequencerState(phase, since, T_WH, latched)

    def in_corridor(self, T_WH: np.ndarray, T_WH_pregrasp: np.ndarray,
                    T_WH_target: np.ndarray) -> bool:
        """Whether the palm pose T_WH is on the reach from the pre-grasp to the target:
        within ``corridor`` of the segment between them and ``corridor_angle`` of the
        target's orientation."""
        start, end, point = T_WH_pregrasp[:3, 3], T_WH_target[:3, 3], T_WH[:3, 3]
        along = end - start
        u = float(np.clip((point - start) @ along / max(float(along @ along), 1e-18), 0, 1))
        off = float(np.linalg.norm(point - (start + u * along)))
        cosine = (np.trace(T_WH[:3, :3].T @ T_WH_target[:3, :3]) - 1.0) / 2.0
        angle = float(np.arccos(np.clip(cosine, -1.0, 1.0)))
        return off <= self.config.corridor and angle <= self.config.corridor_angle


__all__ = ["Phase", "SequencerConfig", "SequencerState", "GraspPhases", "Mover", "screw_step"]
