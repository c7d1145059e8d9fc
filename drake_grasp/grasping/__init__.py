"""Grasp styles 1-3 on parametric surfaces (section 7 of the paper, eqs. 43-51) and their
quality (force closure, Ferrari-Canny epsilon, wrench-space volume)."""

from .candidates import GraspCandidate, GraspPlan, ObjectModel, PalmContact
from .planner import object_model, plan_grasps, support_plane
from .quality import FRICTION_EDGES, GraspQuality, contact_wrenches, grasp_quality
from .reach import HandReach, hand_reach
from .styles import refine_style1
from .catalog import TargetCatalog, build_target_catalog
from .target import GraspTarget, closed_form, solve_target

__all__ = ["plan_grasps", "object_model", "support_plane", "GraspCandidate", "GraspPlan",
           "PalmContact",
           "ObjectModel", "GraspQuality", "grasp_quality", "contact_wrenches",
           "FRICTION_EDGES", "HandReach", "hand_reach", "refine_style1", "GraspTarget",
           "solve_target", "closed_form", "TargetCatalog", "build_target_catalog"]
