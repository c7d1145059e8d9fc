"""Drake LeafSystems, one per module, thin wrappers over the math packages."""

from .cga_pose_estimator import CAMERA_RATE, CgaPoseEstimator
from .exponential_blend_controller import ExponentialBlendController
from .grasp_target_lookup import ANGLE_SCALE, POSITION_SCALE, GraspTargetLookup, pose_error

__all__ = ["CgaPoseEstimator", "CAMERA_RATE", "ExponentialBlendController",
           "GraspTargetLookup", "pose_error", "POSITION_SCALE", "ANGLE_SCALE"]
