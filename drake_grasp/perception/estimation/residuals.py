"""The residuals of the model at one pose: each projected outline sample's signed
distance (px) to the mask's outline, with the analytic Jacobian ∂r/∂ξ = [P × a, a],
a = (∂π/∂P)ᵀ ∇d, for a twist ξ = (ω, v) of the object in the rig frame; and the mask's
side of the fit (the consistency residuals)."""

from dataclasses import dataclass

import numpy as np

from ...cga import Motor, to_matrix
from ..compiled import compiled
from ..nearest import nearest_within
from ..rig import StereoRigParams
from ..silhouette import SilhouetteModel
from .config import EstimatorConfig
from .views import View, project


@dataclass(frozen=True)
class FitOptions:
    """What one evaluation of the model includes.

    Attributes
    ----------
    stride : int or None
        At most this many contour samples per camera (all if None).
    outline : bool
        Whether to run the outline test of non-convex models (the first, coarse stage of
        a cold start skips it).
    consistency : bool
        Whether to add the mask-side residuals (:meth:`OutlineResiduals.consistency`).
    """

    stride: int | None = None
    outline: bool = True
    consistency: bool = False


@dataclass
class Fit:
    """Residuals and Jacobian of the model at one pose."""

    residuals: np.ndarray             # the model samples' signed distances (px)
    errors: np.ndarray                # what is minimised: those and any consistency terms
    jacobian: np.ndarray | None       # of ``errors``
    cost: float
    visible: int
    off_image: int
    occluded: int
    #: ([per camera (samples, front) used], [per camera consistency (pixel, sample id)
    #: pairs or None]): what a ``frozen`` evaluation reuses.
    samples: tuple
    interior: list | None = None      # per camera, edges the outline test rejected

    @property
    def rms(self) -> float:
        """RMS of the model samples' residuals (px); inf with none visible."""
        return float(np.sqrt(np.mean(self.residuals**2))) if self.visible else np.inf


def huber(r: np.ndarray, delta: float) -> np.ndarray:
    """The Huber loss of residuals r, quadratic up to ``delta``."""
    a = np.abs(r)
    return np.where(a <= delta, 0.5 * r * r, delta * (a - 0.5 * delta))


def huber_weights(r: np.ndarray, delta: float) -> np.ndarray:
    """The iteratively-reweighted least-squares weights of the Huber loss."""
    a = np.abs(r)
    return np.where(a <= delta, 1.0, delta / np.maximum(a, 1e-12))


def pixel_jacobian(direction: np.ndarray, points: np.ndarray, local: np.ndarray,
                   z: np.ndarray, focal: float) -> np.ndarray:
    """Rows (N, 6) of d(direction · uv)/dξ for rig-frame points (N, 3), at camera-frame
    points ``local`` of depth z: the pinhole Jacobian along a pixel direction (N, 2),
    a, times [P × a, a]."""
    return _pixel_jacobian(np.ascontiguousarray(direction, dtype=float),
                           np.ascontiguousarray(points, dtype=float),
                           np.ascontiguousarray(local, dtype=float),
                           np.ascontiguousarray(z, dtype=float), float(focal))


@compiled
def _pixel_jacobian(direction: np.ndarray, points: np.ndarray, local: np.ndarray,
                    z: np.ndarray, focal: float) -> np.ndarray:
    """:func:`pixel_jacobian`, compiled."""
    rows = np.empty((len(z), 6))
    for k in range(len(z)):
        a0, a1 = direction[k, 0] * focal / z[k], direction[k, 1] * focal / z[k]
        a2 = -(direction[k, 0] * local[k, 0] + direction[k, 1] * local[k, 1]) * focal / z[k]**2
        p0, p1, p2 = points[k, 0], points[k, 1], points[k, 2]
        rows[k, 0], rows[k, 1], rows[k, 2] = p1 * a2 - p2 * a1, p2 * a0 - p0 * a2, p0 * a1 - p1 * a0
        rows[k, 3], rows[k, 4], rows[k, 5] = a0, a1, a2
    return rows


