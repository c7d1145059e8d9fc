"""CGA model-based stereo pose estimation (sec. 6 of the paper, made precise).

The object's known model is projected into both images and moved until its outline
lies on the segmented object's outline:

1. The contour generator of the object's visual mesh at the current pose is sampled
   (:class:`~drake_grasp.perception.silhouette.SilhouetteModel`) and projected into
   each camera with the pinhole model that matches Drake's images.
2. Each sample's residual is the signed distance (px) of its projection to the mask's
   outline (:class:`~drake_grasp.perception.distance.SignedDistance`), with the
   analytic Jacobian ∂r/∂ξ = [P × a, a], a = (∂π/∂P)ᵀ ∇d, for a twist ξ = (ω, v)
   of the object in the rig frame.
3. A Levenberg-Marquardt step on the Huber-weighted residuals gives ξ, and the pose
   motor is updated in the algebra, M ← exp(-½ (ω I_e + v∧e∞)) M (eqs. 17-19).

Without a prior pose, hypotheses come from the masks: the triangulated centroid, and
the object's main axis along the left mask's major or minor principal line (three tilts
towards the camera each) or along the viewing ray, both ways round unless a symmetry
turns the axis over, with spins about it when the symmetry leaves them observable. All
are refined coarsely; the three best distinct poses are refined in full; the best is
then restarted from either side along the direction the fit pins least (shallow false
minima sit there, e.g. near caps seen edge-on) and the lowest cost is kept. A runner-up
that is another pose with a cost within ``AMBIGUITY`` of the best makes the view
ambiguous. Step acceptance compares the two poses on the same contour samples, since the
contour generator of a mesh jumps from edge to edge as the pose changes. With a prior
pose (tracking) the fit starts there, is probed the same way only when its RMS residual
exceeds ``PROBE_RMS_PX``, and falls back to a cold start if it is not found.

Samples that land on pixels hidden by something in front of the object (an
``occluder`` mask) or near the image border are left out. The estimate's
``confidence`` is the fraction of outline samples within ``inlier_px`` of the mask's
outline times a score of the fraction of the mask's outline pixels that the model's
outline leaves unexplained (1 up to 10%, 0 from 40%). An object not in view, too hidden, badly
fitted, seen ambiguously, or from a view that pins its pose only loosely (the fit's
predicted spread beyond ``MAX_SPREAD``) gives ``found = False`` and a reason.
"""

from dataclasses import dataclass, replace

import cv2
import numpy as np

from scipy.spatial import cKDTree

from ..cga import Motor, from_matrix, normalize_motor, to_matrix, twist_motor
from .distance import SignedDistance
from .silhouette import SilhouetteModel

#: Residual (px) at which the Huber loss turns linear.
HUBER_PX = 1.0
#: The residual (px) charged to an outline sample that falls off the image.
OFF_IMAGE_PX = 10.0
#: The refinement stops when a step turns less than this (rad) and moves less (m).
STEP_RAD, STEP_M = 2e-5, 2e-6
#: ... or after this many rejected steps in a row (each with ten times the damping),
#: or after a step that lowers the cost by less than the fraction SETTLED.
MAX_REJECTIONS, SETTLED = 3, 1e-7
#: A cold start's runner-up, another pose, with a cost within this factor of the best
#: makes the view ambiguous (found = False).
AMBIGUITY = 1.25
#: A tracked fit whose RMS residual (px) exceeds this is probed for a better minimum
#: (a cold start always is); binary masks leave about 0.29 px (1/√12) at the truth.
PROBE_RMS_PX = 0.32
#: Mask outline pixels farther than this (px) from every model sample are left out of
#: the consistency residuals.
CONSISTENCY_REACH = 3.0
#: Iterations of a tracked fit's final, full stage (its earlier stage has converged).
POLISH_ITERATIONS = 6
#: Iterations between fresh nearest-sample searches of the consistency residuals and
#: fresh outline tests of a non-convex model (in between, the last ones are reused).
RENEWAL = 3
#: Weight of a consistency residual against a model sample's.
CONSISTENCY_WEIGHT = 10.0
#: A found estimate's RMS residual (px) must stay below this: fits to binary masks leave
#: 0.22-0.26 px (measured over 120 label and colour cold starts), false minima more.
MAX_RMS_PX = 0.33
#: A found estimate's predicted spread (rad, m) must stay below these; a view that pins
#: the pose more loosely is degenerate (a frustum seen along its axis).
MAX_SPREAD = (np.radians(0.5), 0.004)
#: Outline samples kept per camera in the coarse refinement of a hypothesis.
COARSE_SAMPLES = 80


