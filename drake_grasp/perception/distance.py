"""The signed distance to a mask's outline, sampled at sub-pixel points (sec. 6).

A binary mask puts its outline halfway between the last pixel centre inside and the
first outside, so the field is the exact Euclidean distance transform
(cv2.distanceTransform) to the nearest pixel of the other side, less half a pixel:
negative inside, positive outside, zero on the outline. It is computed on a window
around the mask, which keeps it fast; beyond the window it grows as the distance to
the window.
"""

import cv2
import numpy as np
from numpy.typing import ArrayLike

from .compiled import compiled


class SignedDistance:
    """The signed distance (px) to the outline of ``mask``, and its gradient.

    Parameters
    ----------
    mask : (h, w) bool array
        Not empty.
    margin : int
        Pixels of the window around the mask's bounding box.
    """

    def __init__(self, mask: ArrayLike, margin: int = 40) -> None:
        mask = np.asarray(mask, dtype=bool)
        if mask.ndim != 2:
            raise ValueError(f"mask must be (h, w); got shape {mask.shape}")
        rows, cols = np.any(mask, axis=1), np.any(mask, axis=0)
        if not rows.any():
            raise ValueError("mask is empty: there is no outline to measure from")
        v0, v1 = np.flatnonzero(rows)[[0, -1]]
        u0, u1 = np.flatnonzero(cols)[[0, -1]]
        h, w = mask.shape
        #: The mask's bounding box (u_min, v_min, u_max, v_max), inclusive.
        self.bbox = (int(u0), int(v0), int(u1), int(v1))
        self.u0, self.v0 = max(u0 - margin, 0), max(v0 - margin, 0)
        u1, v1 = min(u1 + margin + 1, w), min(v1 + margin + 1, h)
        window = mask[self.v0:v1, self.u0:u1]
        outside = cv2.distanceTransform((~window).astype(np.uint8), cv2.DIST_L2,
                                        cv2.DIST_MASK_PRECISE)
        inside = cv2.distanceTransform(window.astype(np.uint8), cv2.DIST_L2,
                                       cv2.DIST_MASK_PRECISE)
        self.field = np.where(window, 0.5 - inside, outside - 0.5).astype(float)
        # Central differences (cv2 is several times faster than np.gradient here).
        grad_u = cv2.Sobel(self.field, cv2.CV_64F, 1, 0, ksize=1, scale=0.5,
                           borderType=cv2.BORDER_REPLICATE)
        grad_v = cv2.Sobel(self.field, cv2.CV_64F, 0, 1, ksize=1, scale=0.5,
                           borderType=cv2.BORDER_REPLICATE)
        self.shape = self.field.shape
        #: The field and its gradient side by side (h w, 3), flat, for one gather per
        #: corner (:func:`sample_table`).
        self.table = np.ascontiguousarray(
            np.stack([self.field, grad_u, grad_v], axis=-1).reshape(-1, 3))
        self.table.flags.writeable = False

    def sample(self, uv: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Bilinear samples at image points (N, 2) (u, v).

        Returns
        -------
        (value, gradient) : ((N,), (N, 2))
            The signed distance (px) and its gradient in (u, v).
        """
        uv = np.asarray(uv, dtype=float)
        if uv.ndim != 2 or uv.shape[1] != 2 or not np.all(np.isfinite(uv)):
            raise ValueError(f"uv must be finite points (N, 2); got shape {uv.shape}")
        return sample_table(self.table, self.shape[1], self.shape[0], self.u0, self.v0,
                       np.ascontiguousarray(uv))


@compiled
def sample_table(table: np.ndarray, w: int, h: int, u0: int, v0: int, uv: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
    """:meth:`SignedDistance.sample`, compiled (and callable from other kernels):
    ``table`` the field and its gradient (h w, 3) on a window w wide and h high whose
    corner is the image's (u0, v0). Beyond the window, the distance to it is added and
    the gradient points away from it."""
    value = np.empty(len(uv))
    gradient = np.empty((len(uv), 2))
    for k in range(len(uv)):
        x, y = uv[k, 0] - u0, uv[k, 1] - v0
        # Clamped into the window; NaN to 0, so that no index is out of bounds.
        cx = min(x, w - 1.000001) if x >= 0.0 else 0.0
        cy = min(y, h - 1.000001) if y >= 0.0 else 0.0
        i, j = int(cx), int(cy)
        fx, fy = cx - i, cy - j
        index = j * w + i
        for c in range(3):
            top = table[index, c] * (1 - fx) + table[index + 1, c] * fx
            bottom = table[index + w, c] * (1 - fx) + table[index + w + 1, c] * fx
            if c == 0:
                value[k] = top * (1 - fy) + bottom * fy
            else:
                gradient[k, c - 1] = top * (1 - fy) + bottom * fy
        dx, dy = x - cx, y - cy
        beyond = np.sqrt(dx * dx + dy * dy)
        if beyond > 1e-6:
            value[k] += beyond
            gradient[k, 0], gradient[k, 1] = dx / beyond, dy / beyond
    return value, gradient
