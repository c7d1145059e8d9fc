"""The hand's pose from its pixels in both views: the object estimator's fit (sec. 6's
outline residuals, Levenberg-Marquardt in motors, the same verdict) applied to the
hand's own visual geometry at its measured joint angles
(:mod:`drake_grasp.perception.hand_model`).

The hand is never searched for: a robot knows roughly where its hand is. Each fit
starts from the prior the caller gives (the wrist's kinematic pose, corrected by the
last estimate that was found: :class:`~drake_grasp.systems.CgaHandEstimator`) and is
refined and judged as a tracked object's is. Its joints change as the fingers close, so
its silhouette model is rebuilt for each new configuration (about 2 ms).
"""

import numpy as np
from numpy.typing import ArrayLike

from ...cga import from_matrix
from ...fields import check
from ...hand import BarrettParams
from ...objects import Symmetry
from ..hand_model import HandGeometry, hand_geometry
from ..rig import StereoRigParams
from ..silhouette import SilhouetteModel
from .assessment import Assessor, PoseEstimate, not_found
from .config import EstimatorConfig
from .residuals import FitOptions, OutlineResiduals
from .solver import Solver
from .views import as_transform, checked_masks, views_of

#: Joint angles (rad) within which two configurations share a silhouette model.
JOINT_TOLERANCE = 1e-3


class HandPoseEstimator:
    """Stereo pose estimation of the hand (its palm frame H) from its two masks.

    Parameters
    ----------
    rig : StereoRigParams
        The rig as the estimator believes it (its calibration).
    config : EstimatorConfig, optional
        The object estimator's tuning values, used alike.
    params : BarrettParams
    """

    def __init__(self, rig: StereoRigParams, config: EstimatorConfig | None = None,
                 params: BarrettParams = BarrettParams()) -> None:
        self.config = check(config if config is not None else EstimatorConfig(), "estimator")
        self.rig = rig
        self.geometry: HandGeometry = hand_geometry(params)
        self._model: tuple[np.ndarray, SilhouetteModel] | None = None

    def model(self, joints: ArrayLike) -> SilhouetteModel:
        """The hand's silhouette model at ``joints`` (7,), rebuilt when a joint has moved
        more than :data:`JOINT_TOLERANCE` since the last one."""
        joints = np.asarray(joints, dtype=float)
        if self._model is None or np.abs(self._model[0] - joints).max() > JOINT_TOLERANCE:
            geometry = self.geometry
            self._model = (joints.copy(), SilhouetteModel.from_pieces(
                geometry.vertices(joints), geometry.triangles, geometry.pieces,
                self.config.spacing))
        return self._model[1]

    def estimate(self, left_mask: np.ndarray, right_mask: np.ndarray, joints: ArrayLike,
                 prior: ArrayLike, T_WR: ArrayLike | None = None,
                 occluders: tuple = (None, None)) -> PoseEstimate:
        """The hand's pose T_WH (the estimate's ``T_WO``) from its masks.

        Parameters
        ----------
        left_mask, right_mask : (h, w) bool arrays
            The hand's pixels in each camera.
        joints : (7,) array
            Its measured joint angles (spread, inner 1-3, outer 1-3).
        prior : (4, 4) array or RigidTransform
            Where the fit starts: the palm's expected pose in the world.
        T_WR : (4, 4) array or RigidTransform, optional
            The rig's pose; ``rig.T_WR`` by default.
        occluders : (left, right) of (h, w) bool arrays or None
            Pixels where something is in front of the hand (the object).
        """
        config = self.config
        T_WR = self.rig.T_WR if T_WR is None else as_transform(T_WR, "T_WR")
        prior = as_transform(prior, "prior")
        masks, hidden, empty = checked_masks(self.rig, (left_mask, right_mask), occluders,
                                             config.min_pixels, config.occlusion_margin,
                                             what="hand")
        if empty:
            return not_found(empty, prior)
        views = views_of(self.rig, masks, hidden, config.border_px)
        residuals = OutlineResiduals(self.model(joints), self.rig, config)
        solver = Solver(residuals, Symmetry("none"), config)
        start = from_matrix(np.linalg.inv(T_WR) @ prior)
        M, n, _ = solver.refine(start, views, config.max_iterations,
                                FitOptions(2 * config.coarse_samples))
        M, polish, fit = solver.refine(M, views, config.polish_iterations,
                                       FitOptions(consistency=True))
        return Assessor(residuals, solver, config).assess(M, fit, views, T_WR, n + polish)


__all__ = ["HandPoseEstimator", "JOINT_TOLERANCE"]
