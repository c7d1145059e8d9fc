"""The finger law of eq. (59), closed through the hand's CGA differential kinematics
(eq. 40).

Each control tick (period dt), with ε the hand pose error of eq. 59:

1. α_d = α_t e^(−ε²) + (1 − e^(−ε²)) α_a (eq. 59): far from the target (ε large) the
   fingers hold the pre-shape α_a; at it (ε → 0) they go to the target angles α_t.
   α_a is the chosen target's pre-shape (its ``q_preshape``: the target's spread, each
   finger open until its tip stands ``PRESHAPE_CLEARANCE`` off its contact). Blending
   towards the actual angles of every tick instead would make eq. 59 a filter that
   closes the fingers fully at any ε > 0, only more slowly (measured: fully closed 8 cm
   before the target); blending from fully open fingers closes them 95% 11 mm above the
   target, and they swept over the top of a 10 mm disk instead of taking its rim.
   Once the grasp is latched (from the sequencer's ``close`` phase on) ε counts as 0 and
   α_t is the target's angles plus ``squeeze`` on the three inner joints, so that the
   fingers press on the object with a bounded force instead of touching it with none
   (blended in earlier, the squeeze took the tips past their contacts' radius 20 mm
   above a 10 mm disk, onto its top face). The PD's torque is the gain times what is
   left of the squeeze, up to the joint's effort limit (with the BH8 model's 20 N m/rad
   and 1 N m, the limit, from 0.05 rad of squeeze on). The squeezed angles are clipped
   to the joint limits, which weakens the grip of a target within ``squeeze`` of its
   upper limit. Until the latch α_t is the target's ``q_reach``: its angles, but for a
   style-2 target, whose fingers wrap the object through the TorqueSwitch, each finger
   opened until it stands 2 cm off the object all the way in, so that they wrap only
   once the palm is on the object (blended towards the wrap, fingers half closed with the
   palm 45 mm off curled into the box's near side and pushed it 12 mm); its α_a is the
   open hand.
2. The fingertip error e = x(α_d) − x(q_c) of the CGA forward kinematics, from the
   commanded configuration q_c, is turned into a joint step δ by one short-horizon
   least-squares problem: min ‖J(q_c) δ − e‖² + μ‖δ‖² with q_c + δ within the joint
   limits and |δ| ≤ q̇_max dt per joint (scipy.optimize.lsq_linear, bounded).
3. q_c ← q_c + δ; the desired state is (q_c, δ / dt).

``law: paper`` is eq. 59 as the paper writes it: α_a is the fingers' actual angles (the
measured motor angles, :func:`~drake_grasp.hand.torque_switch.command_for` of the
joints, which is what the BH8's motor encoders read), and the command closes through
the error between the desired and the actual fingertips at ``rate`` (s⁻¹): q̇_c =
``rate`` · δ, δ the bounded least-squares step of 2. from the actual configuration
q_m, so that the fingers move as q̇ ≈ ``rate`` · e^(−ε²) (α_t − q_m). The command
integrates q̇_c and stays within ``squeeze`` (0 for the spread) plus one tick's step of
q_m (so a blocked finger presses with the squeeze's torque, as with the pre-shape law,
and no more).
Being a filter of the actual angles, this law starts closing the fingers as soon as
e^(−ε²) > 0: from the pre-grasp (ε = 1.6, 8 cm off) to the target at the reach's
5 cm/s, ∫ e^(−ε²) dt = 0.87 s, so at ``rate`` r the fingers have closed 1 − e^(−0.87 r)
of the way when the palm arrives.
"""

from dataclasses import dataclass

import numpy as np
from scipy.optimize import lsq_linear

from ..fields import check, choice, number, numbers
from ..hand import BarrettKinematics, BarrettParams


@dataclass
class FingerConfig:
    """The finger controller's law (ExponentialBlendController)."""

    #: Rad added to the target's inner joints once the grasp is latched
    #: (docs/conventions.md).
    squeeze: float = number(0.12, low=0.0, high=0.5, unit="rad")
    #: Rad/s limits of the commanded joint rates (spread, inner 1-3): the BH8's fingers
    #: close in about 1 s.
    max_speed: list[float] = numbers([1.5, 2.0, 2.0, 2.0], size=4, low=0.0, low_open=True,
                                     high=20.0, unit="rad/s")
    #: Damping μ (m² per rad²) of the least-squares step, which keeps it tame at singular
    #: configurations (fingers straight).
    damping: float = number(1e-6, low=0.0)
    #: "preshape": α_a of eq. 59 is the target's pre-shape and the command is stepped
    #: from itself; "paper": α_a is the measured angles and the command closes through
    #: the fingertips' actual error at ``rate`` (the module's docstring).
    law: str = choice("preshape", ("preshape", "paper"))
    #: The paper law's rate (s⁻¹): the fraction of the fingertip error closed per second.
    rate: float = number(2.0, low=0.0, low_open=True, high=100.0, unit="1/s")


