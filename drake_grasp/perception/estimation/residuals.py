"""The residuals of the model at one pose: each projected outline sample's signed
distance (px) to the mask's outline, with the analytic Jacobian ∂r/∂ξ = [P × a, a],
a = (∂π/∂P)ᵀ ∇d, for a twist ξ = (ω, v) of the object in the rig frame; and the mask's
side of the fit (the consistency residuals)."""

from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple

import numpy as np

from ...cga import Motor, to_matrix
from ..compiled import compiled
from ..distance import sample_table
from ..nearest import nearest_within
from ..rig import StereoRigParams
from ..silhouette import SilhouetteModel, edge_normals
from .config import EstimatorConfig
from .views import View, project, transformed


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


@compiled
def huber(r: float, delta: float) -> float:
    """The Huber loss of a residual r, quadratic up to ``delta``."""
    a = abs(r)
    return 0.5 * r * r if a <= delta else delta * (a - 0.5 * delta)


@compiled
def huber_sum(r: np.ndarray, delta: float) -> float:
    """The sum of the Huber loss of residuals r (N,)."""
    total = 0.0
    for k in range(len(r)):
        total += huber(r[k], delta)
    return total


@compiled
def normal_equations(J: np.ndarray, r: np.ndarray,
                     delta: float) -> tuple[np.ndarray, np.ndarray]:
    """The Gauss-Newton system (H, g) of the Huber loss of residuals r (N,) with
    Jacobian J (N, n) by iteratively-reweighted least squares: H = Jᵀ W J and g = Jᵀ W r,
    with weight 1 up to ``delta`` and delta / |r| beyond.

    Raises
    ------
    ValueError
        If J and r differ in their number of rows.
    """
    if J.shape[0] != r.shape[0]:
        raise ValueError("normal_equations: J (N, n) and r (N,) must have as many rows")
    n = J.shape[1]
    H = np.zeros((n, n))
    g = np.zeros(n)
    for k in range(len(r)):
        a = abs(r[k])
        w = 1.0 if a <= delta else delta / max(a, 1e-12)
        for i in range(n):
            wi = w * J[k, i]
            g[i] += wi * r[k]
            for j in range(i, n):
                H[i, j] += wi * J[k, j]
    for i in range(n):
        for j in range(i):
            H[i, j] = H[j, i]
    return H, g


