"""CGA model-based stereo pose estimation (sec. 6 of the paper, made precise).

The object's known model is projected into both images and moved until its outline
lies on the segmented object's outline:

1. The contour generator of the object's visual mesh at the current pose is sampled
   (:class:`~drake_grasp.perception.silhouette.SilhouetteModel`) and projected into
   each camera with the pinhole model that matches Drake's images (:mod:`.views`).
2. Each sample's residual is the signed distance (px) of its projection to the mask's
   outline, with its analytic Jacobian (:mod:`.residuals`).
3. A Levenberg-Marquardt step on the Huber-weighted residuals gives a twist ξ, and the
   pose motor is updated in the algebra, M ← exp(-½ (ω I_e + v∧e∞)) M (eqs. 17-19;
   :mod:`.solver`).

Without a prior pose, hypotheses come from the masks and are refined coarse to fine
(:mod:`.cold_start`); a runner-up that is another pose with a cost within
``ambiguity`` of the best makes the view ambiguous. Step acceptance compares the two
poses on the same contour samples, since the contour generator of a mesh jumps from
edge to edge as the pose changes.

With a prior pose (tracking) the pose is first followed on correspondence lines of the
sparse-viewpoint model (:mod:`.lines`, ``tracker: lines``), coarse to fine, and judged
by the same verdict. A fit it does not trust, or ``tracker: outline``, goes to the
contour fit from the prior, which is probed along its weakest direction only when its
RMS residual exceeds ``probe_rms_px``; and that falls back to a cold start if it is not
found. A tracked fit refused because the object is partly out of view or too occluded
there is the answer (``search_hidden: false``, the default): a hand closed round the
object hides it from every fit alike. With ``mask_bias`` the lines also fit how the masks
are off (an outline offset, the right mask's shift; :class:`.lines.MaskBias`), and a cold
start's last poses are refitted so.

Samples that land on pixels hidden by something in front of the object (an
``occluder`` mask) or near the image border are left out. An object not in view, too
hidden, badly fitted, seen ambiguously, or from a view that pins its pose only loosely
gives ``found = False`` and a reason (:mod:`.assessment`). Every tuning value is in
:class:`~drake_grasp.perception.estimation.config.EstimatorConfig`.
"""

from dataclasses import replace
from functools import partial
from typing import Any

import numpy as np

from ...cga import Motor, from_matrix
from ...fields import check
from ...objects import ParametricSurface
from ..rig import StereoRigParams
from ..silhouette import SilhouetteModel
from ..viewpoints import cached_viewpoints
from .assessment import Assessor, PoseEstimate, not_found
from .cold_start import ColdStart
from .config import EstimatorConfig
from .lines import BIAS_MODELS, LineTracker
from .residuals import FitOptions, OutlineResiduals
from .solver import Solver
from .views import as_transform, checked_masks, views_of