@dataclass(frozen=True)
class PoseEstimate:
    """The result of one stereo pose estimate.

    Attributes
    ----------
    X_WO : (4, 4) array
        The object's pose in the world (see :meth:`rigid_transform` for Drake's type).
    M_WO : Motor
        The same pose as a CGA motor.
    confidence : float
        In [0, 1]: inlier fraction times the mismatch score (module docstring).
    residual_px : float
        RMS distance (px) of the visible outline samples to the mask outlines.
    iterations : int
        Levenberg-Marquardt iterations, all hypotheses included.
    found : bool
        Whether the estimate can be trusted (confidence and visibility thresholds).
    reason : str
        Why ``found`` is False ("" when it is True).
    visible_fraction : float
        Fraction of the model's outline samples that fall inside both images.
    occluded_fraction : float
        Fraction of the in-image samples hidden by occluders.
    mismatch : float
        The fraction of the masks' outline pixels the model's outline does not explain
        (:meth:`PoseEstimator._mismatch`): a few per cent for a good fit.
    rotation_sd, translation_sd : float
        The predicted 1σ spread of the estimate (rad, m; largest over directions, about
        the object's centre) from the fit's Gauss-Newton covariance with the 1/√12 px
        of a binary outline per sample (samples share pixels, so it is a rough guide).
    """

    X_WO: np.ndarray
    M_WO: Motor
    confidence: float
    residual_px: float
    iterations: int
    found: bool
    reason: str = ""
    visible_fraction: float = 0.0
    occluded_fraction: float = 0.0
    mismatch: float = np.inf
    rotation_sd: float = np.inf
    translation_sd: float = np.inf

    def rigid_transform(self):
        """X_WO as a pydrake RigidTransform."""
        from pydrake.math import RigidTransform

        return RigidTransform(self.X_WO)


def _not_found(reason, X_WO=None):
    X_WO = np.eye(4) if X_WO is None else X_WO
    return PoseEstimate(X_WO, from_matrix(X_WO), 0.0, np.inf, 0, False, reason)


@dataclass
class _View:
    """One camera's data for the fit."""

    offset: float                     # the camera's x in the rig frame (0 or baseline)
    mask: np.ndarray
    distance: SignedDistance
    hidden: np.ndarray                # occluders, dilated, or None
    outline_pixels: np.ndarray        # (K, 2) (u, v) of pixels next to the mask's outline
    outline_sides: np.ndarray         # (K,) +1 for those inside the mask, -1 outside


def _make_view(offset, mask, hidden, border):
    """A camera's view: the mask, its signed distance and its outline pixels (those
    with a 4-neighbour on the other side), less hidden ones and those near the border."""
    distance = SignedDistance(mask)
    u0, v0, u1, v1 = distance.bbox
    u0, v0 = max(u0 - 1, 0), max(v0 - 1, 0)
    window = mask[v0:v1 + 2, u0:u1 + 2]
    cross = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))
    m = window.astype(np.uint8)
    inner = window & ~cv2.erode(m, cross, borderType=cv2.BORDER_REPLICATE).astype(bool)
    outer = cv2.dilate(m, cross).astype(bool) & ~window
    v, u = np.nonzero(inner | outer)
    u, v = u + u0, v + v0
    keep = ((u >= border) & (v >= border) & (u <= mask.shape[1] - 1 - border)
            & (v <= mask.shape[0] - 1 - border))
    if hidden is not None:
        keep &= ~hidden[v, u]
    u, v = u[keep], v[keep]
    return _View(offset, mask, distance, hidden, np.stack([u, v], axis=1).astype(float),
                 np.where(mask[v, u], 1.0, -1.0))


@dataclass
class _Fit:
    """Residuals and Jacobian of the model at one pose."""

    residuals: np.ndarray             # the model samples' signed distances (px)
    errors: np.ndarray                # what is minimised: those and any consistency terms
    jacobian: np.ndarray              # of ``errors``
    cost: float
    visible: int
    off_image: int
    occluded: int
    #: ([per camera (samples, front) used], [per camera consistency (pixel, sample id)
    #: pairs or None]): what a ``frozen`` evaluation reuses.
    samples: tuple
    interior: list = None             # per camera, edges the outline test rejected