@compiled
def jacobian_rows(direction: np.ndarray, points: np.ndarray, local: np.ndarray,
                  z: np.ndarray, focal: float) -> np.ndarray:
    """Rows (N, 6) of d(direction · uv)/dξ for rig-frame points (N, 3), at camera-frame
    points ``local`` of depth z: the pinhole Jacobian along a pixel direction (N, 2),
    a, times [P × a, a]. Compiled, and called from the other kernels."""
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
        jacobians: list[np.ndarray] = []
        used: list[tuple[np.ndarray, np.ndarray]] = []
        found_pairs: list[tuple | None] = []
        visible = off_image = occluded = 0
        pairs = None if reuse is None else reuse.samples[1]
        if frozen is not None:
            frozen, pairs = frozen
        interior = []
        for k, view in enumerate(views):
            if frozen is not None:
                samples, front = frozen[k]
            else:
                samples, front = model.contour(R.T @ ([view.offset, 0.0, 0.0] - t))
                if options.stride is not None and len(samples) > options.stride:
                    pick = _picks(len(samples), options.stride)
                    samples, front = samples[pick], front[pick]
                if not model.convex and options.outline:
                    edges = model.sample_edges[samples]
                    if reuse is not None and reuse.interior is not None:
                        keep = model.off_edges(samples, reuse.interior[k])
                    else:
                        def projected(points_O, offset=view.offset):
                            return project(rig, points_O @ R.T + t, offset)[0]

                        uv = projected(model.points[samples])
                        keep = model.outline(samples, front, uv, projected, (h, w))
                    interior.append(np.unique(edges[~keep]))
                    samples, front = samples[keep], front[keep]
            used.append((samples, front))
            seen = self._camera_pass(T, view, samples, front, jacobian, options.consistency)
            off_image += seen.off_image
            occluded += seen.occluded
            residuals.append(seen.value)
            errors.append(seen.value)
            visible += len(seen.value)
            if jacobian:
                jacobians.append(seen.rows)
            if options.consistency and len(seen.uv) >= 3:
                error, rows, pair = self._mask_side(view, samples[seen.positions], seen,
                                                    jacobian, None if pairs is None else pairs[k])
                found_pairs.append(pair)
                errors.append(error)
                if jacobian:
                    assert rows is not None              # asked for with the Jacobian
                    jacobians.append(rows)
            else:
                found_pairs.append(None)
        r = np.concatenate(residuals)
        e = np.concatenate(errors)
        J = np.concatenate(jacobians) if jacobian else None
        total = visible + off_image
        delta = config.huber_px
        cost = (huber_sum(e, delta) + off_image * huber(config.off_image_px, delta)) / total \
            if total else np.inf
        return Fit(r, e, J, cost, visible, off_image, occluded, (used, found_pairs),
                   interior if len(interior) == len(views) else None)

    def seen(self, T: np.ndarray, view: View, samples: np.ndarray, front: np.ndarray,
             jacobian: bool, with_normals: bool) -> "Seen":
        """The contour ``samples`` (with their ``front`` vertices, :meth:`~..silhouette.
        SilhouetteModel.contour`) that ``view``'s camera sees with the object at T (4x4,
        rig frame): those in front of it, ``border_px`` inside the image and not on hidden
        pixels; their signed distances, Jacobian rows (if ``jacobian``) and outline
        normals (if ``with_normals``, :meth:`~..silhouette.SilhouetteModel.image_normals`).
        One compiled pass (:func:`_seen`).

        Raises
        ------
        ValueError
            For samples that are not the model's, or hidden pixels not of the rig's image
            size (the kernel does not check its indices).
        """
        model, rig = self.model, self.rig
        samples = np.asarray(samples, dtype=np.intp)
        front = np.asarray(front, dtype=np.intp)
        if len(samples) != len(front) or (len(samples) and not (
                0 <= samples.min() and samples.max() < len(model.points)
                and 0 <= front.min() and front.max() < len(model.vertices))):
            raise ValueError(f"samples and front must be as many indices of the model's "
                             f"{len(model.points)} samples and {len(model.vertices)} vertices")
        if view.hidden is not None and view.hidden.shape != (rig.height, rig.width):
            raise ValueError(f"the view's hidden pixels must be ({rig.height}, {rig.width}); "
                             f"got {view.hidden.shape}")
        return self._camera_pass(T, view, samples, front, jacobian, with_normals)

    def _camera_pass(self, T: np.ndarray, view: View, samples: np.ndarray,
                     front: np.ndarray, jacobian: bool, with_normals: bool) -> "Seen":
        """:meth:`seen` of samples from the model's own contour (intp) and a checked view:
        unchecked, as :meth:`evaluate` calls it, several hundred times a cold start."""
        model, rig, distance = self.model, self.rig, view.distance
        cx, cy = rig.principal_point
        hidden = _NO_PIXELS if view.hidden is None else view.hidden
        return Seen(*_seen(model.points, model.vertices, model.edge_vertices,
                           model.sample_edges, samples, front, np.ascontiguousarray(T),
                           float(view.offset), float(rig.focal), float(cx), float(cy),
                           int(rig.width), int(rig.height), float(self.config.border_px),
                           hidden, view.hidden is not None, distance.table, distance.shape[1],
                           distance.shape[0], distance.u0, distance.v0, jacobian,
                           with_normals))

    def consistency(self, view: View, samples: np.ndarray, seen: "Seen", jacobian: bool,
                    pairs: tuple | None = None) -> tuple[np.ndarray, np.ndarray | None, tuple]:
        """The mask's side of the fit: each pixel centre next to the mask's outline
        must lie on its own side of the projected model's outline.

        A binary mask pins the outline only to within a pixel; the model samples'
        distances alone leave whole edges up to half a pixel off when they run along
        the pixel grid. Here each outline pixel of the mask (inside, or just outside)
        is measured against the nearest model sample's tangent line, d = n · (p - q),
        and only pixels on the wrong side count, by how far they are on it (times
        ``consistency_weight``). Pixels farther than ``consistency_reach`` px from every
        sample (hidden parts) are left out. ``samples`` are the ids of the ``seen``
        samples (:meth:`seen`, with their normals). ``pairs`` (outline pixel indices,
        sample ids) from an earlier call are reused instead of a new nearest-sample
        search, as the frozen contour of a trial step is.

        Returns
        -------
        (errors, rows, pairs)

        Raises
        ------
        ValueError
            For ``seen`` samples without their normals, or pairs of another view.
        """
        if len(seen.normals) != len(seen.uv):
            raise ValueError("the mask's side needs the seen samples' normals "
                             "(OutlineResiduals.seen with with_normals=True)")
        if pairs is not None and len(pairs[0]) and not (
                0 <= pairs[0].min() and pairs[0].max() < len(view.outline_pixels)):
            raise ValueError(f"pairs must index the view's {len(view.outline_pixels)} outline "
                             f"pixels; got {pairs[0].min()} to {pairs[0].max()}")
        return self._mask_side(view, samples, seen, jacobian, pairs)

    def _mask_side(self, view: View, samples: np.ndarray, seen: "Seen", jacobian: bool,
                   pairs: tuple | None) -> tuple[np.ndarray, np.ndarray | None, tuple]:
        """:meth:`consistency` of samples seen with their normals and pairs of this view:
        unchecked, as :meth:`evaluate` calls it."""
        if pairs is None:
            nearest, _ = nearest_within(seen.uv, view.outline_pixels,
                                        self.config.consistency_reach)
            pixel = np.flatnonzero(nearest >= 0)
            index = nearest[pixel]
            pairs = (pixel, samples[index])
        else:
            pixel, ids = pairs
            index = np.searchsorted(samples, ids)
            found = (index < len(samples)) & (samples[np.minimum(index, len(samples) - 1)] == ids)
            pixel, index = pixel[found], index[found]
        error, rows = _consistency(pixel, index, view.outline_pixels, view.outline_sides,
                                   seen.normals, seen.uv, seen.points, seen.local, seen.z,
                                   float(self.rig.focal), float(self.config.consistency_weight),
                                   jacobian)
        return error, rows if jacobian else None, pairs


