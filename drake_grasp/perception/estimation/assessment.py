"""The verdict on a fitted pose: its confidence, its predicted spread and whether it can
be trusted (``found``), as a :class:`PoseEstimate`."""

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ...cga import Motor, from_matrix, normalize_motor, to_matrix
from ..nearest import nearest_within, neighbour_spacing
from .config import EstimatorConfig
from .lines import LineFit
from .residuals import Fit, FitOptions, OutlineResiduals
from .solver import Solver
from .views import View, outline_pixels, project


@dataclass(frozen=True)
class PoseEstimate:
    """The result of one stereo pose estimate.

    Attributes
    ----------
    T_WO : (4, 4) array
        The object's pose in the world (:attr:`X_WO` is the same as Drake's type).
    M_WO : Motor
        The same pose as a CGA motor.
    confidence : float
        In [0, 1]: the fraction of outline samples within ``inlier_px`` of the masks'
        outlines, times a score of the mismatch (1 up to 10%, 0 from 40%).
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
        (:meth:`Assessor.mismatch`): a few per cent for a good fit.
    rotation_sd, translation_sd : float
        The predicted 1σ spread of the estimate (rad, m; largest over directions, about
        the object's centre) from the fit's Gauss-Newton covariance with the 1/√12 px
        of a binary outline per sample (samples share pixels, so it is a rough guide).
    mask_bias : dict
        The masks' bias (px) fitted with the pose on correspondence lines, by name
        (``estimator.mask_bias``: ``offset``, ``shift``); empty when none was.
    """

    T_WO: np.ndarray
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
    mask_bias: dict[str, float] = field(default_factory=dict)

    @property
    def X_WO(self) -> Any:
        """T_WO as a pydrake RigidTransform."""
        from pydrake.math import RigidTransform

        return RigidTransform(self.T_WO)


def not_found(reason: str, T_WO: np.ndarray | None = None) -> PoseEstimate:
    """An estimate that is not found, for ``reason``."""
    T_WO = np.eye(4) if T_WO is None else T_WO
    return PoseEstimate(T_WO, from_matrix(T_WO), 0.0, np.inf, 0, False, reason)


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


