"""GraspSequencer: the wrist through the phases of a grasp (sec. 9), from the lookup's
targets; the phases are :class:`~drake_grasp.policy.GraspPhases`', and with a
:class:`~drake_grasp.servo.HorizonServo` its receding horizon moves the palm before the
latch."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, Context, LeafSystem, State

from ..policy import GraspPhases, Phase, SequencerConfig, SequencerState
from ..servo import Goal, HorizonServo, ServoPlan, displacement
from ..wrist import wrist_positions
from .callbacks import weak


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

    The state (abstract) is the :class:`~drake_grasp.policy.SequencerState`, the wrist's
    commanded joints and rates, the last :class:`~drake_grasp.servo.ServoPlan` (the
    next solve's warm start), whether this tick solved, and the palm's commanded pose a
    tick ago (its velocity), stepped every ``period`` s.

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
        initial = (self.phases.start(T_WH_start), wrist_positions(T_WH_start), np.zeros(6),
                   None, False, T_WH_start)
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

    def Step(self, context: Context, state: State) -> None:
        grasp, q, _, plan, _, T_WH_previous = context.get_abstract_state(self._state).get_value()
        period = self.phases.period
        velocity = (self.object_velocity_input.Eval(context)
                    if self.object_velocity_input.HasValue(context) else np.zeros(6))
        solved: list[ServoPlan] = []
        move = None
        if self.servo is not None:
            servo = self.servo
            T_WO = self.X_WO_input.Eval(context).GetAsMatrix4()
            hand_q = self.hand_configuration_input.Eval(context)
            palm_velocity = displacement(T_WH_previous, grasp.T_WH) / period

            def move(phase: Phase, T_from: np.ndarray, goal: np.ndarray, distance: float,
                     angle: float) -> np.ndarray:
                if distance <= 0.0 and angle <= 0.0:
                    return T_from
                warm = None if plan is None else plan.solution
                solved.append(servo.plan(T_from, palm_velocity, Goal(goal, distance, angle),
                                         T_WO, velocity, hand_q, warm))
                return solved[-1].T_WH_next

        T_WH_now = grasp.T_WH
        grasp = self.phases.step(
            grasp, context.get_time(), self.found_input.Eval(context)[0] > 0.5,
            self.X_WH_pregrasp_input.Eval(context).GetAsMatrix4(),
            self.X_WH_target_input.Eval(context).GetAsMatrix4(), velocity[:3], move)
        q_next = wrist_positions(grasp.T_WH, q)
        state.get_mutable_abstract_state(self._state).set_value(
            (grasp, q_next, (q_next - q) / period, solved[-1] if solved else plan,
             bool(solved), T_WH_now))

    def grasp_state(self, context: Context) -> SequencerState:
        """The phase machine's state now."""
        return context.get_abstract_state(self._state).get_value()[0]

    def phase(self, context: Context) -> Phase:
        """The current phase."""
        return self.grasp_state(context).phase

    def CalcWrist(self, context: Context, output: BasicVector) -> None:
        _, q, rate, *_ = context.get_abstract_state(self._state).get_value()
        output.SetFromVector(np.r_[q, rate])

    def CalcLatched(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector([float(self.grasp_state(context).latched)])

    def CalcPhase(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector([float(self.phase(context))])

    def CalcServo(self, context: Context, output: BasicVector) -> None:
        _, _, _, plan, fresh, _ = context.get_abstract_state(self._state).get_value()
        output.SetFromVector([np.nan] * 3 if not fresh else
                             [plan.solve_time, float(plan.success), plan.slack])

    def CalcHorizon(self, context: Context, output: AbstractValue) -> None:
        _, _, _, plan, fresh, _ = context.get_abstract_state(self._state).get_value()
        output.set_value(plan.poses if fresh else np.zeros((0, 4, 4)))