class Seen(NamedTuple):
    """The contour samples a camera sees, from :meth:`OutlineResiduals.seen`."""

    positions: np.ndarray          # (k,) where, among the samples given, those seen are
    value: np.ndarray              # (k,) their signed distances (px) to the mask's outline
    rows: np.ndarray               # (k, 6) their Jacobian; (0, 6) when not asked for
    uv: np.ndarray                 # (k, 2) pixels
    points: np.ndarray             # (k, 3) in the rig frame
    local: np.ndarray              # (k, 3) in the camera's frame
    z: np.ndarray                  # (k,) depths
    normals: np.ndarray            # (k, 2) outline normals; (0, 2) when not asked for
    off_image: int                 # samples behind the camera or off the image
    occluded: int                  # samples on hidden pixels


#: The hidden pixels of a view with no occluders.
_NO_PIXELS = np.zeros((1, 1), dtype=bool)


@lru_cache(maxsize=4096)
def _picks(count: int, stride: int) -> np.ndarray:
    """The ``stride`` of ``count`` contour samples a strided evaluation keeps, evenly
    spaced from the first to the last (read-only: one array serves every call)."""
    pick = np.linspace(0, count - 1, stride).astype(int)
    pick.flags.writeable = False
    return pick


@compiled
def _seen(points_O: np.ndarray, vertices: np.ndarray, edge_vertices: np.ndarray,
          sample_edges: np.ndarray, samples: np.ndarray, front: np.ndarray, T: np.ndarray,
          offset: float, focal: float, cx: float, cy: float, width: int, height: int,
          border: float, hidden: np.ndarray, any_hidden: bool, table: np.ndarray,
          table_width: int, table_height: int, u0: int, v0: int, jacobian: bool,
          with_normals: bool) -> tuple:
    """:meth:`OutlineResiduals.seen`, compiled: the fields of :class:`Seen`."""
    n = len(samples)
    index = np.empty(n, dtype=np.intp)
    uv, points, local, z = np.empty((n, 2)), np.empty((n, 3)), np.empty((n, 3)), np.empty(n)
    off_image = occluded = k = 0
    for i in range(n):
        x, y, depth = transformed(T, points_O[samples[i]])
        u, v = focal * (x - offset) / depth + cx, focal * y / depth + cy
        if not (depth > 1e-3 and u >= border and v >= border and u <= width - 1 - border
                and v <= height - 1 - border):
            off_image += 1
            continue
        if any_hidden and hidden[int(np.rint(v)), int(np.rint(u))]:
            occluded += 1
            continue
        index[k] = i
        uv[k, 0], uv[k, 1] = u, v
        points[k, 0], points[k, 1], points[k, 2] = x, y, depth
        local[k, 0], local[k, 1], local[k, 2] = x - offset, y, depth
        z[k] = depth
        k += 1
    index, uv, points, local, z = index[:k], uv[:k], points[:k], local[:k], z[:k]
    value, gradient = sample_table(table, table_width, table_height, u0, v0, uv)
    rows = jacobian_rows(gradient, points, local, z, focal) if jacobian else np.empty((0, 6))
    normals = np.empty((0, 2))
    if with_normals:
        ends = np.empty((3, k, 2))
        for j in range(k):
            edge = sample_edges[samples[index[j]]]
            corners = (edge_vertices[edge, 0], edge_vertices[edge, 1], front[index[j]])
            for c in range(3):
                x, y, depth = transformed(T, vertices[corners[c]])
                ends[c, j, 0] = focal * (x - offset) / depth + cx
                ends[c, j, 1] = focal * y / depth + cy
        normals = edge_normals(ends[0], ends[1], ends[2])
    return index, value, rows, uv, points, local, z, normals, off_image, occluded