class FingerLaw:
    """Eq. 59 and the bounded least-squares step towards it.

    Parameters
    ----------
    config : FingerConfig
    period : float
        The control period (s).
    params : BarrettParams
    """

    def __init__(self, config: FingerConfig | None = None, period: float = 0.01,
                 params: BarrettParams = BarrettParams()) -> None:
        config = check(config if config is not None else FingerConfig(), "fingers")
        if not period > 0:
            raise ValueError(f"period must be > 0 s; got {period!r}")
        self.config = config
        self.period = float(period)
        self.kinematics = BarrettKinematics(params)
        self.lower = np.asarray(params.lower_limits, dtype=float)
        self.upper = np.asarray(params.upper_limits, dtype=float)
        self._squeeze = np.array([0.0, config.squeeze, config.squeeze, config.squeeze])
        self._max_step = np.asarray(config.max_speed, dtype=float) * self.period

    def blend(self, q_target: np.ndarray, alpha_a: np.ndarray, epsilon: float,
              latched: bool = False, q_reach: np.ndarray | None = None) -> np.ndarray:
        """α_d of eq. (59), within the joint limits: ``alpha_a`` is the target's
        pre-shape (the pre-shape law) or the measured angles (the paper law); ε counts as
        0 and the target is squeezed once ``latched``. Before the latch α_t is
        ``q_reach`` (the target's ``q_reach``; q_target if None)."""
        weight = 1.0 if latched else np.exp(-float(epsilon) ** 2)
        if latched:
            target = np.asarray(q_target, dtype=float) + self._squeeze
        else:
            target = np.asarray(q_target if q_reach is None else q_reach, dtype=float)
        target = np.clip(target, self.lower, self.upper)
        return weight * target + (1.0 - weight) * np.asarray(alpha_a, dtype=float)

    def step(self, q_command: np.ndarray, q_blend: np.ndarray,
             bounded: bool = True) -> np.ndarray:
        """The joint step δ from q_command towards the fingertips of q_blend (bounded
        least squares on the CGA fingertip Jacobian of eq. 40): within the joint limits,
        and within one tick at ``max_speed`` if ``bounded``."""
        q_command = np.clip(q_command, self.lower, self.upper)
        error = (self.kinematics.fingertip_positions(q_blend)
                 - self.kinematics.fingertip_positions(q_command)).ravel()
        J = self.kinematics.fingertip_jacobian(q_command).reshape(9, 4)
        A = np.vstack([J, np.sqrt(self.config.damping) * np.eye(4)])
        b = np.concatenate([error, np.zeros(4)])
        low, high = self.lower - q_command, self.upper - q_command
        if bounded:
            low, high = np.maximum(-self._max_step, low), np.minimum(self._max_step, high)
        return lsq_linear(A, b, bounds=(low, np.maximum(high, low + 1e-15))).x

    def start(self, q_actual: np.ndarray) -> np.ndarray:
        """The first command: the measured configuration, within the limits."""
        return np.clip(np.asarray(q_actual, dtype=float), self.lower, self.upper)

    def command(self, q_command: np.ndarray, q_blend: np.ndarray,
                q_actual: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The next command (within the limits) and its rate: q_c + δ and δ / dt by the
        pre-shape law; by the paper law (which needs the measured angles ``q_actual``)
        q_c + ``rate`` δ dt, δ the step from ``q_actual``, within the lead of
        ``q_actual`` the module's docstring gives."""
        if self.config.law == "preshape":
            delta = self.step(q_command, q_blend)
            return np.clip(q_command + delta, self.lower, self.upper), delta / self.period
        if q_actual is None:
            raise ValueError("the paper law closes from the measured angles: give q_actual")
        q_actual = np.clip(np.asarray(q_actual, dtype=float), self.lower, self.upper)
        rate = self.config.rate * self.step(q_actual, q_blend, bounded=False)
        rate = np.clip(rate, -self._max_step / self.period, self._max_step / self.period)
        lead = self._squeeze + self._max_step
        q_next = np.clip(q_command + rate * self.period, q_actual - lead, q_actual + lead)
        q_next = np.clip(q_next, self.lower, self.upper)
        return q_next, (q_next - q_command) / self.period


__all__ = ["FingerConfig", "FingerLaw"]
