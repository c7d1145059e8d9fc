"""Drake LeafSystems, one per module, thin wrappers over the math packages."""

from .grasp_target_lookup import ANGLE_SCALE, POSITION_SCALE, GraspTargetLookup, pose_error

__all__ = ["GraspTargetLookup", "pose_error", "POSITION_SCALE", "ANGLE_SCALE"]
