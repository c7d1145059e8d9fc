"""GraspSequencer: the wrist's phases of a grasp (sec. 9), from the estimated targets.

wait (until the object is found) → approach (to the pre-grasp) → reach (to the target)
→ close (hold while the fingers close) → lift (by ``lift_height``) → hold → done.

Every ``control_period`` the commanded palm pose moves towards the phase's goal by at
most the phase's speed (m/s) and ``turn_speed`` (rad/s) along the straight screw between
them, and the wrist's desired joint positions are those of the commanded pose (rates:
their change over the period). The goals follow GraspTargetLookup's outputs, so a new
estimate, or a new choice of target, changes the path. From ``close`` on the grasp is
latched: the goal is the target at the moment the hand reached it, the grip error sent
to the fingers is 0 (eq. 59 then closes them on the target angles) and the ``latched``
output is 1 (which makes the fingers squeeze).
"""

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.framework import LeafSystem

PHASES = ("wait", "approach", "reach", "close", "lift", "hold", "done")
#: A goal counts as reached within this distance (m) and angle (rad).
REACHED = (0.002, np.radians(1.0))


def _screw_step(X_from, X_to, max_distance, max_angle):
    """X_from moved towards X_to by at most max_distance (m) and max_angle (rad), both
    parts scaled alike so the path is straight; and whether X_to was reached."""
    R_from, R_to = X_from[:3, :3], X_to[:3, :3]
    relative = R_from.T @ R_to
    angle_axis = RotationMatrix(relative).ToAngleAxis()
    angle = angle_axis.angle()
    distance = np.linalg.norm(X_to[:3, 3] - X_from[:3, 3])
    fraction = min(1.0, max_distance / max(distance, 1e-12), max_angle / max(angle, 1e-12))
    out = np.eye(4)
    out[:3, 3] = X_from[:3, 3] + fraction * (X_to[:3, 3] - X_from[:3, 3])
    out[:3, :3] = R_from @ RotationMatrix(AngleAxis(fraction * angle, angle_axis.axis())).matrix()
    return out, distance <= REACHED[0] and angle <= REACHED[1]


