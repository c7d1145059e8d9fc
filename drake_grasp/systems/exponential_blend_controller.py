"""ExponentialBlendController: the fingers by the control law of eq. (59), closed through
the hand's CGA differential kinematics (eq. 40); the law is
:class:`~drake_grasp.policy.FingerLaw`'s."""

import numpy as np
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, LeafSystem

from ..hand import BarrettParams
from ..policy import FingerConfig, FingerLaw
from .callbacks import weak


class ExponentialBlendController(LeafSystem):
    """The finger controller of eq. (59).

    Input ports
    -----------
    q_target : vector (4)
        α_t once the grasp is latched, the chosen target's configuration
        (GraspTargetLookup's ``q_target``).
    q_reach : vector (4), optional
        α_t before the latch (GraspTargetLookup's ``q_reach``); q_target where it is not
        connected.
    q_preshape : vector (4)
        α_a of the pre-shape law, the chosen target's pre-shape (GraspTargetLookup's
        ``q_preshape``).
    q_actual : vector (4)
        The hand's measured motor angles (spread, fingers 1-3: the inner joints' angles
        while the clutches hold, :func:`~drake_grasp.hand.torque_switch.command_for`),
        read at initialisation for the first command, and every tick by the paper law
        (``config.law``), whose α_a they are.
    epsilon : vector (1)
        ε of eq. 59 (GraspTargetLookup's ``epsilon``).
    latched : vector (1)
        GraspSequencer's ``latched``: > 0.5 once the grasp is latched, when ε counts as
        0 and the target angles are squeezed.
    finger_goal : vector (4), optional
        GraspSequencer's ``finger_goal``: where the receding horizon has the fingers a
        tick on. While it is finite (before the latch, in a tick the horizon planned
        them) the pre-shape law steps towards it instead of towards α_d, which the
        horizon takes as its goal.

    Output ports
    ------------
    q_desired : vector (8)
        (q_c, q̇_c): the commanded configuration and rates, within limits.
    q_blend : vector (4)
        α_d of eq. (59), for logging.

    The command q_c is discrete state, updated every ``period`` s by
    :meth:`FingerLaw.command` and initialised to the measured configuration by an
    initialisation event.

    Parameters
    ----------
    config : FingerConfig
    period : float
        Control period (s).
    params : BarrettParams
    """

    def __init__(self, config: FingerConfig | None = None, period: float = 0.01,
                 params: BarrettParams = BarrettParams()) -> None:
        super().__init__()
        self.law = FingerLaw(config, period, params)
        self.q_target_input = self.DeclareVectorInputPort(name="q_target", size=4)
        self.q_reach_input = self.DeclareVectorInputPort(name="q_reach", size=4)
        self.q_preshape_input = self.DeclareVectorInputPort(name="q_preshape", size=4)
        self.q_actual_input = self.DeclareVectorInputPort(name="q_actual", size=4)
        self.epsilon_input = self.DeclareVectorInputPort(name="epsilon", size=1)
        self.latched_input = self.DeclareVectorInputPort(name="latched", size=1)
        self.finger_goal_input = self.DeclareVectorInputPort(name="finger_goal", size=4)
        # State: the command q_c (4) and its last rate (4).
        self._state = self.DeclareDiscreteState(8)
        self.DeclareInitializationDiscreteUpdateEvent(weak(self.Initialize))
        self.DeclarePeriodicDiscreteUpdateEvent(period_sec=self.law.period, offset_sec=0.0,
                                                update=weak(self.Update))
        self.q_desired_output = self.DeclareStateOutputPort("q_desired", self._state)
        self.q_blend_output = self.DeclareVectorOutputPort(name="q_blend", size=4,
                                                           calc=weak(self.CalcBlend))

    def Initialize(self, context: Context, state: DiscreteValues) -> None:
        q = self.law.start(self.q_actual_input.Eval(context))
        state.get_mutable_vector(self._state).SetFromVector(np.r_[q, np.zeros(4)])

    def Update(self, context: Context, state: DiscreteValues) -> None:
        q_command = context.get_discrete_state(self._state).value()[:4]
        q_next, rate = self.law.command(q_command, self.goal(context),
                                        self.q_actual_input.Eval(context))
        state.get_mutable_vector(self._state).SetFromVector(np.r_[q_next, rate])

    def blend(self, context: Context) -> np.ndarray:
        """α_d of eq. 59 from the inputs now."""
        q_target = self.q_target_input.Eval(context)
        q_reach = (self.q_reach_input.Eval(context) if self.q_reach_input.HasValue(context)
                   else q_target)
        alpha_a = (self.q_actual_input.Eval(context) if self.law.config.law == "paper"
                   else self.q_preshape_input.Eval(context))
        return self.law.blend(q_target, alpha_a, self.epsilon_input.Eval(context)[0],
                              self.latched_input.Eval(context)[0] > 0.5, q_reach)

    def goal(self, context: Context) -> np.ndarray:
        """What this tick steps towards: the horizon's ``finger_goal`` where it is given
        (finite, before the latch, with the pre-shape law), else α_d."""
        if (self.law.config.law == "preshape" and self.finger_goal_input.HasValue(context)
                and self.latched_input.Eval(context)[0] <= 0.5):
            finger_goal = self.finger_goal_input.Eval(context)
            if np.all(np.isfinite(finger_goal)):
                return finger_goal
        return self.blend(context)

    def CalcBlend(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self.blend(context))
