"""Tracking on correspondence lines (the scheme of RBOT, SRT3D and ICG, on binary masks).

The model's outline points are projected into each camera with their image normals:
at the first, coarsest scale those of the viewpoint nearest the camera (the
sparse-viewpoint model, :mod:`..viewpoints`), at the finer ones the mesh's contour
generator from the camera itself (:func:`..viewpoints.exact_outline`; a viewpoint is a
mesh edge or so off the camera's own outline). Along each normal a line of the mask is
sampled bilinearly, ``line_px`` px each side at the first scale; the mask's outline on
it is the crossing of ½ nearest the point, refined by regula falsi on the bilinear
profile to a few thousandths of a pixel. A point's residual is its signed distance (px)
along the line to that crossing, positive outside the mask, and its Jacobian row is the
pinhole Jacobian along the line times [P × a, a] (:func:`~.residuals.jacobian_rows`).
At the finest scale the mask's side is added: the pixel centres either side of each
crossing must lie on their own side of the model's outline there (the consistency of
:mod:`.residuals`, on the lines).

Gauss-Newton steps on both views at once, with Huber weights and the object's unseen
symmetry turns held, update the pose motor in the algebra, M ← exp(-½ (ω I_e + v∧e∞))
M (eqs. 17-19); the lines halve from scale to scale, coarse to fine. Nothing is
rendered, and no outline test runs in the loop.
"""

from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.spatial import cKDTree

from ...cga import Motor, normalize_motor, to_matrix, twist_motor
from ..compiled import compiled
from ..rig import StereoRigParams
from ..silhouette import Projection, SilhouetteModel
from ..viewpoints import Viewpoints, exact_outline, interior_edges
from .config import EstimatorConfig
from .residuals import jacobian_rows, normal_equations
from .views import project, transformed

#: Regula-falsi steps that refine each line's crossing.
_FALSI_STEPS = 2
#: The bias models each ``mask_bias`` fits with the pose, each the names of the values
#: it fits (:class:`MaskBias`); of two, the one judged better is kept.
BIAS_MODELS: dict[str, tuple[tuple[str, ...], ...]] = {
    "none": ((),), "offset": (("offset", "grid"),), "shift": (("shift",),),
    "offset or shift": (("offset", "grid"), ("shift",))}
#: Neighbouring outline normals turned by more than 45 degrees make a corner
#: (:meth:`MaskBias.at_corners`).
_CORNER_COSINE = float(np.cos(np.radians(45.0)))
#: Samples each side of a line's centre at every scale (the step is the half-length
#: over this, at least a pixel).
_SAMPLES_PER_SIDE = 8


