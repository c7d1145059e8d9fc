"""Stereo perception (sec. 6): the rig's geometry and pinhole model, and segmentation.

The Drake rendering helpers (``add_stereo_rig``, ``render_stereo``) are in
:mod:`drake_grasp.perception.render`, which imports pydrake.
"""

from .estimation import EstimatorConfig, PoseEstimate, PoseEstimator
from .estimation.hand import HandPoseEstimator
from .motion_filter import MotionFilterConfig, ObjectMotionFilter
from .rig import RENDER_OFFSET, StereoRigParams
from .segmentation import segment_by_color, segment_by_label

__all__ = ["StereoRigParams", "RENDER_OFFSET", "segment_by_label", "segment_by_color",
           "PoseEstimator", "HandPoseEstimator", "PoseEstimate", "EstimatorConfig",
           "MotionFilterConfig", "ObjectMotionFilter"]
