"""Stereo pose estimation of a known object (sec. 6), in parts a reader can hold:
:mod:`.config` (every tuning value), :mod:`.views` (the cameras' masks and the pinhole
model), :mod:`.residuals` (the outline residuals and their Jacobian), :mod:`.solver`
(Levenberg-Marquardt in motors), :mod:`.cold_start` (hypotheses from the masks),
:mod:`.assessment` (confidence and verdict), :mod:`.estimator` (the public call) and
:mod:`.hand` (the same fit of the hand, at its measured joint angles)."""

from .assessment import PoseEstimate
from .config import EstimatorConfig
from .estimator import PoseEstimator

__all__ = ["PoseEstimator", "PoseEstimate", "EstimatorConfig"]