class OutlineResiduals:
    """The model's outline residuals in the two views, at a pose M (a motor of the object
    in the rig frame).

    Parameters
    ----------
    model : SilhouetteModel
    rig : StereoRigParams
    config : EstimatorConfig
    """

    def __init__(self, model: SilhouetteModel, rig: StereoRigParams,
                 config: EstimatorConfig) -> None:
        self.model = model
        self.rig = rig
        self.config = config

    def evaluate(self, M: Motor, views: list[View], options: FitOptions, *,
                 jacobian: bool = True, frozen: tuple | None = None,
                 reuse: Fit | None = None) -> Fit:
        """The residuals (and their Jacobian, if ``jacobian``) of the model at M.

        ``frozen``: an earlier fit's ``samples`` (its contour samples per camera, and its
        consistency pairs) to reuse instead of the contour at M, so that two poses are
        compared on one smooth function (the contour itself jumps from edge to edge of the
        mesh). ``reuse``: an earlier fit whose consistency pairs and interior edges (those
        the outline test rejected) a fresh evaluation takes instead of searching and
        testing again.
        """
        config, model, rig = self.config, self.model, self.rig
        T = to_matrix(M)
        R, t = T[:3, :3], T[:3, 3]
        w, h = rig.width, rig.height
        residuals: list[np.ndarray] = []
        errors: list[np.ndarray] = []
        jacobians: list[np.ndarray | None] = []
        used: list[tuple[np.ndarray, np.ndarray]] = []
        found_pairs: list[tuple | None] = []
        visible = off_image = occluded = 0
        pairs = None if reuse is None else reuse.samples[1]
        if frozen is not None:
            frozen, pairs = frozen
        interior = []
        for k, view in enumerate(views):
            def projected(points_O, offset=view.offset):
                return project(rig, points_O @ R.T + t, offset)[0]

            if frozen is not None:
                samples, front = frozen[k]
                points = model.points[samples] @ R.T + t
                uv, local, z = project(rig, points, view.offset)
            else:
                samples, front = model.contour(R.T @ ([view.offset, 0.0, 0.0] - t))
                if options.stride is not None and len(samples) > options.stride:
                    pick = np.linspace(0, len(samples) - 1, options.stride).astype(int)
                    samples, front = samples[pick], front[pick]
                points = model.points[samples] @ R.T + t
                uv, local, z = project(rig, points, view.offset)
                if not model.convex and options.outline:
                    edges = model.sample_edges[samples]
                    if reuse is not None and reuse.interior is not None:
                        keep = ~np.isin(edges, reuse.interior[k])
                    else:
                        keep = model.outline(samples, front, uv, projected, (h, w))
                    interior.append(np.unique(edges[~keep]))
                    samples, front = samples[keep], front[keep]
                    points, uv, local, z = points[keep], uv[keep], local[keep], z[keep]
            used.append((samples, front))
            b = config.border_px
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
                jacobians.append(pixel_jacobian(gradient, points, local, z, rig.focal))
            if options.consistency and len(uv) >= 3:
                normals = model.image_normals(samples, front, projected)
                error, rows, pair = self.consistency(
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
        J = np.concatenate([rows for rows in jacobians if rows is not None]) if jacobian \
            else None
        total = visible + off_image
        delta = config.huber_px
        cost = ((np.sum(huber(e, delta)) + off_image * huber(np.array([config.off_image_px]),
                                                             delta)[0])
                / max(total, 1)) if total else np.inf
        return Fit(r, e, J, cost, visible, off_image, occluded, (used, found_pairs),
                   interior if len(interior) == len(views) else None)

    def consistency(self, view: View, samples: np.ndarray, uv: np.ndarray,
                    normals: np.ndarray, points: np.ndarray, local: np.ndarray,
                    z: np.ndarray, jacobian: bool,
                    pairs: tuple | None = None) -> tuple[np.ndarray, np.ndarray | None, tuple]:
        """The mask's side of the fit: each pixel centre next to the mask's outline
        must lie on its own side of the projected model's outline.

        A binary mask pins the outline only to within a pixel; the model samples'
        distances alone leave whole edges up to half a pixel off when they run along
        the pixel grid. Here each outline pixel of the mask (inside, or just outside)
        is measured against the nearest model sample's tangent line, d = n · (p - q),
        and only pixels on the wrong side count, by how far they are on it (times
        ``consistency_weight``). Pixels farther than ``consistency_reach`` px from every
        sample (hidden parts) are left out. ``pairs`` (outline pixel indices, sample ids)
        from an earlier call are reused instead of a new nearest-sample search, as the
        frozen contour of a trial step is.

        Returns
        -------
        (errors, rows, pairs)
        """
        weight = self.config.consistency_weight
        if pairs is None:
            nearest, _ = nearest_within(uv, view.outline_pixels, self.config.consistency_reach)
            pixel = np.flatnonzero(nearest >= 0)
            index = nearest[pixel]
            pairs = (pixel, samples[index])
        else:
            pixel, ids = pairs
            index = np.searchsorted(samples, ids)
            found = (index < len(samples)) & (samples[np.minimum(index, len(samples) - 1)] == ids)
            pixel, index = pixel[found], index[found]
        pixels, sides = view.outline_pixels[pixel], view.outline_sides[pixel]
        signed = np.sum(normals[index] * (pixels - uv[index]), axis=1)     # > 0: outside
        wrong = sides * signed > 0
        error = weight * (sides * signed)[wrong]
        if not jacobian:
            return error, None, pairs
        i = index[wrong]
        rows = pixel_jacobian(normals[i], points[i], local[i], z[i], self.rig.focal)
        return error, -weight * sides[wrong, None] * rows, pairs


__all__ = ["FitOptions", "Fit", "OutlineResiduals", "huber", "huber_weights",
           "pixel_jacobian"]
