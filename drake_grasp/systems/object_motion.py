"""ObjectMotion: the object's motion filter (:class:`~drake_grasp.perception.
ObjectMotionFilter`) over its pose estimates, predicting its pose at every tick."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, Context, LeafSystem, State

from ..perception.motion_filter import MotionFilterConfig, ObjectMotionFilter
from .callbacks import weak


class ObjectMotion(LeafSystem):
    """The object's pose and velocity, filtered from its estimates.

    Input ports
    -----------
    X_WO : abstract RigidTransform
        The object's estimated pose (the pose the controllers would use).
    found, confidence : vector (1)
        The estimator's: whether the estimate is trusted, and its confidence.

    Output ports
    ------------
    X_WO : abstract RigidTransform
        With ``predict``, the pose predicted at the output's time; without (and until
        the filter has an estimate), the input.
    velocity : vector (6)
        (v, ω) (m/s, rad/s, world) with ``predict``; zeros without.
    state, covariance : vector (12), vector (144)
        The filter's state (p, θ, v, ω) and its covariance (row by row), for the logs.

    An estimate is taken ``1 / rate`` s apart, one control period after the estimator
    makes it (the estimator's output changes at its own tick), and stamped with the
    time its images were taken.

    Parameters
    ----------
    config : MotionFilterConfig
    rate : float
        The estimator's rate (Hz).
    period : float
        The control period (s).
    """

    def __init__(self, config: MotionFilterConfig, rate: float, period: float) -> None:
        super().__init__()
        self.config = config
        self.lag = float(period)
        self.X_WO_input = self.DeclareAbstractInputPort(
            name="X_WO", model_value=AbstractValue.Make(RigidTransform()))
        self.found_input = self.DeclareVectorInputPort(name="found", size=1)
        self.confidence_input = self.DeclareVectorInputPort(name="confidence", size=1)
        self._state = self.DeclareAbstractState(AbstractValue.Make(ObjectMotionFilter(config)))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_sec=1.0 / rate,
                                                    offset_sec=1.0 / rate + self.lag,
                                                    update=weak(self.Update))
        ticket = {self.abstract_state_ticket(self._state)}
        self.X_WO_output = self.DeclareAbstractOutputPort(
            "X_WO", lambda: AbstractValue.Make(RigidTransform()), weak(self.CalcPose),
            prerequisites_of_calc={self.abstract_state_ticket(self._state), self.time_ticket(),
                                   self.input_port_ticket(self.X_WO_input.get_index())})
        self.velocity_output = self.DeclareVectorOutputPort(
            name="velocity", size=6, calc=weak(self.CalcVelocity), prerequisites_of_calc=ticket)
        self.state_output = self.DeclareVectorOutputPort(
            name="state", size=12, calc=weak(self.CalcState), prerequisites_of_calc=ticket)
        self.covariance_output = self.DeclareVectorOutputPort(
            name="covariance", size=144, calc=weak(self.CalcCovariance),
            prerequisites_of_calc=ticket)

    def motion(self, context: Context) -> ObjectMotionFilter:
        """The filter as it stands."""
        return context.get_abstract_state(self._state).get_value()

    def Update(self, context: Context, state: State) -> None:
        if self.found_input.Eval(context)[0] < 0.5:
            return
        motion = self.motion(context).copy()         # the context's state stays as it was
        motion.update(context.get_time() - self.lag,
                      self.X_WO_input.Eval(context).GetAsMatrix4(),
                      self.confidence_input.Eval(context)[0])
        state.get_mutable_abstract_state(self._state).set_value(motion)

    def CalcPose(self, context: Context, output: AbstractValue) -> None:
        motion = self.motion(context)
        if not motion.started or not self.config.predict:
            output.set_value(self.X_WO_input.Eval(context))
        else:
            output.set_value(RigidTransform(motion.predict(context.get_time())))

    def CalcVelocity(self, context: Context, output: BasicVector) -> None:
        motion = self.motion(context)
        output.SetFromVector(motion.velocity() if self.config.predict else np.zeros(6))

    def CalcState(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self.motion(context).mean)

    def CalcCovariance(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self.motion(context).covariance.ravel())