class PoseEstimator:
    """Stereo pose estimation of a known object from its two masks.

    Parameters
    ----------
    obj : ParametricSurface
    rig : StereoRigParams
    resolution : int
        Mesh resolution of the model (``object_sdf``'s, so the model is what renders).
    spacing : float
        Distance (m) between outline samples along the model's edges.
    min_pixels : int
        Smallest mask (pixels) worth fitting.
    min_confidence : float
        ``found`` needs at least this confidence.
    min_visible : float
        ``found`` needs at least this fraction of the outline inside both images.
    max_occluded : float
        ``found`` needs at most this fraction of the in-image outline hidden.
    inlier_px : float
        Residual (px) that counts a sample as fitting, for the confidence.
    occlusion_margin : int
        Pixels by which occluder masks grow before samples on them are dropped.
    border_px : float
        Samples nearer than this to the image border are dropped (a mask cut by the
        border has a false outline there).
    max_iterations : int
        Levenberg-Marquardt iterations of the final refinement.

    Example (the README has a whole one)::

        estimator = PoseEstimator(make_object("cylinder"), StereoRigParams())
        estimate = estimator.estimate(left_mask, right_mask)          # cold start
        estimate = estimator.estimate(left_mask, right_mask, initial=estimate)  # tracking
    """

    def __init__(self, obj, rig, resolution=48, spacing=0.002, min_pixels=50,
                 min_confidence=0.9, min_visible=0.6, max_occluded=0.6, inlier_px=1.0,
                 occlusion_margin=3, border_px=2.0, max_iterations=30):
        for name, value in (("min_confidence", min_confidence), ("min_visible", min_visible),
                            ("max_occluded", max_occluded)):
            if not 0 <= value <= 1:
                raise ValueError(f"{name} must lie in [0, 1]; got {value!r}")
        if not inlier_px > 0:
            raise ValueError(f"inlier_px must be > 0; got {inlier_px!r}")
        if not border_px >= 0:
            raise ValueError(f"border_px must be >= 0; got {border_px!r}")
        for name, value, low in (("occlusion_margin", occlusion_margin, 0),
                                 ("max_iterations", max_iterations, 1),
                                 ("min_pixels", min_pixels, 1)):
            if not (value >= low and int(value) == value):
                raise ValueError(f"{name} must be an integer >= {low}; got {value!r}")
        self.obj = obj
        self.rig = rig
        self.model = SilhouetteModel(obj, resolution, spacing)
        self.min_pixels = int(min_pixels)
        self.min_confidence = float(min_confidence)
        self.min_visible = float(min_visible)
        self.max_occluded = float(max_occluded)
        self.inlier_px = float(inlier_px)
        self.occlusion_margin = int(occlusion_margin)
        self.border_px = float(border_px)
        self.max_iterations = int(max_iterations)
        self._hypotheses_rotations = _spin_hypotheses(obj, self.model)

    # ---- the public call ------------------------------------------------------------
    def estimate(self, left_mask, right_mask, initial=None, X_WR=None, occluders=(None, None)):
        """Estimate the object's pose from its left and right masks.

        Parameters
        ----------
        left_mask, right_mask : (h, w) bool arrays
            The object's pixels in each camera (``segment_by_label`` or
            ``segment_by_color``).
        initial : (4, 4) array, RigidTransform or PoseEstimate, optional
            A prior X_WO (the previous estimate when tracking). The fit starts there
            and falls back to a cold start if it does not converge to a trusted pose.
        X_WR : (4, 4) array or RigidTransform, optional
            The rig's pose now (a moving rig); ``rig.X_WR`` by default.
        occluders : (left, right) of (h, w) bool arrays or None
            Pixels where something is in front of the object (a finger).

        Returns
        -------
        PoseEstimate
        """
        X_WR = self.rig.X_WR if X_WR is None else _matrix(X_WR, "X_WR")
        if not (isinstance(occluders, (tuple, list)) and len(occluders) == 2):
            raise ValueError("occluders must be a (left, right) pair of masks or Nones; got "
                             f"{type(occluders).__name__}")
        masks = [self._check_mask(m, side) for m, side in ((left_mask, "left"),
                                                           (right_mask, "right"))]
        hidden = [self._check_occluder(o, side) for o, side in zip(occluders, ("left", "right"))]
        counts = [int(np.count_nonzero(m)) for m in masks]
        for count, side in zip(counts, ("left", "right")):
            if count < self.min_pixels:
                return _not_found(f"no object in the {side} mask ({count} pixels < "
                                  f"{self.min_pixels})")
        views = [_make_view(offset, mask, hide, self.border_px)
                 for offset, mask, hide in zip((0.0, self.rig.baseline), masks, hidden)]

        iterations = 0
        best = None
        if initial is not None:
            prior = initial.X_WO if isinstance(initial, PoseEstimate) else _matrix(initial,
                                                                                 "initial")
            M, n, _ = self._refine(from_matrix(np.linalg.inv(X_WR) @ prior), views, 10,
                                   2 * COARSE_SAMPLES, outline=False)
            M, polish, fit = self._refine(M, views, POLISH_ITERATIONS, None,
                                          consistency=True)
            iterations += n + polish
            if fit.visible and np.sqrt(np.mean(fit.residuals**2)) > PROBE_RMS_PX:
                M, fit, n = self._probe(M, fit, views)
                iterations += n
            best = self._assess(M, fit, views, X_WR, iterations)
            if best.found:
                return best
        starts, reason = self._hypotheses(masks)
        if not starts:
            return best or _not_found(reason)
        coarse = None
        for thorough in (False, True):                   # a hard view: search harder
            result, n, coarse = self._cold_start(starts, views, X_WR, thorough, coarse)
            iterations += n
            if best is None or (result.found, result.confidence) > (best.found,
                                                                     best.confidence):
                best = result
            if best.confidence >= self.min_confidence:
                break
        return replace(best, iterations=iterations)

    def _cold_start(self, starts, views, X_WR, thorough, coarse=None):
        """The best pose from the starting motors, coarse to fine. Returns (PoseEstimate,
        iterations, coarse): ``coarse``, the first stage's (cost, motor) pairs, can be
        passed back in to skip that stage.

        Every start: a few Gauss-Newton steps on few samples, without the outline test of
        non-convex models. The six best distinct poses (all of them if ``thorough``):
        more steps on more samples (checked steps if ``thorough``). The three best
        distinct ones: to convergence on more samples again, with the outline test. The
        best two of those, distinct: in full, with the consistency terms (the first also
        probed), and for an axial object without a turn-over symmetry the best turned
        end over end (:meth:`_mirror`). The lowest cost wins; the other makes the view ambiguous if it is another
        pose that also fits confidently, with a cost within ``AMBIGUITY`` of the winner's
        (a bottle seen end-on: top or bottom?).
        """
        iterations = 0
        scored = coarse
        if scored is None:
            scored = []
            for M in starts:
                M, n, fit = self._refine(M, views, 4, COARSE_SAMPLES // 2, outline=False,
                                         checked=False)
                iterations += n
                scored.append((fit.cost, M))
        rescored = []
        for M in self._distinct(scored, len(starts) if thorough else 6, 20.0, 0.02):
            M, n, fit = self._refine(M, views, 6, COARSE_SAMPLES, outline=False,
                                     checked=thorough)
            iterations += n
            rescored.append((fit.cost, M))
        finals = []
        for M in self._distinct(rescored, 3, 20.0, 0.02):
            M, n, fit = self._refine(M, views, self.max_iterations if thorough else 10,
                                     2 * COARSE_SAMPLES)
            iterations += n
            finals.append((fit.cost, M))
        refined = []
        for rank, M in enumerate(self._distinct(finals, 2, 1.0, 0.002)):
            M, n, fit = self._refine(M, views, self.max_iterations, None, consistency=True)
            iterations += n
            if rank == 0:
                M, fit, probes = self._probe(M, fit, views)
                iterations += probes
            refined.append((fit.cost, M, fit))
        mirror = self._mirror(min(refined, key=lambda item: item[0])[1])
        if mirror is not None:                  # the other end towards the cameras
            M, n, fit = self._refine(mirror, views, self.max_iterations, None,
                                     consistency=True)
            iterations += n
            refined.append((fit.cost, M, fit))
        refined.sort(key=lambda item: item[0])
        refined = [item for k, item in enumerate(refined)
                   if not any(self._same_pose(item[1], other[1]) for other in refined[:k])]
        cost, M, fit = refined[0]
        result = self._assess(M, fit, views, X_WR, iterations)
        if result.found and len(refined) > 1 and refined[1][0] <= AMBIGUITY * cost \
                and not self._same_pose(refined[1][1], M):
            other = self._assess(refined[1][1], refined[1][2], views, X_WR, iterations)
            if other.found:
                angle, distance = self.obj.symmetry.pose_error(other.X_WO, result.X_WO)
                result = replace(result, found=False, reason=(
                    f"ambiguous view: a pose {np.degrees(angle):.0f} deg and "
                    f"{1e3 * distance:.0f} mm away fits as well (cost ratio "
                    f"{refined[1][0] / cost:.2f}, confidence {other.confidence:.2f})"))
        return result, iterations, scored

    # ---- input checks ---------------------------------------------------------------
    def _check_mask(self, mask, side):
        mask = np.asarray(mask)
        if mask.shape != (self.rig.height, self.rig.width):
            raise ValueError(f"the {side} mask must be ({self.rig.height}, {self.rig.width}) "
                             f"like the rig's images; got {mask.shape}")
        if mask.dtype != bool:
            values = np.unique(mask)
            if not np.all(np.isin(values, (0, 1))):
                raise ValueError(f"the {side} mask must be boolean (or 0/1); it holds "
                                 f"{values[:4].tolist()}...: a label image needs "
                                 "segment_by_label first")
        return mask.astype(bool)

    def _check_occluder(self, occluder, side):
        if occluder is None:
            return None
        occluder = self._check_mask(occluder, f"{side} occluder")
        if self.occlusion_margin:
            size = 2 * self.occlusion_margin + 1
            kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))
            occluder = cv2.dilate(occluder.astype(np.uint8), kernel).astype(bool)
        return occluder

    # ---- the model at a pose ----------------------------------------------------------
    def _project(self, points_R, offset):
        """Pixels (N, 2), depths (N,) and the pinhole Jacobian rows of rig-frame points."""
        local = points_R - [offset, 0.0, 0.0]
        z = local[:, 2]
        f = self.rig.focal
        cx, cy = self.rig.principal_point
        uv = np.stack([f * local[:, 0] / z + cx, f * local[:, 1] / z + cy], axis=1)
        return uv, local, z

    def _evaluate(self, M, views, stride, jacobian=True, frozen=None, outline=True,
                  consistency=False, reuse=None):
        """The outline residuals of the model at pose M (object in the rig frame).

        ``stride``: at most this many contour samples per camera (all if None).
        ``outline``: whether to run the outline test of non-convex models (the first,
        coarse stage skips it). ``frozen``: the contour samples per camera of an earlier
        fit, to reuse instead of the contour at M, so that two poses are compared on
        one smooth function (the contour itself jumps from edge to edge of the mesh).
        ``consistency``: add the mask-side residuals (:meth:`_consistency`), whose
        pixel-sample pairs a frozen evaluation reuses too (``frozen`` is a fit's
        ``samples``). ``reuse``: an earlier fit whose pixel-sample pairs and interior
        edges (those the outline test rejected) a fresh evaluation takes instead of
        searching and testing again.
        """
        T = to_matrix(M)
        R, t = T[:3, :3], T[:3, 3]
        w, h = self.rig.width, self.rig.height
        residuals, errors, jacobians, used, found_pairs = [], [], [], [], []
        visible = off_image = occluded = 0
        pairs = None if reuse is None else reuse.samples[1]
        if frozen is not None:
            frozen, pairs = frozen
        interior = []
        for k, view in enumerate(views):
            def project(points_O, offset=view.offset):
                return self._project(points_O @ R.T + t, offset)[0]

            if frozen is not None:
                samples, front = frozen[k]
                points = self.model.points[samples] @ R.T + t
                uv, local, z = self._project(points, view.offset)
            else:
                samples, front = self.model.contour(R.T @ ([view.offset, 0.0, 0.0] - t))
                if stride is not None and len(samples) > stride:
                    pick = np.linspace(0, len(samples) - 1, stride).astype(int)
                    samples, front = samples[pick], front[pick]
                points = self.model.points[samples] @ R.T + t
                uv, local, z = self._project(points, view.offset)
                if not self.model.convex and outline:
                    edges = self.model.sample_edges[samples]
                    if reuse is not None and reuse.interior is not None:
                        keep = ~np.isin(edges, reuse.interior[k])
                    else:
                        keep = self.model.outline(samples, front, uv, project, (h, w))
                    interior.append(np.unique(edges[~keep]))
                    samples, front = samples[keep], front[keep]
                    points, uv, local, z = points[keep], uv[keep], local[keep], z[keep]
            used.append((samples, front))
            b = self.border_px
            inside = ((z > 1e-3) & (uv[:, 0] >= b) & (uv[:, 1] >= b) & (uv[:, 0] <= w - 1 - b)
                      & (uv[:, 1] <= h - 1 - b))
            off_image += int(np.count_nonzero(~inside))
            if view.hidden is not None:
                pixel = np.round(uv[inside]).astype(int)
                hidden = np.zeros(len(uv), dtype=bool)
                hidden[np.flatnonzero(inside)] = view.hidden[pixel[:, 1], pixel[:, 0]]
                occluded += int(np.count_nonzero(hidden))
                inside &= ~hidden
            samples, front = samples[inside], front[inside]
            points, uv, local, z = points[inside], uv[inside], local[inside], z[inside]
            value, gradient = view.distance.sample(uv)
            residuals.append(value)
            errors.append(value)
            visible += len(value)
            if jacobian:
                jacobians.append(self._pixel_jacobian(gradient, points, local, z))
            if consistency and len(uv) >= 3:
                normals = self.model.image_normals(samples, front, project)
                error, rows, pair = self._consistency(
                    view, samples, uv, normals, points, local, z, jacobian,
                    None if pairs is None else pairs[k])
                found_pairs.append(pair)
                errors.append(error)
                if jacobian:
                    jacobians.append(rows)
            else:
                found_pairs.append(None)
        r = np.concatenate(residuals)
        e = np.concatenate(errors)
        J = np.concatenate(jacobians) if jacobian else None
        total = visible + off_image
        cost = ((np.sum(_huber(e)) + off_image * _huber(np.array([OFF_IMAGE_PX]))[0])
                / max(total, 1)) if total else np.inf
        return _Fit(r, e, J, cost, visible, off_image, occluded, (used, found_pairs),
                    interior if len(interior) == len(views) else None)

    def _pixel_jacobian(self, direction, points, local, z):
        """Rows (N, 6) of d(direction · uv)/dξ for rig-frame points seen at depth z: the
        pinhole Jacobian along a pixel direction (N, 2), times [P × a, a]."""
        f = self.rig.focal
        a = np.stack([direction[:, 0] * f / z, direction[:, 1] * f / z,
                      -(direction[:, 0] * local[:, 0] + direction[:, 1] * local[:, 1])
                      * f / z**2], axis=1)
        return np.concatenate([_cross(points, a), a], axis=1)

    def _consistency(self, view, samples, uv, normals, points, local, z, jacobian,
                     pairs=None):
        """The mask's side of the fit: each pixel centre next to the mask's outline
        must lie on its own side of the projected model's outline.

        A binary mask pins the outline only to within a pixel; the model samples'
        distances alone leave whole edges up to half a pixel off when they run along
        the pixel grid. Here each outline pixel of the mask (inside, or just outside)
        is measured against the nearest model sample's tangent line, d = n · (p - q),
        and only pixels on the wrong side count, by how far they are on it (times
        CONSISTENCY_WEIGHT). Pixels farther than CONSISTENCY_REACH px from every sample
        (hidden parts) are left out. ``pairs`` (outline pixel indices, sample ids) from
        an earlier call are reused instead of a new nearest-sample search, as the frozen
        contour of a trial step is.

        Returns
        -------
        (errors, rows, pairs)
        """
        if pairs is None:
            distance, nearest = cKDTree(uv).query(view.outline_pixels)
            pixel = np.flatnonzero(distance < CONSISTENCY_REACH)
            pairs = (pixel, samples[nearest[pixel]])
            index = nearest[pixel]
        else:
            pixel, ids = pairs
            index = np.searchsorted(samples, ids)
            found = (index < len(samples)) & (samples[np.minimum(index, len(samples) - 1)] == ids)
            pixel, index = pixel[found], index[found]
        pixels, sides = view.outline_pixels[pixel], view.outline_sides[pixel]
        signed = np.sum(normals[index] * (pixels - uv[index]), axis=1)     # > 0: outside
        wrong = sides * signed > 0
        error = CONSISTENCY_WEIGHT * (sides * signed)[wrong]
        if not jacobian:
            return error, None, pairs
        i = index[wrong]
        rows = self._pixel_jacobian(normals[i], points[i], local[i], z[i])
        return error, -CONSISTENCY_WEIGHT * sides[wrong, None] * rows, pairs

    def _refine(self, M, views, iterations, stride, outline=True, consistency=False,
                checked=True):
        """Levenberg-Marquardt on the Huber-weighted outline residuals; the motor is
        updated as M ← exp(-½ (ω I_e + v∧e∞)) M. ``checked=False`` takes every
        Gauss-Newton step without testing that it lowers the cost (the first, coarse
        stage of a cold start, which only ranks its starts). Returns (motor,
        iterations, fit)."""
        options = {"outline": outline, "consistency": consistency}
        fit = self._evaluate(M, views, stride, **options)
        damping = 1e-3
        done = 0
        for done in range(1, iterations + 1):
            if fit.visible < 6:
                break
            weights = _huber_weights(fit.errors)
            JW = fit.jacobian * weights[:, None]
            H = fit.jacobian.T @ JW
            g = JW.T @ fit.errors
            scale = np.diag(H) + 1e-12 * np.trace(H) + 1e-30
            # Turns the object's symmetry leaves unseen get no step (a faceted model
            # would otherwise wander along them from facet to facet).
            for twist in self._symmetry_twists(M):
                H = H + np.trace(H) * np.outer(twist, twist)
            if not checked:
                step = -np.linalg.solve(H + damping * np.diag(scale), g)
                M = normalize_motor(twist_motor(step) * M)
                fit = self._evaluate(M, views, stride, **options)
                continue
            for _ in range(MAX_REJECTIONS):
                step = -np.linalg.solve(H + damping * np.diag(scale), g)
                trial = normalize_motor(twist_motor(step) * M)
                trial_cost = self._evaluate(trial, views, stride, False, fit.samples,
                                            **options).cost
                if trial_cost <= fit.cost:
                    gain = fit.cost - trial_cost
                    reuse = None if done % RENEWAL == 0 else fit
                    M, fit = trial, self._evaluate(trial, views, stride, reuse=reuse, **options)
                    damping = max(damping / 10, 1e-7)
                    break
                damping *= 10
            else:
                break                           # no step lowers the cost: converged
            small = (np.linalg.norm(step[:3]) < STEP_RAD and np.linalg.norm(step[3:]) < STEP_M)
            if small or gain < SETTLED * fit.cost:
                break
        return M, done, fit

    def _probe(self, M, fit, views):
        """Restart from either side of M along the direction the fit pins least.

        Near a cap seen edge-on, the contour generator jumps between the cap's two rim
        arcs as the tilt changes, which leaves shallow false minima a degree or so from
        the true one. The step is sized to move the outline by 1 px RMS. Returns the
        best (motor, fit) and the iterations spent."""
        J = fit.jacobian
        if J is None or len(J) < 6:
            return M, fit, 0
        H = J.T @ J
        for twist in self._symmetry_twists(M):
            H = H + np.trace(H) * np.outer(twist, twist)
        values, vectors = np.linalg.eigh(H)
        step = vectors[:, 0] * np.sqrt(len(J) / max(values[0], 1e-12))
        best, spent = (M, fit), 0
        for sign in (1.0, -1.0):
            start = normalize_motor(twist_motor(sign * step) * M)
            candidate, n, candidate_fit = self._refine(start, views, self.max_iterations,
                                                       None, consistency=True)
            spent += n
            if candidate_fit.cost < best[1].cost:
                best = (candidate, candidate_fit)
        return best[0], best[1], spent

    def _mirror(self, M):
        """M turned end over end (a half turn about an axis across the object's axis,
        through its centre), or None when the symmetry already has that turn: seen
        along its axis, a bottle's outline is the same either way round."""
        symmetry = self.obj.symmetry
        if symmetry.kind != "axial" or any(R @ symmetry.axis @ symmetry.axis < -0.5
                                           for R in symmetry.rotations):
            return None
        across = np.cross(symmetry.axis, [1.0, 0.0, 0.0])
        if np.linalg.norm(across) < 0.1:
            across = np.cross(symmetry.axis, [0.0, 1.0, 0.0])
        across /= np.linalg.norm(across)
        turn = np.eye(4)
        turn[:3, :3] = _axis_angle(across, np.pi)
        turn[:3, 3] = self.model.center - turn[:3, :3] @ self.model.center
        return from_matrix(to_matrix(M) @ turn)

    def _distinct(self, scored, count, degrees, metres, with_cost=False):
        """The ``count`` lowest-cost of (cost, motor) pairs that are distinct poses."""
        kept = []
        for cost, M in sorted(scored, key=lambda item: item[0]):
            if len(kept) < count and not any(self._same_pose(M, other, degrees, metres)
                                             for _, other in kept):
                kept.append((cost, M))
        return kept if with_cost else [M for _, M in kept]

    def _same_pose(self, A, B, degrees=1.0, metres=0.002):
        """Whether motors A and B are one pose up to the symmetry (within ``degrees``
        and ``metres``)."""
        angle, distance = self.obj.symmetry.pose_error(to_matrix(A), to_matrix(B))
        return angle < np.radians(degrees) and distance < metres

    def _symmetry_twists(self, M):
        """Unit twists (k, 6) in the rig frame of the rotations the object's symmetry
        leaves unseen: about its axis (axial), or about its centre (spherical)."""
        symmetry = self.obj.symmetry
        if symmetry.kind not in ("axial", "spherical"):
            return np.zeros((0, 6))
        T = to_matrix(M)
        centre = T[:3, :3] @ symmetry.center + T[:3, 3]
        axes = (T[:3, :3] @ symmetry.axis)[None] if symmetry.kind == "axial" else np.eye(3)
        twists = np.concatenate([axes, np.cross(centre, axes)], axis=1)
        return twists / np.linalg.norm(twists, axis=1, keepdims=True)

    def _assess(self, M, fit, views, X_WR, iterations):
        """The PoseEstimate of motor M (rig frame), whose full fit is ``fit``, with its
        confidence, predicted spread and verdict."""
        X_WO = X_WR @ to_matrix(M)
        in_image = fit.visible + fit.occluded
        total = in_image + fit.off_image
        visible_fraction = in_image / total if total else 0.0
        occluded_fraction = fit.occluded / in_image if in_image else 1.0
        rms = float(np.sqrt(np.mean(fit.residuals**2))) if fit.visible else np.inf
        inliers = float(np.mean(np.abs(fit.residuals) <= self.inlier_px)) if fit.visible else 0.0
        mismatch = self._mismatch(M, fit, views)
        confidence = inliers * float(np.clip(1.0 - (mismatch - 0.1) / 0.3, 0.0, 1.0))
        rotation_sd, translation_sd = self._spread(M, views)
        reason = ""
        if visible_fraction < self.min_visible:
            reason = (f"object partly out of view ({100 * visible_fraction:.0f}% of its outline "
                      f"in the images < {100 * self.min_visible:.0f}%)")
        elif occluded_fraction > self.max_occluded:
            reason = (f"object too occluded ({100 * occluded_fraction:.0f}% of its outline "
                      f"hidden > {100 * self.max_occluded:.0f}%)")
        elif confidence < self.min_confidence or rms > MAX_RMS_PX:
            reason = (f"poor fit (needs confidence >= {self.min_confidence:.2f} and RMS "
                      f"<= {MAX_RMS_PX} px; has {confidence:.2f} and {rms:.2f} px, with "
                      f"{100 * mismatch:.0f}% of the masks' outline unexplained)")
        elif rotation_sd > MAX_SPREAD[0] or translation_sd > MAX_SPREAD[1]:
            reason = (f"degenerate view: the outline pins the pose only to "
                      f"±{np.degrees(rotation_sd):.2f} deg and ±{1e3 * translation_sd:.1f} mm")
        M_WO = normalize_motor(from_matrix(X_WR) * M)
        return PoseEstimate(X_WO, M_WO, confidence, rms, iterations, not reason, reason,
                            visible_fraction, occluded_fraction, mismatch, rotation_sd,
                            translation_sd)

    def _spread(self, M, views):
        """The predicted 1σ spread (rad, m) of the pose, largest over directions: the
        Gauss-Newton covariance of the model samples' residuals, each with the 1/√12 px
        of a binary outline, about the object's centre, symmetries left out."""
        J = self._evaluate(M, views, None).jacobian
        if J is None or len(J) < 6:
            return np.inf, np.inf
        T = to_matrix(M)
        centre = T[:3, :3] @ self.model.center + T[:3, 3]
        about_centre = np.eye(6)                    # twist about the centre → about R's origin
        about_centre[3:, :3] = _skew(centre)        # v = v_c + c × ω
        J = J @ about_centre
        H = J.T @ J
        for twist in self._symmetry_twists(M):
            twist = np.linalg.solve(about_centre, twist)
            H = H + np.trace(H) * np.outer(twist, twist) / (twist @ twist)
        try:
            covariance = np.linalg.inv(H) / 12.0
        except np.linalg.LinAlgError:
            return np.inf, np.inf
        return (float(np.sqrt(np.linalg.eigvalsh(covariance[:3, :3]).max())),
                float(np.sqrt(np.linalg.eigvalsh(covariance[3:, 3:]).max())))

    def _mismatch(self, M, fit, views):
        """The fraction of the masks' outline pixels (not hidden, off the border) that
        the model's outline at M does not explain: farther than CONSISTENCY_REACH px from
        every model sample, or on the wrong side of the nearest one's tangent by more
        than half a pixel. A few per cent for a good fit; ``fit`` is M's full fit."""
        T = to_matrix(M)
        R, t = T[:3, :3], T[:3, 3]
        wrong = total = 0
        for view, (samples, front) in zip(views, fit.samples[0]):
            total += len(view.outline_pixels)
            if len(samples) < 3:
                wrong += len(view.outline_pixels)
                continue

            def project(points_O, offset=view.offset):
                return self._project(points_O @ R.T + t, offset)[0]

            uv = project(self.model.points[samples])
            normals = self.model.image_normals(samples, front, project)
            distance, nearest = cKDTree(uv).query(view.outline_pixels)
            signed = np.sum(normals[nearest] * (view.outline_pixels - uv[nearest]), axis=1)
            wrong += np.count_nonzero((distance >= CONSISTENCY_REACH)
                                      | (view.outline_sides * signed > 0.5))
        return wrong / max(total, 1)

    # ---- cold start -------------------------------------------------------------------
    def _hypotheses(self, masks):
        """Starting motors (rig frame) from the two masks, or ([], reason)."""
        f = self.rig.focal
        cx, cy = self.rig.principal_point
        moments = [_mask_moments(m) for m in masks]
        (cl, axes_l), (cr, _) = moments
        disparity = cl[0] - cr[0]
        if disparity <= 0.5:
            return [], (f"the masks do not triangulate (disparity {disparity:.2f} px): "
                        "they are not one object seen by both cameras")
        depth = f * self.rig.baseline / disparity
        centre = np.array([(cl[0] - cx) * depth / f, (0.5 * (cl[1] + cr[1]) - cy) * depth / f,
                           depth])
        view = centre / np.linalg.norm(centre)
        directions = [view]
        for k in range(2):                     # the major, then the minor image axis
            # The axis lies in the plane through the left camera and the mask's
            # principal line. The right camera's plane is within ~10° of it (a short
            # baseline), too close to pin the tilt in that plane: try three tilts.
            ray = np.array([(cl[0] - cx) / f, (cl[1] - cy) / f, 1.0])
            across = np.cross(np.cross(ray, [axes_l[0, k], axes_l[1, k], 0.0]), view)
            across /= np.linalg.norm(across)
            directions.extend(np.cos(a) * across + np.sin(a) * view
                              for a in np.radians([-45.0, 0.0, 45.0]))
        starts = []
        for axis_O, spins, signs in self._hypotheses_rotations:
            for d in directions:
                for sign in signs:
                    align = _rotation_between(axis_O, sign * d)
                    for spin in spins:
                        R = _axis_angle(sign * d, spin) @ align
                        T = np.eye(4)
                        T[:3, :3] = R
                        T[:3, 3] = centre - R @ self.model.center
                        starts.append(from_matrix(T))
        return starts, ""