class PoseEstimator:
    """Stereo pose estimation of a known object from its two masks.

    Parameters
    ----------
    obj : ParametricSurface
    rig : StereoRigParams
    config : EstimatorConfig, optional
        Every tuning value (the defaults are those the benchmarks measured).

    Example (the README has a whole one)::

        estimator = PoseEstimator(make_object("cylinder"), StereoRigParams())
        estimate = estimator.estimate(left_mask, right_mask)          # cold start
        estimate = estimator.estimate(left_mask, right_mask, initial=estimate)  # tracking
    """

    def __init__(self, obj: ParametricSurface, rig: StereoRigParams,
                 config: EstimatorConfig | None = None) -> None:
        self.config = check(config if config is not None else EstimatorConfig(), "estimator")
        self.obj = obj
        self.rig = rig
        self.model = SilhouetteModel(obj, self.config.resolution, self.config.spacing)
        self.residuals = OutlineResiduals(self.model, rig, self.config)
        self.solver = Solver(self.residuals, obj.symmetry, self.config)
        self.assessor = Assessor(self.residuals, self.solver, self.config)
        self.cold_start = ColdStart(self.solver, self.assessor, self.model, rig,
                                    obj.symmetry, self.config)
        self._lines: LineTracker | None = None
        if self.config.tracker == "lines":
            if not self.config.viewpoint_distance > self.model.radius:
                raise ValueError(f"estimator.viewpoint_distance must exceed the object's "
                                 f"radius ({self.model.radius:.3f} m); got "
                                 f"{self.config.viewpoint_distance}")

    @property
    def lines(self) -> LineTracker | None:
        """The correspondence-line tracker (``config.tracker == "lines"``; None for
        ``outline``). Its sparse-viewpoint model is built on first use, or read from the
        cache (:func:`~drake_grasp.perception.viewpoints.cached_viewpoints`)."""
        config = self.config
        if self._lines is None and config.tracker == "lines":
            viewpoints = cached_viewpoints(self.model, self.obj.name, config.viewpoints,
                                           config.viewpoint_points, config.viewpoint_distance)
            self._lines = LineTracker(self.model, viewpoints, self.rig, config,
                                      self.solver.hold_unseen)
        return self._lines

    def unseen(self, tracked: PoseEstimate) -> bool:
        """Whether a tracked fit was refused because too little of the object is seen
        near its prior (partly out of view, or too occluded: a hand round it), and
        ``search_hidden`` is off: another fit or a search sees no more of it, so none is
        made."""
        config = self.config
        return (not config.search_hidden
                and (tracked.visible_fraction < config.min_visible
                     or tracked.occluded_fraction > config.max_occluded))

    def estimate(self, left_mask: np.ndarray, right_mask: np.ndarray, initial: Any = None,
                 T_WR: Any = None, occluders: tuple = (None, None)) -> PoseEstimate:
        """Estimate the object's pose from its left and right masks.

        Parameters
        ----------
        left_mask, right_mask : (h, w) bool arrays
            The object's pixels in each camera (``segment_by_label`` or
            ``segment_by_color``).
        initial : (4, 4) array, RigidTransform or PoseEstimate, optional
            A prior pose of the object in the world (the previous estimate when
            tracking). The fit starts there and falls back to a cold start if it does
            not converge to a trusted pose.
        T_WR : (4, 4) array or RigidTransform, optional
            The rig's pose now (a moving rig); ``rig.T_WR`` by default.
        occluders : (left, right) of (h, w) bool arrays or None
            Pixels where something is in front of the object (a finger).

        Returns
        -------
        PoseEstimate
        """
        config = self.config
        T_WR = self.rig.T_WR if T_WR is None else as_transform(T_WR, "T_WR")
        masks, hidden, empty = checked_masks(self.rig, (left_mask, right_mask), occluders,
                                             config.min_pixels, config.occlusion_margin)
        if empty:
            return not_found(empty)

        iterations = 0
        best = None
        if initial is not None:
            prior = (initial.T_WO if isinstance(initial, PoseEstimate)
                     else as_transform(initial, "initial"))
            M = from_matrix(np.linalg.inv(T_WR) @ prior)
            if self.lines is not None:
                best = self.track_lines(M, masks, hidden, T_WR)
                iterations = best.iterations
                if best.found or self.unseen(best):
                    return best
        views = views_of(self.rig, masks, hidden, config.border_px)
        if initial is not None:
            M, n, _ = self.solver.refine(M, views, 10,
                                         FitOptions(2 * config.coarse_samples, outline=False))
            M, polish, fit = self.solver.refine(M, views, config.polish_iterations,
                                                FitOptions(consistency=True))
            iterations += n + polish
            if fit.visible and fit.rms > config.probe_rms_px:
                M, fit, n = self.solver.probe(M, fit, views)
                iterations += n
            best = self.assessor.assess(M, fit, views, T_WR, iterations)
            if best.found or self.unseen(best):
                return best
        starts, reason = self.cold_start.hypotheses(masks)
        if not starts:
            return best or not_found(reason)
        coarse = None
        refit = (partial(self.track_lines, masks=masks, hidden=hidden, T_WR=T_WR)
                 if self.lines is not None and config.mask_bias != "none" else None)
        for thorough in (False, True):                   # a hard view: search harder
            result, n, coarse = self.cold_start.search(starts, views, T_WR, thorough, coarse,
                                                       refit)
            iterations += n
            if best is None or (result.found, result.confidence) > (best.found,
                                                                     best.confidence):
                best = result
            if best.confidence >= config.min_confidence:
                break
        assert best is not None                          # the search ran at least once
        return replace(best, iterations=iterations)

    def track_lines(self, M: Motor, masks: list[np.ndarray], hidden: list[np.ndarray | None],
                    T_WR: np.ndarray) -> PoseEstimate:
        """The fit on correspondence lines from motor M (rig frame), judged, with each
        model of the masks' bias ``mask_bias`` names (:data:`.lines.BIAS_MODELS`): of two,
        the found one, or the one of smaller RMS residual. Its iterations are all the
        models' steps."""
        assert self.lines is not None
        best, steps = None, 0
        for biases in BIAS_MODELS[self.config.mask_bias]:
            tracked, fit, n = self.lines.track(M, masks, hidden, biases)
            steps += n
            estimate = self.assessor.assess_lines(tracked, fit, masks, hidden, T_WR, n)
            if best is None or ((estimate.found, -estimate.residual_px)
                                > (best.found, -best.residual_px)):
                best = estimate
        assert best is not None                          # every model has a fit
        return replace(best, iterations=steps)


__all__ = ["PoseEstimator"]
