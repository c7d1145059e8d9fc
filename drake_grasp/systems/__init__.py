"""Drake LeafSystems, one per module: each declares its ports, keeps their handles, and
makes one call into the math or the policy (:mod:`drake_grasp.policy`)."""

from .body_pose import BodyPose
from .cga_hand_estimator import CgaHandEstimator
from .cga_pose_estimator import CgaPoseEstimator
from .exponential_blend_controller import ExponentialBlendController
from .grasp_sequencer import GraspSequencer
from .grasp_target_lookup import GraspTargetLookup
from .hold_test_force import HoldTestForce
from .image_noise import ImageNoise
from .torque_switch import TorqueSwitch, add_torque_switch

__all__ = ["BodyPose", "CgaHandEstimator", "CgaPoseEstimator", "ExponentialBlendController",
           "GraspSequencer", "GraspTargetLookup", "HoldTestForce", "ImageNoise", "TorqueSwitch",
           "add_torque_switch"]
