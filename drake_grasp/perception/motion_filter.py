"""The object's motion from its pose estimates: a constant-velocity Kalman filter over its
position and orientation, which predicts where a moving object (pushed, on a conveyor)
will be, so that the servo intercepts it instead of chasing the last estimate.

The state is x = (p, θ, v, ω) (12,): the position p (m, world) of the object's frame and
its orientation as the rotation vector θ (rad, world) from a reference rotation R_ref,
with their rates v (m/s) and ω (rad/s). Between estimates x moves at constant rates,
disturbed by white accelerations (``acceleration_noise``, ``angular_acceleration_noise``);
an estimate measures (p, θ) with a standard deviation of ``position_noise`` and
``angle_noise`` divided by the square root of its confidence. After each estimate the
reference absorbs θ (R_ref ← exp(θ) R_ref, θ ← 0), so θ stays small. An estimate farther
than ``reset_distance`` or ``reset_angle`` from the prediction (the object was knocked,
or the estimator switched to another pose of a symmetric object) restarts the filter at
it, at rest.
"""

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ..fields import check, number


@dataclass
class MotionFilterConfig:
    """The object's motion filter (:class:`ObjectMotionFilter`)."""

    #: Whether the loop uses the filter's prediction: false gives the controllers the
    #: estimate as it is, at rest (the filter still runs, for the logs).
    predict: bool = True
    #: White acceleration (m/s², per √Hz) and angular acceleration (rad/s², per √Hz)
    #: that the constant-velocity model allows. Larger follows a change of speed sooner
    #: and averages the estimates less (estimates 1 mm apart at 15 Hz, a frame ahead:
    #: 0.005 predicts a still object within 0.95 mm on average, 0.05 within 1.92 mm,
    #: worse than the estimates' 1.57 mm; a 3 cm/s belt's start is followed within 3 mm
    #: 0.4 s after it by 0.005 and within 1.6 mm by 0.05).
    acceleration_noise: float = number(0.005, low=0.0, low_open=True, high=100.0,
                                       unit="m/s²")
    angular_acceleration_noise: float = number(0.02, low=0.0, low_open=True, high=1000.0,
                                               unit="rad/s²")
    #: Standard deviations of an estimate of confidence 1: position (m) and angle (rad).
    position_noise: float = number(0.001, low=0.0, low_open=True, high=0.1, unit="m")
    angle_noise: float = number(float(np.radians(0.5)), low=0.0, low_open=True, high=1.0,
                                unit="rad")
    #: An estimate this far (m, rad) from the prediction restarts the filter at it.
    reset_distance: float = number(0.03, low=0.0, low_open=True, high=1.0, unit="m")
    reset_angle: float = number(0.35, low=0.0, low_open=True, high=float(np.pi), unit="rad")