def _spin_hypotheses(obj, model):
    """[(axis in O, spin angles about it, signs)]: the orientations to try, up to the
    object's symmetry: its distinct principal axes, both ways unless a symmetry turns
    the axis over, with spins over the part of a turn the symmetry does not cover."""
    symmetry = obj.symmetry
    if symmetry.kind == "spherical":
        return [(np.array([0.0, 0.0, 1.0]), [0.0], [1.0])]
    if symmetry.kind == "axial":
        flips = any(R @ symmetry.axis @ symmetry.axis < -0.5 for R in symmetry.rotations)
        return [(symmetry.axis, [0.0], [1.0] if flips else [1.0, -1.0])]
    points = model.vertices - model.vertices.mean(axis=0)
    values, vectors = np.linalg.eigh(points.T @ points)
    distinct = [k for k in range(3)
                if all(abs(values[k] - values[j]) > 0.1 * values.max() for j in range(3) if j != k)]
    rotations = symmetry.rotations if symmetry.kind == "discrete" else np.eye(3)[None]
    out = []
    for k in distinct or range(3):
        axis = vectors[:, k]
        about = sum(1 for R in rotations if R @ axis @ axis > 1 - 1e-9)
        flips = any(R @ axis @ axis < -1 + 1e-9 for R in rotations)
        period = 2 * np.pi / about
        count = max(2, int(np.ceil(period / np.radians(30))))
        out.append((axis, list(np.linspace(0, period, count, endpoint=False)),
                    [1.0] if flips else [1.0, -1.0]))
    return out