@compiled
def _consistency(pixel: np.ndarray, index: np.ndarray, outline_pixels: np.ndarray,
                 outline_sides: np.ndarray, normals: np.ndarray, uv: np.ndarray,
                 points: np.ndarray, local: np.ndarray, z: np.ndarray, focal: float,
                 weight: float, jacobian: bool) -> tuple[np.ndarray, np.ndarray]:
    """:meth:`OutlineResiduals.consistency`'s errors and rows of the (outline pixel,
    seen sample) pairs ``pixel``, ``index``, compiled."""
    wrong = np.empty(len(pixel), dtype=np.intp)
    error = np.empty(len(pixel))
    count = 0
    for j in range(len(pixel)):
        q, s = pixel[j], index[j]
        signed = (normals[s, 0] * (outline_pixels[q, 0] - uv[s, 0])
                  + normals[s, 1] * (outline_pixels[q, 1] - uv[s, 1]))     # > 0: outside
        if outline_sides[q] * signed > 0:
            wrong[count] = j
            error[count] = weight * (outline_sides[q] * signed)
            count += 1
    if not jacobian:
        return error[:count], np.empty((0, 6))
    which = index[wrong[:count]]
    rows = jacobian_rows(normals[which], points[which], local[which], z[which], focal)
    for j in range(count):
        factor = -weight * outline_sides[pixel[wrong[j]]]
        for c in range(6):
            rows[j, c] = factor * rows[j, c]
    return error[:count], rows


__all__ = ["FitOptions", "Fit", "OutlineResiduals", "Seen", "huber", "huber_sum",
           "jacobian_rows", "normal_equations"]