class Assessor:
    """Judges fitted poses: confidence, predicted spread, and the reasons a pose is not
    trusted (partly out of view, too occluded, a poor fit, a degenerate view).

    Parameters
    ----------
    residuals : OutlineResiduals
    solver : Solver
        For the symmetry's unseen turns, left out of the spread.
    config : EstimatorConfig
    """

    def __init__(self, residuals: OutlineResiduals, solver: Solver,
                 config: EstimatorConfig) -> None:
        self.residuals = residuals
        self.solver = solver
        self.config = config

    def assess(self, M: Motor, fit: Fit, views: list[View], T_WR: np.ndarray,
               iterations: int) -> PoseEstimate:
        """The PoseEstimate of motor M (rig frame), whose full fit is ``fit``, with its
        confidence, predicted spread and verdict."""
        model, rig = self.residuals.model, self.residuals.rig
        T = to_matrix(M)
        R, t = T[:3, :3], T[:3, 3]
        outlines = []
        for view, (samples, front) in zip(views, fit.samples[0]):
            def projected(points_O, offset=view.offset):
                return project(rig, points_O @ R.T + t, offset)[0]

            outlines.append((view.outline_pixels, view.outline_sides,
                             projected(model.points[samples]),
                             model.image_normals(samples, front, projected)))
        jacobian = self.residuals.evaluate(M, views, FitOptions(outline=True)).jacobian
        return self.verdict(M, T_WR, iterations, fit.residuals, fit.visible, fit.occluded,
                            fit.off_image, self.mismatch(outlines), jacobian)

    def assess_lines(self, M: Motor, fit: LineFit, masks: list[np.ndarray],
                     hidden: list[np.ndarray | None], T_WR: np.ndarray,
                     iterations: int) -> PoseEstimate:
        """The PoseEstimate of motor M (rig frame) tracked on correspondence lines, whose
        finest lines are ``fit``: judged as :meth:`assess` judges a contour fit, a line
        that crosses no outline counting as a sample off it, the spread marginal over
        the masks' bias fitted with it."""
        outlines = [outline_pixels(mask, hide, self.config.border_px) + fit.outline(k)
                    for k, (mask, hide) in enumerate(zip(masks, hidden))]
        verdict = self.verdict(M, T_WR, iterations, fit.residuals, fit.lines, fit.occluded,
                               fit.off_image, self.mismatch(outlines, sparse=True),
                               fit.full_rows)
        return replace(verdict, mask_bias=fit.bias.as_dict())

    def verdict(self, M: Motor, T_WR: np.ndarray, iterations: int, residuals: np.ndarray,
                visible: int, occluded: int, off_image: int, mismatch: float,
                jacobian: np.ndarray | None) -> PoseEstimate:
        """The PoseEstimate of motor M (rig frame) from its fit: the ``residuals`` (px)
        of its ``visible`` samples (those in the images and not hidden; fewer residuals
        than samples count the rest as misses), the samples ``occluded`` and
        ``off_image``, the masks' ``mismatch`` and the residuals' ``jacobian``."""
        config = self.config
        T_WO = T_WR @ to_matrix(M)
        in_image = visible + occluded
        total = in_image + off_image
        visible_fraction = in_image / total if total else 0.0
        occluded_fraction = occluded / in_image if in_image else 1.0
        rms = float(np.sqrt(np.mean(residuals**2))) if len(residuals) else np.inf
        inliers = (float(np.count_nonzero(np.abs(residuals) <= config.inlier_px)) / visible
                   if visible else 0.0)
        confidence = inliers * float(np.clip(1.0 - (mismatch - 0.1) / 0.3, 0.0, 1.0))
        rotation_sd, translation_sd = self.spread(M, jacobian)
        reason = ""
        if visible_fraction < config.min_visible:
            reason = (f"object partly out of view ({100 * visible_fraction:.0f}% of its outline "
                      f"in the images < {100 * config.min_visible:.0f}%)")
        elif occluded_fraction > config.max_occluded:
            reason = (f"object too occluded ({100 * occluded_fraction:.0f}% of its outline "
                      f"hidden > {100 * config.max_occluded:.0f}%)")
        elif confidence < config.min_confidence or rms > config.max_rms_px:
            reason = (f"poor fit (needs confidence >= {config.min_confidence:.2f} and RMS "
                      f"<= {config.max_rms_px} px; has {confidence:.2f} and {rms:.2f} px, with "
                      f"{100 * mismatch:.0f}% of the masks' outline unexplained)")
        elif rotation_sd > config.max_spread_rad or translation_sd > config.max_spread_m:
            reason = (f"degenerate view: the outline pins the pose only to "
                      f"±{np.degrees(rotation_sd):.2f} deg and ±{1e3 * translation_sd:.1f} mm")
        M_WO = normalize_motor(from_matrix(T_WR) * M)
        return PoseEstimate(T_WO, M_WO, confidence, rms, iterations, not reason, reason,
                            visible_fraction, occluded_fraction, mismatch, rotation_sd,
                            translation_sd)

    def spread(self, M: Motor, jacobian: np.ndarray | None) -> tuple[float, float]:
        """The predicted 1σ spread (rad, m) of the pose, largest over directions: the
        Gauss-Newton covariance of residuals with this ``jacobian`` (k, 6 + b: the twist's
        columns, then any of the masks' bias, which the spread is marginal over), each
        with the 1/√12 px of a binary outline, about the object's centre, symmetries left
        out."""
        if jacobian is None or len(jacobian) < jacobian.shape[1]:
            return np.inf, np.inf
        T = to_matrix(M)
        centre = T[:3, :3] @ self.residuals.model.center + T[:3, 3]
        about_centre = np.eye(6)                    # twist about the centre → about R's origin
        about_centre[3:, :3] = _skew(centre)        # v = v_c + c × ω
        J = jacobian.copy()
        J[:, :6] = jacobian[:, :6] @ about_centre
        H = J.T @ J
        for twist in self.solver.symmetry_twists(M):
            twist = np.linalg.solve(about_centre, twist)
            H[:6, :6] += np.trace(H[:6, :6]) * np.outer(twist, twist) / (twist @ twist)
        # A bias the outline cannot tell apart (the offset's two terms on an outline of
        # right angles) is left free, not singular.
        bias = np.arange(6, len(H))
        H[bias, bias] += 1e-9 * np.trace(H)
        try:
            covariance = np.linalg.inv(H) / 12.0
        except np.linalg.LinAlgError:
            return np.inf, np.inf
        return (float(np.sqrt(np.linalg.eigvalsh(covariance[:3, :3]).max())),
                float(np.sqrt(np.linalg.eigvalsh(covariance[3:6, 3:6]).max())))

    def mismatch(self, outlines: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]],
                 sparse: bool = False) -> float:
        """The fraction of the masks' outline pixels (not hidden, off the border) that
        the model's outline does not explain: farther than ``consistency_reach`` px from
        every model sample, or on the wrong side of the nearest one's tangent by more
        than half a pixel. A few per cent for a good fit. ``outlines``: per camera, the
        mask's outline pixels (K, 2) and their sides (K,) (:func:`.views.outline_pixels`),
        and the model's samples' pixels (N, 2) and outline normals (N, 2). ``sparse``:
        the samples are thinned (correspondence lines), and the reach grows by half their
        median spacing, the farthest an outline pixel on the model's outline can be from
        every sample."""
        wrong = total = 0
        for pixels, sides, uv, normals in outlines:
            total += len(pixels)
            if len(uv) < 3:
                wrong += len(pixels)
                continue
            reach = self.config.consistency_reach
            if sparse:
                some = uv[::max(1, len(uv) // 32)]
                reach += 0.5 * float(np.median(neighbour_spacing(uv, some)))
            nearest, _ = nearest_within(uv, pixels, reach)
            near = np.flatnonzero(nearest >= 0)
            signed = np.sum(normals[nearest[near]] * (pixels[near] - uv[nearest[near]]), axis=1)
            wrong += len(pixels) - len(near) + int(np.count_nonzero(sides[near] * signed > 0.5))
        return wrong / max(total, 1)


__all__ = ["PoseEstimate", "Assessor", "not_found"]
