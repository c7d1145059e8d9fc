"""Every tuning value of the stereo pose estimator, in one place: the model, the fit,
the cold start and the verdict. The scenario's ``estimator:`` section is this config."""

from dataclasses import dataclass

import numpy as np

from ...fields import choice, number


@dataclass
class EstimatorConfig:
    """How the object's pose is estimated from the stereo pair (sec. 6).

    The ranges below are checked by :func:`drake_grasp.fields.check` (the scenario does
    it before anything is built); the values are those the benchmarks measured.
    """

    # ---- masks (CgaPoseEstimator) ----------------------------------------------------------
    #: How the images become the object's masks: its body's label in the label images
    #: (simulation's ground truth), or its colour in the colour images.
    segmentation: str = choice("label", ("label", "color"))
    #: Smallest piece (px) of a colour mask kept when occluders (the hand) may cut it.
    min_piece_area: int = number(30, low=1, integer=True, unit="px")

    # ---- the model -------------------------------------------------------------------------
    #: Mesh resolution of the model (``object_sdf``'s, so the model is what renders).
    resolution: int = number(48, low=8, high=256, integer=True)
    #: Distance (m) between outline samples along the model's edges.
    spacing: float = number(0.002, low=1e-4, high=0.02, unit="m")
    #: Outline samples kept per camera in the coarse refinement of a hypothesis.
    coarse_samples: int = number(80, low=10, integer=True)

    # ---- the fit ---------------------------------------------------------------------------
    #: Residual (px) at which the Huber loss turns linear.
    huber_px: float = number(1.0, low=0.0, low_open=True, unit="px")
    #: The residual (px) charged to an outline sample that falls off the image.
    off_image_px: float = number(10.0, low=0.0, unit="px")
    #: Samples nearer than this to the image border are dropped (a mask cut by the
    #: border has a false outline there).
    border_px: float = number(2.0, low=0.0, unit="px")
    #: Pixels by which occluder masks grow before samples on them are dropped.
    occlusion_margin: int = number(3, low=0, high=50, integer=True, unit="px")
    #: Mask outline pixels farther than this (px) from every model sample are left out
    #: of the consistency residuals.
    consistency_reach: float = number(3.0, low=0.0, low_open=True, unit="px")
    #: Weight of a consistency residual against a model sample's.
    consistency_weight: float = number(10.0, low=0.0)
    #: Iterations between fresh nearest-sample searches of the consistency residuals and
    #: fresh outline tests of a non-convex model (in between, the last ones are reused).
    renewal: int = number(3, low=1, integer=True)
    #: Levenberg-Marquardt iterations of the final refinement.
    max_iterations: int = number(30, low=1, integer=True)
    #: Iterations of a tracked fit's final, full stage (its earlier stage has converged).
    polish_iterations: int = number(6, low=1, integer=True)
    #: A refinement stops when a step turns less than this (rad) and moves less (m) ...
    step_rad: float = number(2e-5, low=0.0, low_open=True, unit="rad")
    step_m: float = number(2e-6, low=0.0, low_open=True, unit="m")
    #: ... or after this many rejected steps in a row (each with ten times the damping),
    #: or after a step that lowers the cost by less than the fraction ``settled``.
    max_rejections: int = number(3, low=1, integer=True)
    settled: float = number(1e-7, low=0.0)

    # ---- the cold start and tracking ---------------------------------------------------------
    #: A tracked fit whose RMS residual (px) exceeds this is probed for a better minimum
    #: (a cold start always is); binary masks leave about 0.29 px (1/√12) at the truth.
    probe_rms_px: float = number(0.32, low=0.0, low_open=True, unit="px")
    #: A cold start's runner-up, another pose, with a cost within this factor of the best
    #: makes the view ambiguous (found = False).
    ambiguity: float = number(1.25, low=1.0)

    # ---- tracking on correspondence lines ------------------------------------------------
    #: How a prior pose is followed: ``lines``, on correspondence lines of the
    #: sparse-viewpoint model (:mod:`.lines`; a fit its verdict does not trust falls
    #: back to ``outline``), or ``outline``, the contour fit of the cold start.
    tracker: str = choice("lines", ("lines", "outline"))
    #: Viewing directions of the sparse-viewpoint model (cached on disk per object).
    viewpoints: int = number(2000, low=20, high=20000, integer=True)
    #: Outline points kept per viewpoint.
    viewpoint_points: int = number(200, low=20, high=2000, integer=True)
    #: Distance (m) from the object's centre of the virtual camera the viewpoints'
    #: outlines are computed from.
    viewpoint_distance: float = number(0.6, low=0.05, high=10.0, unit="m")
    #: Length (px) of a correspondence line either side of its point at the first scale.
    line_px: float = number(20.0, low=2.0, high=200.0, unit="px")
    #: Scales, the lines halving from one to the next.
    line_scales: int = number(3, low=1, high=6, integer=True)
    #: Most Gauss-Newton steps per coarse scale.
    line_iterations: int = number(4, low=1, high=50, integer=True)
    #: Most Gauss-Newton steps at the finest scale, where the mask's side joins the
    #: lines, and a view that pins a direction loosely converges slowly along it.
    line_polish_iterations: int = number(15, low=1, high=100, integer=True)
    #: A scale ends on a step that moves the outline points by less than this (px, RMS;
    #: doubled for each coarser scale).
    line_settle_px: float = number(0.005, low=0.0, low_open=True, unit="px")
    #: Lines whose RMS residual (px) exceeds this at the finest scale are probed for a
    #: better minimum (:meth:`.lines.LineTracker.probe`); at the truth they leave
    #: 0.20-0.26 px (p90) on binary masks.
    line_probe_px: float = number(0.28, low=0.0, low_open=True, unit="px")
    #: The masks' bias the lines fit with the pose (:class:`.lines.MaskBias`): ``none``;
    #: ``offset``, an offset (px) of both outlines along their normals and its fourfold
    #: anisotropy on the pixel lattice (a segmentation that grows or shrinks the
    #: object); ``shift``, the right mask's shift along u (a disparity error); or
    #: ``offset or shift``, each fitted and the better kept (one view cannot tell both
    #: at once from the object's distance).
    mask_bias: str = choice("none", ("none", "offset", "shift", "offset or shift"))
    #: The largest outline offset (px) the lines fit, and of its anisotropy.
    mask_offset_px: float = number(3.0, low=0.0, low_open=True, high=10.0, unit="px")
    #: The largest shift (px) of the right mask the lines fit.
    mask_shift_px: float = number(1.5, low=0.0, low_open=True, high=10.0, unit="px")

    #: Whether a tracked fit refused because the object is partly out of view or too
    #: occluded near its prior goes on to the contour fit and a cold start (they see no
    #: more of it; in the default grasp, a fifth of the frames, the hand round the object,
    #: cost a 0.25 s search each).
    search_hidden: bool = False

    # ---- the verdict ---------------------------------------------------------------------------
    #: Smallest mask (pixels) worth fitting.
    min_pixels: int = number(50, low=1, integer=True, unit="px")
    #: ``found`` needs at least this confidence.
    min_confidence: float = number(0.9, low=0.0, high=1.0)
    #: ``found`` needs at least this fraction of the outline inside both images.
    min_visible: float = number(0.6, low=0.0, high=1.0)
    #: ``found`` needs at most this fraction of the in-image outline hidden.
    max_occluded: float = number(0.6, low=0.0, high=1.0)
    #: Residual (px) that counts a sample as fitting, for the confidence.
    inlier_px: float = number(1.0, low=0.0, low_open=True, unit="px")
    #: A found estimate's RMS residual (px) must stay below this: fits to binary masks
    #: leave 0.22-0.26 px (measured over 120 label and colour cold starts), false minima
    #: more.
    max_rms_px: float = number(0.33, low=0.0, low_open=True, unit="px")
    #: A found estimate's predicted spread (rad, m) must stay below these; a view that
    #: pins the pose more loosely is degenerate (a frustum seen along its axis).
    max_spread_rad: float = number(float(np.radians(0.5)), low=0.0, low_open=True, unit="rad")
    max_spread_m: float = number(0.004, low=0.0, low_open=True, unit="m")


__all__ = ["EstimatorConfig"]
