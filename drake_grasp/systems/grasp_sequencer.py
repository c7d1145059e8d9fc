"""GraspSequencer: the wrist through the phases of a grasp (sec. 9), from the lookup's
targets; the phases are :class:`~drake_grasp.policy.GraspPhases`'."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, Context, LeafSystem, State

from ..policy import GraspPhases, Phase, SequencerConfig, SequencerState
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

    Output ports
    ------------
    wrist_desired_state : vector (12)
        (x, y, z, yaw, pitch, roll) of the wrist (:func:`~drake_grasp.wrist.wrist_positions`
        of the commanded palm pose) and their rates.
    latched : vector (1)
        1 from ``close`` on (the grasp latched: the fingers squeeze), else 0.
    phase : vector (1)
        The :class:`~drake_grasp.policy.Phase`'s value.

    The state (abstract) is the :class:`~drake_grasp.policy.SequencerState` and the
    wrist's commanded joints and rates, stepped every ``period`` s.

    Parameters
    ----------
    config : SequencerConfig
    period : float
        The control period (s).
    X_WH_start : RigidTransform or (4, 4) array
        The palm's start pose.
    test_time : float
        Seconds of the hold test's ``test`` phase after the hold; 0 for none.
    """

    def __init__(self, config: SequencerConfig, period: float,
                 X_WH_start: RigidTransform | np.ndarray, test_time: float = 0.0) -> None:
        super().__init__()
        T_WH_start = (X_WH_start.GetAsMatrix4() if isinstance(X_WH_start, RigidTransform)
                      else np.asarray(X_WH_start, dtype=float))
        self.phases = GraspPhases(config, period, test_time)
        self.X_WH_pregrasp_input = self.DeclareAbstractInputPort(
            name="X_WH_pregrasp", model_value=AbstractValue.Make(RigidTransform()))
        self.X_WH_target_input = self.DeclareAbstractInputPort(
            name="X_WH_target", model_value=AbstractValue.Make(RigidTransform()))
        self.found_input = self.DeclareVectorInputPort(name="found", size=1)
        initial = (self.phases.start(T_WH_start), wrist_positions(T_WH_start), np.zeros(6))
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

    def Step(self, context: Context, state: State) -> None:
        grasp, q, _ = context.get_abstract_state(self._state).get_value()
        grasp = self.phases.step(
            grasp, context.get_time(), self.found_input.Eval(context)[0] > 0.5,
            self.X_WH_pregrasp_input.Eval(context).GetAsMatrix4(),
            self.X_WH_target_input.Eval(context).GetAsMatrix4())
        q_next = wrist_positions(grasp.T_WH, q)
        state.get_mutable_abstract_state(self._state).set_value(
            (grasp, q_next, (q_next - q) / self.phases.period))

    def grasp_state(self, context: Context) -> SequencerState:
        """The phase machine's state now."""
        return context.get_abstract_state(self._state).get_value()[0]

    def phase(self, context: Context) -> Phase:
        """The current phase."""
        return self.grasp_state(context).phase

    def CalcWrist(self, context: Context, output: BasicVector) -> None:
        _, q, rate = context.get_abstract_state(self._state).get_value()
        output.SetFromVector(np.r_[q, rate])

    def CalcLatched(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector([float(self.grasp_state(context).latched)])

    def CalcPhase(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector([float(self.phase(context))])
