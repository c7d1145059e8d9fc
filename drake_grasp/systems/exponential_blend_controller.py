"""ExponentialBlendController: the control law of eq. (59), closed through the hand's CGA
differential kinematics (eq. 40).

Each tick (period dt), with ε the pose error (GraspTargetLookup's, passed on by
GraspSequencer until the grasp is latched, then 0):

1. α_d = α_t e^(−ε²) + (1 − e^(−ε²)) α_a (eq. 59): far from the target (ε large) the
   fingers hold the pre-shape α_a; at it (ε → 0) they go to the target angles α_t.
   α_a is the chosen target's pre-shape (its ``q_pregrasp``: the target's spread, each
   finger open until its tip stands ``PRESHAPE_CLEARANCE`` off its contact). Blending
   towards the actual angles of every tick instead would make eq. 59 a filter that
   closes the fingers fully at any ε > 0, only more slowly (measured: fully closed 8 cm
   before the target); blending from fully open fingers closes them 95% 11 mm above the
   target, and they swept over the top of a 10 mm disk instead of taking its rim.
   Once the grasp is latched (the sequencer's ``latched`` input, from its ``close``
   phase on) α_t is the target's angles plus ``squeeze`` on the three inner joints, so
   that the fingers press on the object with a bounded force instead of touching it with
   none (blended in earlier, the squeeze took the tips past their contacts' radius 20 mm
   above a 10 mm disk, onto its top face). The PD's torque is the gain times what is
   left of the squeeze, up to the joint's effort limit (with the BH8 model's 20 N m/rad
   and 1 N m, the limit, from 0.05 rad of squeeze on). The squeezed angles are clipped
   to the joint limits, which weakens the grip of a target within ``squeeze`` of its
   upper limit.
2. The fingertip error e = x(α_d) − x(q_c) of the CGA forward kinematics, from the
   commanded configuration q_c, is turned into a joint step δ by one short-horizon
   least-squares problem: min ‖J(q_c) δ − e‖² + μ‖δ‖² with q_c + δ within the joint
   limits and |δ| ≤ q̇_max dt per joint (scipy.optimize.lsq_linear, bounded).
3. q_c ← q_c + δ; the desired state is (q_c, δ / dt).
"""

import numpy as np
from pydrake.systems.framework import LeafSystem
from scipy.optimize import lsq_linear

from ..hand import BarrettKinematics, BarrettParams

#: Default squeeze (rad) past the target on the inner joints (docs/conventions.md).
SQUEEZE = 0.12
#: Default joint-speed limit (rad/s) of the commands: the BH8's fingers close in about 1 s.
MAX_SPEED = np.array([1.5, 2.0, 2.0, 2.0])
#: Damping μ of the least-squares step (m² per rad²), which keeps it tame at singular
#: configurations (fingers straight).
DAMPING = 1e-6