def _mask_moments(mask):
    """Centroid (2,) and principal directions (2, 2) (columns: major, minor) of a mask."""
    m = cv2.moments(mask.astype(np.uint8), binaryImage=True)
    centroid = np.array([m["m10"] / m["m00"], m["m01"] / m["m00"]])
    covariance = np.array([[m["mu20"], m["mu11"]], [m["mu11"], m["mu02"]]]) / m["m00"]
    values, vectors = np.linalg.eigh(covariance)
    return centroid, vectors[:, ::-1]


def _rotation_between(a, b):
    """The smallest rotation taking unit vector a to unit vector b."""
    axis = np.cross(a, b)
    s, c = np.linalg.norm(axis), float(a @ b)
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        other = np.eye(3)[np.argmin(np.abs(a))]
        axis = np.cross(a, other)
        return _axis_angle(axis / np.linalg.norm(axis), np.pi)
    return _axis_angle(axis / s, np.arctan2(s, c))


def _axis_angle(axis, angle):
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def _skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def _cross(a, b):
    """Row-wise a × b for (N, 3) arrays (np.cross costs more at this size)."""
    return np.stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1], a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                     a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]], axis=1)


def _huber(r):
    a = np.abs(r)
    return np.where(a <= HUBER_PX, 0.5 * r * r, HUBER_PX * (a - 0.5 * HUBER_PX))


def _huber_weights(r):
    a = np.abs(r)
    return np.where(a <= HUBER_PX, 1.0, HUBER_PX / np.maximum(a, 1e-12))


def _matrix(X, name):
    """A 4x4 rigid transform array from a RigidTransform or an array."""
    if hasattr(X, "GetAsMatrix4"):
        return X.GetAsMatrix4()
    X = np.asarray(X, dtype=float)
    if X.shape != (4, 4):
        raise ValueError(f"{name} must be a 4x4 transform or a RigidTransform; got shape "
                         f"{X.shape}")
    if not (np.all(np.isfinite(X)) and np.allclose(X[:3, :3] @ X[:3, :3].T, np.eye(3),
                                                   atol=1e-6)
            and np.allclose(X[3], [0, 0, 0, 1])):
        raise ValueError(f"{name} must be a finite rigid transform; got {X.tolist()}")
    return X
