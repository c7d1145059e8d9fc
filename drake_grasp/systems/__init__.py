"""Drake LeafSystems, one per module: each declares its ports, keeps their handles, and
makes one call into the math or the policy (:mod:`drake_grasp.policy`)."""

from .body_pose import BodyPose
from .cga_hand_estimator import CgaHandEstimator
from .cga_pose_estimator import CgaPoseEstimator
from .exponential_blend_controller import ExponentialBlendController
from .grasp_sequencer import GraspSequencer
from .grasp_target_lookup import GraspTargetLookup
from .hold_test_force import HoldTestForce
from .horizon_visualizer import HorizonVisualizer
from .image_noise import ImageNoise
from .object_contacts import ObjectContacts
from .object_motion import ObjectMotion
from .push_force import PushForce
from .torque_switch import TorqueSwitch, add_torque_switch

__all__ = ["BodyPose", "CgaHandEstimator", "CgaPoseEstimator", "ExponentialBlendController",
           "GraspSequencer", "GraspTargetLookup", "HoldTestForce", "HorizonVisualizer",
           "ImageNoise", "ObjectContacts", "ObjectMotion", "PushForce", "TorqueSwitch",
           "add_torque_switch"]