class ExponentialBlendController(LeafSystem):
    """The finger controller of eq. (59).

    Input ports
    -----------
    q_target : vector (4)
        α_t, the chosen target's configuration (GraspTargetLookup's ``q_target``).
    q_preshape : vector (4)
        α_a, the chosen target's pre-shape (GraspTargetLookup's ``q_pregrasp``).
    q_actual : vector (4)
        The hand's measured configuration (spread, inner_1, inner_2, inner_3), read
        at initialisation for the first command.
    error : vector (1)
        ε of eq. 59: GraspSequencer's ``grip_error`` (the lookup's ε until the grasp is
        latched, then 0).
    latched : vector (1)
        GraspSequencer's ``latched``: > 0.5 once the grasp is latched, when the target
        angles are squeezed.

    Output ports
    ------------
    q_desired : vector (8)
        (q_c, q̇_c): the commanded configuration and rates, within limits.
    q_blend : vector (4)
        α_d of eq. (59), for logging.

    The command q_c is discrete state, updated every ``period`` s and initialised to
    the measured configuration by an initialisation event.

    Parameters
    ----------
    period : float
        Control period (s).
    params : BarrettParams
    squeeze : float
        Rad added to the target's inner joints (within their limits).
    max_speed : (4,) array
        Rad/s limits of the commanded rates.
    """

    def __init__(self, period=0.01, params=BarrettParams(), squeeze=SQUEEZE,
                 max_speed=MAX_SPEED):
        super().__init__()
        max_speed = np.broadcast_to(np.asarray(max_speed, dtype=float), (4,)).copy()
        if not period > 0:
            raise ValueError(f"period must be > 0 s; got {period!r}")
        if not (np.all(np.isfinite(max_speed)) and np.all(max_speed > 0)):
            raise ValueError(f"max_speed must be positive and finite; got {max_speed}")
        if not (np.isfinite(squeeze) and squeeze >= 0):
            raise ValueError(f"squeeze must be >= 0 rad; got {squeeze!r}")
        self.period = float(period)
        self._kinematics = BarrettKinematics(params)
        self._lower = np.asarray(params.lower_limits, dtype=float)
        self._upper = np.asarray(params.upper_limits, dtype=float)
        self._squeeze = np.array([0.0, squeeze, squeeze, squeeze])
        self._max_step = max_speed * self.period
        self.q_target_input = self.DeclareVectorInputPort("q_target", 4)
        self.q_preshape_input = self.DeclareVectorInputPort("q_preshape", 4)
        self.q_actual_input = self.DeclareVectorInputPort("q_actual", 4)
        self.error_input = self.DeclareVectorInputPort("error", 1)
        self.latched_input = self.DeclareVectorInputPort("latched", 1)
        # State: the command q_c (4) and its last rate (4).
        self._state = self.DeclareDiscreteState(8)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self._update)
        self.DeclareStateOutputPort("q_desired", self._state)
        self.DeclareVectorOutputPort("q_blend", 4, self._output_blend)

    def blend(self, q_target, q_preshape, error, latched=False):
        """α_d of eq. (59), within the joint limits (``q_preshape`` is α_a); the target
        squeezed when ``latched``."""
        weight = np.exp(-float(error) ** 2)
        squeeze = self._squeeze if latched else 0.0
        target = np.clip(np.asarray(q_target, dtype=float) + squeeze, self._lower,
                         self._upper)
        return weight * target + (1.0 - weight) * np.asarray(q_preshape, dtype=float)

    def step(self, q_command, q_blend):
        """The joint step δ from q_command towards the fingertips of q_blend (bounded
        least squares on the CGA fingertip Jacobian)."""
        q_command = np.clip(q_command, self._lower, self._upper)
        error = (self._kinematics.fingertip_positions(q_blend)
                 - self._kinematics.fingertip_positions(q_command)).ravel()
        J = self._kinematics.fingertip_jacobian(q_command).reshape(9, 4)
        A = np.vstack([J, np.sqrt(DAMPING) * np.eye(4)])
        b = np.concatenate([error, np.zeros(4)])
        low = np.maximum(-self._max_step, self._lower - q_command)
        high = np.minimum(self._max_step, self._upper - q_command)
        return lsq_linear(A, b, bounds=(low, np.maximum(high, low + 1e-15))).x

    def _initialize(self, context, state):
        q = np.clip(self.q_actual_input.Eval(context), self._lower, self._upper)
        state.get_mutable_vector(self._state).SetFromVector(np.r_[q, np.zeros(4)])

    def _update(self, context, state):
        q_command = context.get_discrete_state(self._state).value()[:4]
        q_blend = self._output_blend_value(context)
        delta = self.step(q_command, q_blend)
        state.get_mutable_vector(self._state).SetFromVector(
            np.r_[np.clip(q_command + delta, self._lower, self._upper), delta / self.period])

    def _output_blend_value(self, context):
        return self.blend(self.q_target_input.Eval(context), self.q_preshape_input.Eval(context),
                          self.error_input.Eval(context)[0],
                          self.latched_input.Eval(context)[0] > 0.5)

    def _output_blend(self, context, output):
        output.SetFromVector(self._output_blend_value(context))