class ObjectMotionFilter:
    """The constant-velocity filter of the module docstring.

    Examples
    --------
    >>> T = np.eye(4)
    >>> motion = ObjectMotionFilter(MotionFilterConfig())
    >>> for k in range(30):                        # 3 cm/s along x, an estimate at 15 Hz
    ...     T[0, 3] = 0.03 * k / 15
    ...     _ = motion.update(k / 15, T, confidence=1.0)
    >>> np.round(motion.velocity(), 3).tolist()[:3]
    [0.03, 0.0, 0.0]
    >>> round(float(motion.predict(2.0)[0, 3]), 3)  # 1/15 s after the last estimate
    0.06
    """

    def __init__(self, config: MotionFilterConfig) -> None:
        self.config = check(config, "prediction")
        self.time: float | None = None
        self.mean = np.zeros(12)
        self.covariance = np.zeros((12, 12))
        self.R_ref = np.eye(3)

    def copy(self) -> "ObjectMotionFilter":
        """An independent copy (the systems' state is never changed in place)."""
        out = ObjectMotionFilter.__new__(ObjectMotionFilter)
        out.config, out.time = self.config, self.time
        out.mean, out.covariance, out.R_ref = (self.mean.copy(), self.covariance.copy(),
                                               self.R_ref.copy())
        return out

    @property
    def started(self) -> bool:
        """Whether the filter has had an estimate."""
        return self.time is not None

    def _restart(self, time: float, T_WO: np.ndarray, variance: np.ndarray) -> None:
        self.time = float(time)
        self.R_ref = T_WO[:3, :3].copy()
        self.mean = np.r_[T_WO[:3, 3], np.zeros(9)]
        # At rest, as sure of the rates as an object on a table is still: 0.1 m/s, 1 rad/s.
        self.covariance = np.diag(np.r_[variance, np.full(3, 0.1 ** 2), np.full(3, 1.0)])

    def _transition(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """F and Q of the constant-velocity model over dt s."""
        F = np.eye(12)
        F[:6, 6:] = dt * np.eye(6)
        q = np.r_[np.full(3, self.config.acceleration_noise ** 2),
                  np.full(3, self.config.angular_acceleration_noise ** 2)]
        Q = np.zeros((12, 12))
        Q[:6, :6] = np.diag(q * dt ** 3 / 3)
        Q[:6, 6:] = Q[6:, :6] = np.diag(q * dt ** 2 / 2)
        Q[6:, 6:] = np.diag(q * dt)
        return F, Q

    def update(self, time: float, T_WO: np.ndarray, confidence: float) -> bool:
        """Take an estimate T_WO (4x4) of the object taken at ``time`` (s), of
        ``confidence`` in (0, 1]; returns False if it restarted the filter."""
        T_WO = np.asarray(T_WO, dtype=float)
        config = self.config
        scale = 1.0 / max(float(confidence), 0.05)
        variance = scale * np.r_[np.full(3, config.position_noise ** 2),
                                 np.full(3, config.angle_noise ** 2)]
        if self.time is None or time <= self.time:
            self._restart(time, T_WO, variance)
            return False
        F, Q = self._transition(time - self.time)
        mean, covariance = F @ self.mean, F @ self.covariance @ F.T + Q
        R_predicted = _turn(mean[3:6]) @ self.R_ref
        innovation = np.r_[T_WO[:3, 3] - mean[:3],
                           Rotation.from_matrix(T_WO[:3, :3] @ R_predicted.T).as_rotvec()]
        if (np.linalg.norm(innovation[:3]) > config.reset_distance
                or np.linalg.norm(innovation[3:]) > config.reset_angle):
            self._restart(time, T_WO, variance)
            return False
        S = covariance[:6, :6] + np.diag(variance)
        gain = np.linalg.solve(S, covariance[:6, :]).T                       # (12, 6)
        correction = gain @ innovation
        mean = mean + np.r_[correction[:3], np.zeros(3), correction[6:]]
        self.R_ref = _turn(correction[3:6]) @ R_predicted
        self.mean = mean
        self.mean[3:6] = 0.0
        covariance = covariance - gain @ covariance[:6, :]
        self.covariance = 0.5 * (covariance + covariance.T)
        self.time = float(time)
        return True

    def velocity(self) -> np.ndarray:
        """(v, ω) (6,): the object's estimated velocity (m/s) and angular velocity (rad/s,
        world); zeros before the first estimate."""
        return self.mean[6:].copy()

    def predict(self, time: float) -> np.ndarray:
        """T_WO (4x4) predicted at ``time`` (s) by the constant rates; the identity
        before the first estimate."""
        T = np.eye(4)
        if self.time is None:
            return T
        dt = max(float(time) - self.time, 0.0)
        T[:3, 3] = self.mean[:3] + dt * self.mean[6:9]
        T[:3, :3] = _turn(self.mean[3:6] + dt * self.mean[9:12]) @ self.R_ref
        return T


def _turn(rotation: np.ndarray) -> np.ndarray:
    """The 3x3 matrix of a rotation vector (rad)."""
    return Rotation.from_rotvec(rotation).as_matrix()


__all__ = ["MotionFilterConfig", "ObjectMotionFilter"]