class GraspSequencer(LeafSystem):
    """Drives the wrist through the phases of a grasp.

    Input ports
    -----------
    X_WH_pregrasp, X_WH_target : abstract RigidTransform
        From GraspTargetLookup.
    error : vector (1)
        ε from GraspTargetLookup.
    found : vector (1)
        CgaPoseEstimator's ``found``.

    Output ports
    ------------
    wrist_desired_state : vector (12)
        (x, y, z, yaw, pitch, roll) of the wrist and their rates.
    grip_error : vector (1)
        ε before ``close``, 0 from then on (the fingers' input).
    latched : vector (1)
        1 from ``close`` on (the grasp latched: the fingers squeeze), else 0.
    phase : vector (1)
        The index of the phase in :data:`PHASES`.

    Parameters
    ----------
    scenario : Scenario
        Speeds, periods and phase times.
    X_WP_start : (4, 4) array
        The palm's start pose.
    """

    def __init__(self, scenario, X_WP_start):
        super().__init__()
        self._scenario = scenario
        self.period = scenario.control_period
        self._start = np.asarray(X_WP_start, dtype=float)
        for name in ("X_WH_pregrasp", "X_WH_target"):
            self.DeclareAbstractInputPort(name, AbstractValue.Make(RigidTransform()))
        self.DeclareVectorInputPort("error", 1)
        self.DeclareVectorInputPort("found", 1)
        initial = {"phase": 0, "since": 0.0, "X": self._start, "latched": None,
                   "q": wrist_positions(self._start), "rate": np.zeros(6)}
        self._state = self.DeclareAbstractState(AbstractValue.Make(initial))
        self.DeclarePeriodicUnrestrictedUpdateEvent(self.period, 0.0, self._update)
        ticket = {self.abstract_state_ticket(self._state)}
        self.DeclareVectorOutputPort("wrist_desired_state", 12, self._output_wrist,
                                     prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort("grip_error", 1, self._output_grip)
        self.DeclareVectorOutputPort("latched", 1, self._output_latched,
                                     prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort("phase", 1, self._output_phase,
                                     prerequisites_of_calc=ticket)

    def _update(self, context, state):
        s = dict(context.get_abstract_state(self._state).get_value())
        t = context.get_time()
        phase = PHASES[s["phase"]]
        sc = self._scenario
        speed = {"approach": sc.approach_speed, "reach": sc.reach_speed,
                 "lift": sc.reach_speed}.get(phase, 0.0)
        goal = s["X"]
        if phase == "wait":
            if self.get_input_port(3).Eval(context)[0] > 0.5:
                s["phase"], s["since"] = 1, t
        elif phase in ("approach", "reach"):
            name = "X_WH_pregrasp" if phase == "approach" else "X_WH_target"
            goal = self.GetInputPort(name).Eval(context).GetAsMatrix4()
        elif phase in ("close", "hold"):
            goal = s["latched"]
        elif phase == "lift":
            goal = s["latched"].copy()
            goal[2, 3] += sc.lift_height
        X, reached = _screw_step(s["X"], goal, speed * self.period, sc.turn_speed * self.period)
        if phase == "approach" and reached:
            s["phase"], s["since"] = 2, t
        elif phase == "reach" and reached:
            s["phase"], s["since"], s["latched"] = 3, t, goal.copy()
        elif phase == "close" and t - s["since"] >= sc.close_time:
            s["phase"], s["since"] = 4, t
        elif phase == "lift" and reached:
            s["phase"], s["since"], s["latched"] = 5, t, goal.copy()
        elif phase == "hold" and t - s["since"] >= sc.hold_time:
            s["phase"], s["since"] = 6, t
        q = wrist_positions(X, s["q"])
        s["rate"] = (q - s["q"]) / self.period
        s["X"], s["q"] = X, q
        state.get_mutable_abstract_state(self._state).set_value(s)

    def _output_wrist(self, context, output):
        s = context.get_abstract_state(self._state).get_value()
        output.SetFromVector(np.r_[s["q"], s["rate"]])

    def _output_grip(self, context, output):
        s = context.get_abstract_state(self._state).get_value()
        before = s["phase"] < PHASES.index("close")
        output.SetFromVector([self.get_input_port(2).Eval(context)[0] if before else 0.0])

    def _output_latched(self, context, output):
        s = context.get_abstract_state(self._state).get_value()
        output.SetFromVector([float(s["phase"] >= PHASES.index("close"))])

    def _output_phase(self, context, output):
        output.SetFromVector([float(context.get_abstract_state(self._state).get_value()["phase"])])

    def phase(self, context):
        """The current phase's name."""
        return PHASES[context.get_abstract_state(self._state).get_value()["phase"]]


def wrist_positions(X_WP, previous=None):
    """The wrist joints (x, y, z, yaw, pitch, roll) that put the palm at X_WP (4x4): the
    palm is welded to the last wrist body, whose rotation is Rz(yaw) Ry(pitch) Rx(roll).
    Of the two angle triples of a rotation, (y, p, r) and (y + π, π − p, r + π), each
    unwrapped to within π of ``previous``, the one nearer ``previous`` is taken (no 2π
    jumps, no flips between the two). Near pitch ±π/2 (gimbal lock) yaw and roll still
    trade large amounts; the grasps here stay away from it."""
    rpy = RollPitchYaw(RotationMatrix(X_WP[:3, :3]))
    first = np.array([rpy.yaw_angle(), rpy.pitch_angle(), rpy.roll_angle()])
    if previous is None:
        return np.r_[X_WP[:3, 3], first]
    second = np.array([first[0] + np.pi, np.pi - first[1], first[2] + np.pi])
    candidates = [previous[3:] + (angles - previous[3:] + np.pi) % (2 * np.pi) - np.pi
                  for angles in (first, second)]
    best = min(candidates, key=lambda angles: np.abs(angles - previous[3:]).max())
    return np.r_[X_WP[:3, 3], best]
