"""GraspSequencer: the wrist through the phases of a grasp (sec. 9), from the lookup's
targets; the phases are :class:`~drake_grasp.policy.GraspPhases`', and with a
:class:`~drake_grasp.servo.HorizonServo` its receding horizon moves the palm before the
latch."""

from typing import NamedTuple

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, Context, LeafSystem, State

from ..policy import GraspPhases, Phase, SequencerConfig, SequencerState
from ..servo import Goal, HorizonServo, ServoPlan, displacement
from ..wrist import wrist_positions
from .callbacks import weak


class _Tick(NamedTuple):
    """The sequencer's state after a tick."""

    grasp: SequencerState
    wrist: np.ndarray               # the wrist's commanded joints (6)
    wrist_rate: np.ndarray          # and their rates (6)
    plan: ServoPlan | None          # the last solve (the next one's warm start)
    solved: bool                    # whether this tick solved
    T_WH_previous: np.ndarray       # the palm's commanded pose a tick before
    fingers_planned: bool           # whether this tick's solve planned the fingers


class GraspSequencer(LeafSystem):
    """Drives the wrist through the phases of a grasp.

    Input ports
    -----------
    X_WH_pregrasp, X_WH_target : abstract RigidTransform
        The chosen target's hand poses (GraspTargetLookup's).
    found : vector (1)
        CgaPoseEstimator's ``found``: the approach starts once it is 1.
    object_velocity : vector (6), optional
        The object's velocity (v, ω), which the horizon and the close follow; still if
        not connected.
    X_WO : abstract RigidTransform
        The object's pose the servo keeps the hand clear of (the motion filter's); read
        only with a servo.
    hand_configuration : vector (4)
        The hand's joint angles q, which place its parts in the horizon; read only with a
        servo.
    q_blend, q_desired : vector (4), vector (8), optional
        The finger controller's α_d of eq. 59 and its command (q_c, q̇_c). Where both
        are connected (and ``servo.config.fingers``) the horizon plans the fingers too,
        from q_c towards α_d.

    Output ports
    ------------
    wrist_desired_state : vector (12)
        (x, y, z, yaw, pitch, roll) of the wrist (:func:`~drake_grasp.wrist.wrist_positions`
        of the commanded palm pose) and their rates.
    latched : vector (1)
        1 from ``close`` on (the grasp latched: the fingers squeeze), else 0.
    phase : vector (1)
        The :class:`~drake_grasp.policy.Phase`'s value.
    servo : vector (3)
        The last horizon solve: its wall time (s), 1 if the solver succeeded, the largest
        keep-out slack (m); NaN in ticks without a solve.
    horizon : abstract (N, 4, 4) array
        This tick's planned palm poses (empty in a tick without a solve), for drawing.
    finger_goal : vector (4)
        The plan's second step of the fingers' command, which the finger controller
        reaches at its next tick (its input of that name: the two systems tick together,
        each reading the other's output of the tick before); NaN in a tick without a
        solve of the fingers.

    The state (abstract) is the :class:`~drake_grasp.policy.SequencerState`, the wrist's
    commanded joints and rates, the last :class:`~drake_grasp.servo.ServoPlan` (the
    next solve's warm start), whether this tick solved, the palm's commanded pose a
    tick before (its velocity) and whether this tick's solve planned the fingers,
    stepped every ``period`` s.

    Parameters
    ----------
    config : SequencerConfig
    period : float
        The control period (s).
    X_WH_start : RigidTransform or (4, 4) array
        The palm's start pose.
    test_time : float
        Seconds of the hold test's ``test`` phase after the hold; 0 for none.
    servo : HorizonServo, optional
        The receding-horizon servo; without one the palm follows the straight screw.
    """

    def __init__(self, config: SequencerConfig, period: float,
                 X_WH_start: RigidTransform | np.ndarray, test_time: float = 0.0,
                 servo: HorizonServo | None = None) -> None:
        super().__init__()
        T_WH_start = (X_WH_start.GetAsMatrix4() if isinstance(X_WH_start, RigidTransform)
                      else np.asarray(X_WH_start, dtype=float))
        self.phases = GraspPhases(config, period, test_time)
        self.servo = servo
        self.X_WH_pregrasp_input = self.DeclareAbstractInputPort(
            name="X_WH_pregrasp", model_value=AbstractValue.Make(RigidTransform()))
        self.X_WH_target_input = self.DeclareAbstractInputPort(
            name="X_WH_target", model_value=AbstractValue.Make(RigidTransform()))
        self.found_input = self.DeclareVectorInputPort(name="found", size=1)
        self.X_WO_input = self.DeclareAbstractInputPort(
            name="X_WO", model_value=AbstractValue.Make(RigidTransform()))
        self.object_velocity_input = self.DeclareVectorInputPort(name="object_velocity", size=6)
        self.hand_configuration_input = self.DeclareVectorInputPort(name="hand_configuration",
                                                                    size=4)
        self.q_blend_input = self.DeclareVectorInputPort(name="q_blend", size=4)
        self.q_desired_input = self.DeclareVectorInputPort(name="q_desired", size=8)
        initial = _Tick(self.phases.start(T_WH_start), wrist_positions(T_WH_start),
                        np.zeros(6), None, False, T_WH_start, False)
        self._state = self.DeclareAbstractState(AbstractValue.Make(initial))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_sec=self.phases.period,
                                                    offset_sec=0.0, update=weak(self.Step))
        ticket = {self.abstract_state_ticket(self._state)}
        self.wrist_desired_state_output = self.DeclareVectorOutputPort(
            name="wrist_desired_state", size=12, calc=weak(self.CalcWrist),
            prerequisites_of_calc=ticket)
        self.latched_output = self.DeclareVectorOutputPort(
            name="latched", size=1, calc=weak(self.CalcLatched), prerequisites_of_calc=ticket)
        self.phase_output = self.DeclareVectorOutputPort(
            name="phase", size=1, calc=weak(self.CalcPhase), prerequisites_of_calc=ticket)
        self.servo_output = self.DeclareVectorOutputPort(
            name="servo", size=3, calc=weak(self.CalcServo), prerequisites_of_calc=ticket)
        self.horizon_output = self.DeclareAbstractOutputPort(
            "horizon", lambda: AbstractValue.Make(np.zeros((0, 4, 4))),
            weak(self.CalcHorizon), prerequisites_of_calc=ticket)
        self.finger_goal_output = self.DeclareVectorOutputPort(
            name="finger_goal", size=4, calc=weak(self.CalcFingerGoal),
            prerequisites_of_calc=ticket)

    def Step(self, context: Context, state: State) -> None:
        last: _Tick = context.get_abstract_state(self._state).get_value()
        grasp, q, plan = last.grasp, last.wrist, last.plan
        period = self.phases.period
        velocity = (self.object_velocity_input.Eval(context)
                    if self.object_velocity_input.HasValue(context) else np.zeros(6))
        solved: list[ServoPlan] = []
        move = None
        q_goal = None                      # eq. 59's α_d, when the horizon plans the fingers
        if self.servo is not None:
            servo = self.servo
            T_WO = self.X_WO_input.Eval(context).GetAsMatrix4()
            hand_q = self.hand_configuration_input.Eval(context)
            palm_velocity = displacement(last.T_WH_previous, grasp.T_WH) / period
            plans_fingers = (servo.config.fingers and self.q_blend_input.HasValue(context)
                             and self.q_desired_input.HasValue(context))
            q_goal = self.q_blend_input.Eval(context) if plans_fingers else None
            command = (self.q_desired_input.Eval(context) if plans_fingers
                       else np.r_[hand_q, np.zeros(4)])

            def move(phase: Phase, T_from: np.ndarray, goal: np.ndarray, distance: float,
                     angle: float) -> np.ndarray:
                if distance <= 0.0 and angle <= 0.0:
                    return T_from
                warm = None if plan is None else plan.solution
                solved.append(servo.plan(T_from, palm_velocity,
                                         Goal(goal, distance, angle, q_goal), T_WO, velocity,
                                         hand_q, warm, command[:4], command[4:]))
                return solved[-1].T_WH_next

        T_WH_now = grasp.T_WH
        grasp = self.phases.step(
            grasp, context.get_time(), self.found_input.Eval(context)[0] > 0.5,
            self.X_WH_pregrasp_input.Eval(context).GetAsMatrix4(),
            self.X_WH_target_input.Eval(context).GetAsMatrix4(), velocity[:3], move)
        q_next = wrist_positions(grasp.T_WH, q)
        state.get_mutable_abstract_state(self._state).set_value(
            _Tick(grasp, q_next, (q_next - q) / period, solved[-1] if solved else plan,
                  bool(solved), T_WH_now, bool(solved) and q_goal is not None))

    def grasp_state(self, context: Context) -> SequencerState:
        """The phase machine's state now."""
        return self._tick(context).grasp

    def phase(self, context: Context) -> Phase:
        """The current phase."""
        return self.grasp_state(context).phase

    def _tick(self, context: Context) -> _Tick:
        return context.get_abstract_state(self._state).get_value()

    def CalcWrist(self, context: Context, output: BasicVector) -> None:
        tick = self._tick(context)
        output.SetFromVector(np.r_[tick.wrist, tick.wrist_rate])

    def CalcLatched(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector([float(self.grasp_state(context).latched)])

    def CalcPhase(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector([float(self.phase(context))])

    def CalcServo(self, context: Context, output: BasicVector) -> None:
        tick = self._tick(context)
        plan = tick.plan
        output.SetFromVector([plan.solve_time, float(plan.success), plan.slack]
                             if tick.solved and plan is not None else [np.nan] * 3)

    def CalcHorizon(self, context: Context, output: AbstractValue) -> None:
        tick = self._tick(context)
        output.set_value(tick.plan.poses if tick.solved and tick.plan is not None
                         else np.zeros((0, 4, 4)))

    def CalcFingerGoal(self, context: Context, output: BasicVector) -> None:
        tick = self._tick(context)
        output.SetFromVector(tick.plan.joints[1] if tick.fingers_planned and tick.plan is not None
                             else np.full(4, np.nan))
