"""The two cameras' data for the fit: each mask, its signed distance and outline pixels,
the pixels hidden by occluders; the checks of the masks the caller gives; and the
pinhole projection (with its Jacobian's ingredients) that matches Drake's images."""

from dataclasses import dataclass

import cv2
import numpy as np

from ..compiled import compiled
from ..distance import SignedDistance
from ..rig import StereoRigParams

SIDES = ("left", "right")


@dataclass
class View:
    """One camera's data for the fit."""

    offset: float                     # the camera's x in the rig frame (0 or baseline)
    mask: np.ndarray
    distance: SignedDistance
    hidden: np.ndarray | None         # occluders, dilated, or None
    outline_pixels: np.ndarray        # (K, 2) (u, v) of pixels next to the mask's outline
    outline_sides: np.ndarray         # (K,) +1 for those inside the mask, -1 outside


def make_view(offset: float, mask: np.ndarray, hidden: np.ndarray | None,
              border: float) -> View:
    """A camera's view: the mask, its signed distance and its outline pixels
    (:func:`outline_pixels`)."""
    distance = SignedDistance(mask)
    pixels, sides = outline_pixels(mask, hidden, border, distance.bbox)
    return View(offset, mask, distance, hidden, pixels, sides)


def outline_pixels(mask: np.ndarray, hidden: np.ndarray | None, border: float,
                   bbox: tuple[int, int, int, int] | None = None
                   ) -> tuple[np.ndarray, np.ndarray]:
    """The pixels (K, 2) (u, v) next to the mask's outline (those with a 4-neighbour on
    the other side), less hidden ones and those within ``border`` px of the image's
    border; and their sides (K,), +1 inside the mask and -1 outside. ``bbox``: the
    mask's bounding box (u_min, v_min, u_max, v_max), if known."""
    if bbox is None:
        rows, cols = np.flatnonzero(np.any(mask, axis=1)), np.flatnonzero(np.any(mask, axis=0))
        if not len(rows):
            return np.zeros((0, 2)), np.zeros(0)
        bbox = (int(cols[0]), int(rows[0]), int(cols[-1]), int(rows[-1]))
    u0, v0, u1, v1 = bbox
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
    return np.stack([u, v], axis=1).astype(float), np.where(mask[v, u], 1.0, -1.0)


def checked_masks(rig: StereoRigParams, masks: tuple, occluders: tuple, min_pixels: int,
                  occlusion_margin: int, what: str = "object"
                  ) -> tuple[list[np.ndarray], list[np.ndarray | None], str]:
    """The (left, right) ``masks`` as bool arrays and the ``occluders`` grown by
    ``occlusion_margin`` (masks or Nones), checked; with fewer than ``min_pixels`` in
    either mask, the reason ("no object in the left mask ...").

    Raises
    ------
    ValueError
        For occluders that are not a (left, right) pair, or a mask of the wrong size or
        type.
    """
    if not (isinstance(occluders, (tuple, list)) and len(occluders) == 2):
        raise ValueError("occluders must be a (left, right) pair of masks or Nones; got "
                         f"{type(occluders).__name__}")
    checked = [check_mask(m, rig, side) for m, side in zip(masks, SIDES)]
    hidden = [hidden_pixels(o, rig, side, occlusion_margin)
              for o, side in zip(occluders, SIDES)]
    for mask, side in zip(checked, SIDES):
        count = int(np.count_nonzero(mask))
        if count < min_pixels:
            return checked, hidden, (f"no {what} in the {side} mask ({count} pixels < "
                                     f"{min_pixels})")
    return checked, hidden, ""


def views_of(rig: StereoRigParams, masks: list[np.ndarray], hidden: list[np.ndarray | None],
             border: float) -> list[View]:
    """The two cameras' views of checked masks and grown occluders."""
    return [make_view(offset, mask, hide, border)
            for offset, mask, hide in zip((0.0, rig.baseline), masks, hidden)]


def check_mask(mask: np.ndarray, rig: StereoRigParams, side: str) -> np.ndarray:
    """``mask`` as an (h, w) bool array of the rig's image size, or ValueError."""
    mask = np.asarray(mask)
    if mask.shape != (rig.height, rig.width):
        raise ValueError(f"the {side} mask must be ({rig.height}, {rig.width}) like the "
                         f"rig's images; got {mask.shape}")
    if mask.dtype != bool:
        values = np.unique(mask)
        if not np.all(np.isin(values, (0, 1))):
            raise ValueError(f"the {side} mask must be boolean (or 0/1); it holds "
                             f"{values[:4].tolist()}...: a label image needs "
                             "segment_by_label first")
    return mask.astype(bool)


def hidden_pixels(occluder: np.ndarray | None, rig: StereoRigParams, side: str,
                  margin: int) -> np.ndarray | None:
    """The occluder mask grown by ``margin`` px (None stays None)."""
    if occluder is None:
        return None
    occluder = check_mask(occluder, rig, f"{side} occluder")
    if margin:
        size = 2 * margin + 1
        kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))
        occluder = cv2.dilate(occluder.astype(np.uint8), kernel).astype(bool)
    return occluder


def project(rig: StereoRigParams, points_R: np.ndarray,
            offset: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pixels (N, 2), camera-frame points (N, 3) and depths (N,) of rig-frame points
    seen by the camera ``offset`` along the rig's x."""
    cx, cy = rig.principal_point
    return _project(np.ascontiguousarray(points_R, dtype=float), float(offset),
                    float(rig.focal), float(cx), float(cy))


@compiled
def _project(points_R: np.ndarray, offset: float, focal: float, cx: float, cy: float
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`project`, compiled."""
    n = len(points_R)
    uv, local, z = np.empty((n, 2)), np.empty((n, 3)), np.empty(n)
    for k in range(n):
        x, y, depth = points_R[k, 0] - offset, points_R[k, 1], points_R[k, 2]
        local[k, 0], local[k, 1], local[k, 2], z[k] = x, y, depth, depth
        uv[k, 0], uv[k, 1] = focal * x / depth + cx, focal * y / depth + cy
    return uv, local, z


@compiled
def transformed(T: np.ndarray, p: np.ndarray) -> tuple[float, float, float]:
    """The point p (3,) moved by the rigid transform T (4x4): (x, y, z). Called from the
    other kernels."""
    return (T[0, 0] * p[0] + T[0, 1] * p[1] + T[0, 2] * p[2] + T[0, 3],
            T[1, 0] * p[0] + T[1, 1] * p[1] + T[1, 2] * p[2] + T[1, 3],
            T[2, 0] * p[0] + T[2, 1] * p[1] + T[2, 2] * p[2] + T[2, 3])


def as_transform(T: object, name: str) -> np.ndarray:
    """A 4x4 rigid transform array from a RigidTransform or an array, or ValueError."""
    if hasattr(T, "GetAsMatrix4"):
        return T.GetAsMatrix4()
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4):
        raise ValueError(f"{name} must be a 4x4 transform or a RigidTransform; got shape "
                         f"{T.shape}")
    if not (np.all(np.isfinite(T)) and np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3),
                                                   atol=1e-6)
            and np.allclose(T[3], [0, 0, 0, 1])):
        raise ValueError(f"{name} must be a finite rigid transform; got {T.tolist()}")
    return T


__all__ = ["View", "make_view", "outline_pixels", "checked_masks", "views_of", "check_mask",
           "hidden_pixels", "project", "transformed", "as_transform", "SIDES"]