@dataclass(frozen=True, eq=False)
class MaskBias:
    """The masks' bias (px) the lines fit with the pose, by name: ``offset`` moves both
    cameras' outlines outward along their normals (a segmentation that grows or shrinks
    the object), and ``grid`` by a further cos 4θ, θ the normal's angle in the image (the
    fourfold anisotropy of anything done to a mask on the square pixel lattice: a
    distance or a structuring element reaches farther along the axes or the
    diagonals); ``shift`` moves the right camera's along +u (a disparity error)."""

    names: tuple[str, ...] = ()
    values: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @classmethod
    def zero(cls, names: tuple[str, ...]) -> "MaskBias":
        """No bias yet, of the values ``names``."""
        return cls(names, np.zeros(len(names)))

    def columns(self, camera: np.ndarray, nu: np.ndarray, nv: np.ndarray) -> np.ndarray:
        """(n, b): how far each point's line centre moves along its unit normal (nu, nv)
        per pixel of each value; ``camera`` 0 left, 1 right."""
        if not self.names:
            return np.zeros((len(camera), 0))
        each = {"offset": np.ones(len(camera)), "grid": nu**4 - 6 * nu**2 * nv**2 + nv**4,
                "shift": np.where(camera == 1, nu, 0.0)}
        return np.stack([each[name] for name in self.names], axis=1)

    def moved(self, u: np.ndarray, v: np.ndarray, nu: np.ndarray, nv: np.ndarray,
              camera: np.ndarray, columns: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The line centres (u, v) of points with unit normals (nu, nv) moved by the bias:
        along the normals by the offset and grid terms, the right camera's along +u by
        the shift; ``columns`` are :meth:`columns` of the points."""
        along = np.zeros(len(u))
        for k, (name, value) in enumerate(zip(self.names, self.values)):
            if name == "shift":
                u = u + value * (camera == 1)
            else:
                along += value * columns[:, k]
        return u + along * nu, v + along * nv

    def at_corners(self, u: np.ndarray, v: np.ndarray, du: np.ndarray, dv: np.ndarray,
                   camera: np.ndarray) -> np.ndarray:
        """Which points (pixels u, v; outline normals du, dv, not normalised) are at a
        corner of their camera's outline, where the outline offset is not each point
        moved along its own normal: a shrunk mask cuts a convex corner off (and a grown
        one fills a concave one), so a point within about the offset of it meets the
        other side. Those whose neighbours within 2 (|offset| + |grid|) + 1 px have normals
        turned by more than 45 degrees from theirs; none without an offset."""
        near = np.zeros(len(u), dtype=bool)
        if "offset" not in self.names:
            return near
        radius = 2.0 * sum(abs(value) for name, value in zip(self.names, self.values)
                           if name != "shift") + 1.0
        normals = np.stack([du, dv], axis=1) / np.hypot(du, dv)[:, None]
        for k in (0, 1):
            index = np.flatnonzero(camera == k)
            pairs = cKDTree(np.stack([u[index], v[index]], axis=1)).query_pairs(
                radius, output_type="ndarray")
            if len(pairs):
                turned = np.sum(normals[index[pairs[:, 0]]] * normals[index[pairs[:, 1]]],
                                axis=1) < _CORNER_COSINE
                near[index[pairs[turned].ravel()]] = True
        return near

    def limits(self, config: EstimatorConfig) -> np.ndarray:
        """(b,) px: each value's limit, ``mask_shift_px`` for the shift and
        ``mask_offset_px`` for the rest."""
        return np.array([config.mask_shift_px if name == "shift" else config.mask_offset_px
                         for name in self.names])

    def pushed_past(self, step: np.ndarray, config: EstimatorConfig) -> np.ndarray:
        """(b,) bool: the values at their limits that ``step`` would push beyond them."""
        return (np.abs(self.values) >= self.limits(config) - 1e-9) & (step * self.values > 0)

    def stepped(self, step: np.ndarray, config: EstimatorConfig) -> "MaskBias":
        """The bias moved by ``step`` (b,), each value held within its limit."""
        limit = self.limits(config)
        return MaskBias(self.names, np.clip(self.values + step, -limit, limit))

    def as_dict(self) -> dict[str, float]:
        """{name: px}."""
        return {name: float(value) for name, value in zip(self.names, self.values)}


@dataclass
class LineFit:
    """The correspondence lines of the model at one pose, over both cameras."""

    residuals: np.ndarray          # (k,) px, of the lines that cross the mask's outline
    rows: np.ndarray               # (k, 6) their Jacobian in the pose's twist
    #: (k, b) their Jacobian in the masks' bias (:meth:`MaskBias.columns`).
    bias_rows: np.ndarray
    errors: np.ndarray             # what is minimised: the residuals and the mask's side
    jacobian: np.ndarray           # (m, 6 + b) of ``errors``, in the twist and the bias
    #: Lines inside the images, not hidden and not at a corner an offset cuts
    #: (:meth:`MaskBias.at_corners`).
    lines: int
    #: Points off the images (or within border_px of their border), behind the camera,
    #: or whose edge is seen end on (no image normal).
    off_image: int
    occluded: int                  # points on hidden pixels
    #: The points in the images and not hidden: their cameras (n,) (0 left, 1 right),
    #: pixels (n, 2) and outline normals (n, 2).
    in_image: tuple[np.ndarray, np.ndarray, np.ndarray]
    #: Which of those (indices, (k,)) have a line that crosses the outline: the
    #: residuals' and rows' points.
    crossed: np.ndarray
    bias: MaskBias                 # the masks' bias the lines were taken at

    @property
    def full_rows(self) -> np.ndarray:
        """(k, 6 + b): the residuals' Jacobian in the twist and the bias."""
        return np.hstack([self.rows, self.bias_rows])

    def outline(self, camera: int) -> tuple[np.ndarray, np.ndarray]:
        """(pixels, normals) of the points in the images seen by ``camera`` (0, 1)."""
        which, uv, normals = self.in_image
        return uv[which == camera], normals[which == camera]

    @property
    def rms(self) -> float:
        """RMS residual (px) of the lines that cross the outline; inf with none."""
        return float(np.sqrt(np.mean(self.residuals**2))) if len(self.residuals) else np.inf


@dataclass
class ProjectedOutline:
    """Outline points of O projected into the two cameras (:func:`project_outline`)."""

    points: np.ndarray             # (n, 3) in the rig frame
    local: np.ndarray              # (n, 3) in their camera's frame
    camera: np.ndarray             # (n,) 0 left, 1 right
    u: np.ndarray                  # (n,) px
    v: np.ndarray
    #: (n,) the outline's outward image normals, not normalised: the projected tangent
    #: turned a quarter, towards the image of tangent × ray.
    du: np.ndarray
    dv: np.ndarray
    #: (n,) in front of the camera, with an image normal (an edge not seen end on), and
    #: at least ``border`` px inside the image.
    inside: np.ndarray


def project_outline(points_O: np.ndarray, tangents_O: np.ndarray, split: int,
                    T: np.ndarray, rig: StereoRigParams, border: float) -> ProjectedOutline:
    """The outline points ``points_O`` (n, 3) of O and their edges' directions
    ``tangents_O`` (n, 3), oriented as
    :meth:`~..silhouette.SilhouetteModel.outline_tangents` orients them, with the object
    at T (4x4, rig frame): the first ``split`` seen by the left camera, the rest by the
    right (the pinhole model of :func:`.views.project`). Compiled with Numba."""
    return ProjectedOutline(*_project_outline(
        np.ascontiguousarray(points_O, dtype=float),
        np.ascontiguousarray(tangents_O, dtype=float), int(split),
        np.ascontiguousarray(T, dtype=float), float(rig.focal),
        float(rig.principal_point[0]), float(rig.principal_point[1]), float(rig.baseline),
        int(rig.width), int(rig.height), float(border)))


@compiled
def _project_outline(points_O: np.ndarray, tangents_O: np.ndarray, split: int, T: np.ndarray,
                     focal: float, cx: float, cy: float, baseline: float, width: int,
                     height: int, border: float) -> tuple[np.ndarray, ...]:
    """:func:`project_outline`, compiled: the fields of :class:`ProjectedOutline`."""
    n = len(points_O)
    points, local = np.empty((n, 3)), np.empty((n, 3))
    camera = np.zeros(n, dtype=np.intp)
    u, v, du, dv = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    inside = np.empty(n, dtype=np.bool_)
    for k in range(n):
        x, y, z = transformed(T, points_O[k])
        d = tangents_O[k]
        tx = T[0, 0] * d[0] + T[0, 1] * d[1] + T[0, 2] * d[2]
        ty = T[1, 0] * d[0] + T[1, 1] * d[1] + T[1, 2] * d[2]
        tz = T[2, 0] * d[0] + T[2, 1] * d[1] + T[2, 2] * d[2]
        points[k, 0], points[k, 1], points[k, 2] = x, y, z
        if k >= split:
            camera[k] = 1
            x -= baseline
        local[k, 0], local[k, 1], local[k, 2] = x, y, z
        u[k], v[k] = focal * x / z + cx, focal * y / z + cy
        # The image motions of the point along the tangent and along tangent × ray.
        tu, tv = focal / z * (tx - x * tz / z), focal / z * (ty - y * tz / z)
        ox, oy, oz = ty * z - tz * y, tz * x - tx * z, tx * y - ty * x
        out_u, out_v = focal / z * (ox - x * oz / z), focal / z * (oy - y * oz / z)
        flip = -1.0 if tv * out_u - tu * out_v < 0 else 1.0
        du[k], dv[k] = tv * flip, -tu * flip
        inside[k] = (z > 1e-3 and tu * tu + tv * tv > 1e-18 and u[k] >= border
                     and v[k] >= border and u[k] <= width - 1 - border
                     and v[k] <= height - 1 - border)
    return points, local, camera, u, v, du, dv, inside


@compiled
def _sample(masks: np.ndarray, layer: int, u: float, v: float) -> float:
    """The bilinear sample of mask ``layer`` of ``masks`` (c, h, w) at (u, v), pixel
    centres at integers; beyond the mask, its edge's value."""
    h, w = masks.shape[1], masks.shape[2]
    u = min(u, w - 1.000001) if u >= 0.0 else 0.0           # NaN to 0: never out of bounds
    v = min(v, h - 1.000001) if v >= 0.0 else 0.0
    i, j = int(u), int(v)
    fu, fv = u - i, v - j
    top = masks[layer, j, i] + fu * (float(masks[layer, j, i + 1]) - masks[layer, j, i])
    bottom = masks[layer, j + 1, i] + fu * (float(masks[layer, j + 1, i + 1])
                                            - masks[layer, j + 1, i])
    return top + fv * (bottom - top)


@compiled
def _crossings(masks: np.ndarray, u: np.ndarray, v: np.ndarray, nu: np.ndarray,
               nv: np.ndarray, layer: np.ndarray, half_length: float
               ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`crossings`, compiled: one line at a time, its samples taken from the
    point outwards until the nearest crossing is found (of two as near, the inner
    one's of the lower index, as a scan from one end would keep)."""
    step = max(1.0, half_length / _SAMPLES_PER_SIDE)
    count = int(np.ceil(half_length / step))
    found = np.empty(len(u), dtype=np.intp)
    edge = np.empty(len(u))
    values = np.empty(2 * count + 1)
    crossed = 0
    for p in range(len(u)):
        values[:] = np.nan
        nearest = -1
        # The gaps between samples s and s + 1, nearest the point first: count - 1 - d
        # and count + d are both d + ½ steps from it.
        for d in range(count):
            for s in (count - 1 - d, count + d):
                for at in (s, s + 1):
                    if np.isnan(values[at]):
                        offset = step * (at - count)
                        values[at] = _sample(masks, layer[p], u[p] + offset * nu[p],
                                             v[p] + offset * nv[p])
                if values[s] >= 0.5 > values[s + 1]:
                    nearest = s
                    break
            if nearest >= 0:
                break
        if nearest < 0:
            continue
        low = step * (nearest - count)
        high = low + step
        a, c = values[nearest], values[nearest + 1]
        for _ in range(_FALSI_STEPS):
            at = low + (a - 0.5) / max(a - c, 1e-12) * (high - low)
            value = _sample(masks, layer[p], u[p] + at * nu[p], v[p] + at * nv[p])
            if value >= 0.5:
                low, a = at, value
            else:
                high, c = at, value
        found[crossed] = p
        edge[crossed] = low + (a - 0.5) / max(a - c, 1e-12) * (high - low)
        crossed += 1
    return found[:crossed], edge[:crossed]


def crossings(masks: np.ndarray, u: np.ndarray, v: np.ndarray, nu: np.ndarray,
              nv: np.ndarray, layer: np.ndarray, half_length: float
              ) -> tuple[np.ndarray, np.ndarray]:
    """Where the masks' outlines cross the lines through points (u, v) along unit
    directions (nu, nv), within ``half_length`` px of the points: the crossings of ½,
    from inside to outside, of the masks (c, h, w) (``layer`` the points' images)
    sampled bilinearly (pixel centres at integers, the edge's value beyond a mask) at
    ``half_length / 8`` px steps (at least 1 px), the one nearest each point.

    Returns
    -------
    (found, edge) : ((k,) int, (k,) float)
        The indices of the lines that cross, and the crossing's signed distance (px)
        along each from its point, refined by two steps of regula falsi on the bilinear
        profile (piecewise linear between the pixel grid's lines). There the profile is
        within a few thousandths of ½; it rises by about 1 a pixel across the outline, so
        the crossing is as many pixels off.

    Compiled with Numba (its time beside numpy's: ``benchmarks/bench_kernels.py``).
    """
    if masks.ndim != 3 or masks.dtype.kind not in "buif":
        raise ValueError(f"masks must be (c, h, w) numbers; got {masks.shape} {masks.dtype}")
    if masks.dtype != np.uint8:
        masks = masks.astype(np.uint8) if masks.dtype == bool else masks.astype(float)
    lines = [np.ascontiguousarray(a, dtype=float) for a in (u, v, nu, nv)]
    layer = np.ascontiguousarray(layer, dtype=np.intp)
    if not all(np.all(np.isfinite(a)) for a in lines):
        raise ValueError("the lines' points and directions must be finite")
    if len(layer) and not (0 <= layer.min() and layer.max() < len(masks)):
        raise ValueError(f"layer must index the {len(masks)} masks; got {layer.min()} to "
                         f"{layer.max()}")
    return _crossings(masks, *lines, layer, float(half_length))


@compiled
def _line_terms(masks: np.ndarray, u: np.ndarray, v: np.ndarray, nu: np.ndarray,
                nv: np.ndarray, layer: np.ndarray, half_length: float, points: np.ndarray,
                local: np.ndarray, z: np.ndarray, columns: np.ndarray, focal: float,
                side_weight: float) -> tuple[np.ndarray, ...]:
    """:meth:`LineTracker.evaluate`'s lines, compiled: of the points (u, v) with unit
    normals (nu, nv) in their cameras ``layer``, at rig-frame ``points`` (camera-frame
    ``local``, depths z), and their bias ``columns`` (n, b): the lines that cross the
    mask's outline (:func:`crossings`), the crossings' distances, the twist's Jacobian
    rows (:func:`~.residuals.jacobian_rows`), and what is minimised with its Jacobian
    in the twist and the bias: the residuals, then, with a ``side_weight``, the pixel
    centres either side of each crossing that lie on the wrong side of the model's
    outline, by how far (those half a pixel in, then those half a pixel out)."""
    found, edge = _crossings(masks, u, v, nu, nv, layer, half_length)
    k, b = len(found), columns.shape[1]
    h, w = masks.shape[1], masks.shape[2]
    # Each crossing's pixel centre half a pixel in (a = 0) and out (a = 1): its side, and
    # how far it lies on the wrong side of the model's outline (0 where it does not).
    sides, wrong = np.zeros((2, k)), np.zeros((2, k))
    count = k
    if side_weight > 0:
        for a in range(2):
            along = a - 0.5
            for j in range(k):
                p = found[j]
                pu = min(max(int(np.rint(u[p] + (edge[j] + along) * nu[p])), 0), w - 1)
                pv = min(max(int(np.rint(v[p] + (edge[j] + along) * nv[p])), 0), h - 1)
                sides[a, j] = 1.0 if masks[layer[p], pv, pu] > 0 else -1.0
                signed = sides[a, j] * ((pu - u[p]) * nu[p] + (pv - v[p]) * nv[p])
                if signed > 0:
                    wrong[a, j] = signed
                    count += 1
    # The crossing lines' normals, rig-frame and camera-frame points and depths.
    normals, rig_points = np.empty((k, 2)), np.empty((k, 3))
    camera_points, depth = np.empty((k, 3)), np.empty(k)
    for j in range(k):
        p = found[j]
        normals[j, 0], normals[j, 1], depth[j] = nu[p], nv[p], z[p]
        for c in range(3):
            rig_points[j, c], camera_points[j, c] = points[p, c], local[p, c]
    row = jacobian_rows(normals, rig_points, camera_points, depth, focal)
    errors = np.empty(count)
    jacobian = np.empty((count, 6 + b))        # the first k rows: the residuals' own
    for j in range(k):
        errors[j] = -edge[j]
        for c in range(6):
            jacobian[j, c] = row[j, c]
        for c in range(b):
            jacobian[j, 6 + c] = columns[found[j], c]
    m = k
    for a in range(2):
        for j in range(k):
            if wrong[a, j] > 0:
                errors[m] = side_weight * wrong[a, j]
                for c in range(6 + b):
                    jacobian[m, c] = -side_weight * sides[a, j] * jacobian[j, c]
                m += 1
    return found, edge, row, errors, jacobian


def _revisited(visited: list[tuple[Motor, LineFit]], M: Motor, fit: LineFit, settle: float
               ) -> list[tuple[Motor, LineFit]] | None:
    """The cycle Gauss-Newton has entered at the finest scale, if M (whose lines are
    ``fit``) is within ``settle`` px RMS of a pose it ``visited`` before, with the same
    masks' bias: the visited poses from that one on (the outline jumps from mesh edge to
    edge, and the mask's side term switches on and off, so the steps can alternate
    between two or three poses for good); None if M is new."""
    if not visited:
        return None
    T = to_matrix(M)
    earlier = np.stack([to_matrix(old) for old, _ in visited])
    turn = T[:3, :3] @ np.transpose(earlier[:, :3, :3], (0, 2, 1))
    # The twist from each earlier pose to M, to first order (x -> R x + t is
    # x + ω × x + v; ω from R's skew part), for turns under a right angle; a larger one
    # is no revisit.
    omega = 0.5 * np.stack([turn[:, 2, 1] - turn[:, 1, 2], turn[:, 0, 2] - turn[:, 2, 0],
                            turn[:, 1, 0] - turn[:, 0, 1]], axis=1)
    twists = np.hstack([omega, T[:3, 3] - np.einsum("kij,kj->ki", turn, earlier[:, :3, 3])])
    bias = fit.bias.values - np.stack([old.bias.values for _, old in visited])
    motion = np.sqrt(np.mean((twists @ fit.rows.T + bias @ fit.bias_rows.T) ** 2, axis=1))
    again = np.flatnonzero((motion < settle) & (np.trace(turn, axis1=1, axis2=2) > 1.0))
    return None if not len(again) else visited[int(again[0]):]


@dataclass
class Cameras:
    """The two cameras' masks and hidden pixels, stacked for one pass over both."""

    masks: np.ndarray              # (2, h, w) uint8
    hidden: np.ndarray | None      # (2, h, w) bool, or None with no occluders

    @classmethod
    def of(cls, masks: list[np.ndarray], hidden: list[np.ndarray | None]) -> "Cameras":
        """From the checked masks (bool) and grown occluders (bool or None)."""
        stacked = np.stack(masks).astype(np.uint8)
        if all(hide is None for hide in hidden):
            return cls(stacked, None)
        return cls(stacked, np.stack([np.zeros(stacked.shape[1:], dtype=bool) if hide is None
                                      else hide for hide in hidden]))


class LineTracker:
    """Tracks an object's pose on correspondence lines of its two masks.

    Parameters
    ----------
    model : SilhouetteModel
        The object's, for its exact outline at the finest scale.
    viewpoints : Viewpoints
        Its sparse-viewpoint model (the coarse scales' outlines; the outline test of a
        non-convex model).
    rig : StereoRigParams
    config : EstimatorConfig
        ``line_px``, ``line_scales``, ``line_iterations``, ``line_polish_iterations``,
        ``line_settle_px``, ``line_probe_px``, ``viewpoint_points``, ``huber_px``,
        ``border_px``, ``consistency_weight``, ``mask_offset_px``, ``mask_shift_px``.
    hold_unseen : callable
        ``hold_unseen(H, M) -> H``: the Gauss-Newton matrix stiffened along the turns the
        object's symmetry leaves unseen (:meth:`~.solver.Solver.hold_unseen`), so they
        get no step.
    """

    def __init__(self, model: SilhouetteModel, viewpoints: Viewpoints, rig: StereoRigParams,
                 config: EstimatorConfig,
                 hold_unseen: Callable[[np.ndarray, Motor], np.ndarray]) -> None:
        self.model = model
        self.viewpoints = viewpoints
        self.rig = rig
        self.config = config
        self.hold_unseen = hold_unseen

    def evaluate(self, M: Motor, cameras: Cameras, half_length: float,
                 finest: bool = True, exact: bool = True,
                 interior: list[np.ndarray] | None = None,
                 bias: MaskBias = MaskBias()) -> LineFit:
        """The lines of the model at M (object in the rig frame) in both ``cameras``,
        each ``half_length`` px either side of its point: of the exact outlines
        (:func:`~..viewpoints.exact_outline`, less each camera's ``interior`` edges if
        given), or of the nearest viewpoints' if not ``exact``; with the mask's side if
        ``finest``. ``bias``: the masks' bias, which moves the points' line centres; none
        by default."""
        rig, config = self.rig, self.config
        T = to_matrix(M)
        seen = self.seen_from(T)
        if exact:
            count = self.config.viewpoint_points
            outlines = [exact_outline(self.model, self.viewpoints, centre, count, projection,
                                      None if interior is None else interior[k])
                        for k, (centre, projection) in enumerate(seen)]
        else:
            outlines = [self.viewpoints.outline(centre) for centre, _ in seen]
        split = len(outlines[0][0])
        seen_points = project_outline(np.concatenate([outlines[0][0], outlines[1][0]]),
                                      np.concatenate([outlines[0][1], outlines[1][1]]),
                                      split, T, rig, config.border_px)
        points, local, camera = seen_points.points, seen_points.local, seen_points.camera
        u, v, du, dv = seen_points.u, seen_points.v, seen_points.du, seen_points.dv
        inside, z = seen_points.inside, local[:, 2]
        norm = np.hypot(du, dv)
        off_image = int(len(u) - np.count_nonzero(inside))
        occluded = 0
        if cameras.hidden is not None:
            pixel_u = np.round(u[inside]).astype(np.intp)
            pixel_v = np.round(v[inside]).astype(np.intp)
            covered = np.zeros(len(u), dtype=bool)
            covered[inside] = cameras.hidden[camera[inside], pixel_v, pixel_u]
            occluded = int(np.count_nonzero(covered))
            inside &= ~covered
        inside[inside] = ~bias.at_corners(u[inside], v[inside], du[inside], dv[inside],
                                          camera[inside])
        keep = np.flatnonzero(inside)
        lines = len(keep)
        u, v, camera = u[keep], v[keep], camera[keep]
        nu, nv = du[keep] / norm[keep], dv[keep] / norm[keep]
        columns = bias.columns(camera, nu, nv)
        u, v = bias.moved(u, v, nu, nv, camera, columns)
        in_image = (camera, np.stack([u, v], axis=1), np.stack([nu, nv], axis=1))
        found, edge, row, errors, jacobian = _line_terms(
            cameras.masks, u, v, nu, nv, camera, float(half_length), points[keep],
            local[keep], z[keep], columns, float(rig.focal),
            config.consistency_weight if finest else 0.0)
        return LineFit(-edge, row, columns[found], errors, jacobian, lines, off_image, occluded,
                       in_image, found, bias)

    def track(self, M: Motor, masks: list[np.ndarray], hidden: list[np.ndarray | None],
              biases: tuple[str, ...] = ()) -> tuple[Motor, LineFit, int]:
        """Gauss-Newton on the lines from M, coarse to fine: ``line_scales`` scales of
        up to ``line_iterations`` steps, the lines halving from ``line_px``; then, if the
        finest lines' RMS exceeds ``line_probe_px``, the probe (:meth:`probe`).
        ``masks``: the checked (left, right) masks; ``hidden``: their grown occluders or
        Nones. The masks' bias values ``biases`` (:class:`MaskBias`) are fitted with the
        pose, from none. Returns (motor, the finest lines at it, with the bias, steps
        taken)."""
        config = self.config
        cameras = Cameras.of(masks, hidden)
        steps = 0
        half = config.line_px
        bias = MaskBias.zero(biases)
        for scale in range(config.line_scales - 1):
            M, fit, n = self.descend(M, bias, cameras, half, scale)
            bias = fit.bias
            steps += n
            half /= 2
        M, fit, n = self.descend(M, bias, cameras, half, config.line_scales - 1)
        steps += n
        if fit.rms > config.line_probe_px and len(fit.rows) >= 6 + len(biases):
            M, fit, n = self.probe(M, fit, cameras, half)
            steps += n
        return M, fit, steps

    def descend(self, M: Motor, bias: MaskBias, cameras: Cameras, half: float, scale: int
                ) -> tuple[Motor, LineFit, int]:
        """Up to ``line_iterations`` Gauss-Newton steps of one scale (0 the coarsest, on
        the viewpoints' outlines unless it is also the finest; ``line_polish_iterations``
        at the finest, on the exact outline), its lines ``half`` px each side, from M and
        the masks' ``bias``. The scale ends on a step that moves the points by less than
        ``line_settle_px`` RMS, doubled for each scale coarser than the finest; at the
        finest such a step is not taken, so the fit returned is M's own; the finest also
        ends where its steps come back to a pose they visited, on the pose of that
        cycle whose lines have the smallest RMS residual (:func:`_revisited`). The Huber
        threshold is ``huber_px`` at the finest scale and doubles with each coarser one.
        Each bias value is held within its limit (:meth:`MaskBias.stepped`). A non-convex
        model's hidden edges (:meth:`interior`) are taken at the finest scale's start and
        again where it settles; if they changed there, the finest scale runs once more on
        the new ones.
        Returns (motor, its fit, which holds the bias, steps taken)."""
        coarser = self.config.line_scales - 1 - scale
        if coarser or self.model.convex:
            return self.steps(M, bias, cameras, half, coarser, None)
        interior = self.interior(M)
        M, fit, steps = self.steps(M, bias, cameras, half, 0, interior)
        fresh = self.interior(M)
        if all(np.array_equal(old, new) for old, new in zip(interior, fresh)):
            return M, fit, steps
        M, fit, more = self.steps(M, fit.bias, cameras, half, 0, fresh)
        return M, fit, steps + more

    def steps(self, M: Motor, bias: MaskBias, cameras: Cameras, half: float, coarser: int,
              interior: list[np.ndarray] | None) -> tuple[Motor, LineFit, int]:
        """The Gauss-Newton steps of :meth:`descend` on a scale ``coarser`` scales above
        the finest, with the ``interior`` edges of a non-convex model left out."""
        config = self.config
        finest = coarser == 0
        delta = config.huber_px * 2.0**coarser
        settle = config.line_settle_px * 2.0**coarser
        exact = finest or coarser < config.line_scales - 1
        unknowns = 6 + len(bias.names)
        steps = 0
        visited: list[tuple[Motor, LineFit]] = []
        for _ in range(config.line_polish_iterations if finest else config.line_iterations):
            fit = self.evaluate(M, cameras, half, finest, exact, interior, bias)
            if len(fit.residuals) < unknowns:
                return M, fit, steps
            if finest:
                cycle = _revisited(visited, M, fit, settle)
                if cycle is not None:
                    best_M, best_fit = min(cycle + [(M, fit)], key=lambda pair: pair[1].rms)
                    return best_M, best_fit, steps
                visited.append((M, fit))
            H, g = normal_equations(fit.jacobian, fit.errors, delta)
            H[:6, :6] = self.hold_unseen(H[:6, :6], M)
            H += 1e-9 * np.trace(H) * np.eye(unknowns)
            step = -np.linalg.solve(H, g)
            held = bias.pushed_past(step[6:], config)
            if held.any():                  # at their limits: solved for the rest alone
                free = np.concatenate([np.ones(6, dtype=bool), ~held])
                step = np.zeros(unknowns)
                step[free] = -np.linalg.solve(H[np.ix_(free, free)], g[free])
            motion = float(np.sqrt(np.mean((fit.full_rows @ step) ** 2)))
            if finest and motion < settle:
                return M, fit, steps
            M = normalize_motor(twist_motor(step[:6]) * M)
            bias = bias.stepped(step[6:], config)
            steps += 1
            if motion < settle:
                break
        if finest:
            return M, self.evaluate(M, cameras, half, True, exact, interior, bias), steps
        return M, replace(fit, bias=bias), steps

    def interior(self, M: Motor) -> list[np.ndarray]:
        """Per camera, the contour edges a non-convex model's solid hides at M, by its own
        outline test (:func:`~..viewpoints.interior_edges`): the finest scale's, taken at
        its start and where it settles (:meth:`descend`)."""
        shape = (self.rig.height, self.rig.width)
        return [interior_edges(self.model, centre, projection, shape)
                for centre, projection in self.seen_from(to_matrix(M))]

    def seen_from(self, T: np.ndarray) -> list[tuple[np.ndarray, Projection]]:
        """For the left and the right camera, with the object at T (4x4, rig frame): the
        camera's centre in O and the projection of points of O into its image."""
        rig = self.rig
        R, t = T[:3, :3], T[:3, 3]

        def projection(offset: float) -> Projection:
            def project_O(points_O: np.ndarray) -> np.ndarray:
                return project(rig, points_O @ R.T + t, offset)[0]
            return project_O

        return [(R.T @ ([offset, 0.0, 0.0] - t), projection(offset))
                for offset in (0.0, rig.baseline)]

    def probe(self, M: Motor, fit: LineFit, cameras: Cameras, half: float
              ) -> tuple[Motor, LineFit, int]:
        """Restart the finest scale from either side of M along the direction its
        lines pin least, a step that moves them by 1 px RMS, and keep the fit of
        smallest RMS: a cap seen nearly edge-on leaves shallow false minima a degree or
        so from the true one, as it does for the contour fit (:meth:`.solver.Solver.probe`).
        The masks' bias starts from the fit's. Returns (motor, fit, steps taken)."""
        H = fit.full_rows.T @ fit.full_rows
        H[:6, :6] = self.hold_unseen(H[:6, :6], M)
        # The pose's direction with the bias refitted along it (the Schur complement).
        to_bias = -np.linalg.pinv(H[6:, 6:]) @ H[6:, :6]
        values, vectors = np.linalg.eigh(H[:6, :6] + H[:6, 6:] @ to_bias)
        twist = vectors[:, 0] * np.sqrt(len(fit.rows) / max(values[0], 1e-12))
        best, spent = (M, fit), 0
        for sign in (1.0, -1.0):
            start = normalize_motor(twist_motor(sign * twist) * M)
            bias = fit.bias.stepped(sign * to_bias @ twist, self.config)
            candidate, candidate_fit, n = self.descend(start, bias, cameras, half,
                                                       self.config.line_scales - 1)
            spent += n
            if candidate_fit.rms < best[1].rms:
                best = (candidate, candidate_fit)
        return best[0], best[1], spent


__all__ = ["BIAS_MODELS", "Cameras", "LineFit", "LineTracker", "MaskBias", "ProjectedOutline",
           "crossings", "project_outline"]
