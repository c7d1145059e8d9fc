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
        # The field and its gradient side by side, flat, for one gather per corner.
        self._stacked = np.stack([self.field, grad_u, grad_v], axis=-1).reshape(-1, 3)

    def sample(self, uv: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Bilinear samples at image points (N, 2) (u, v).

        Returns
        -------
        (value, gradient) : ((N,), (N, 2))
            The signed distance (px) and its gradient in (u, v).
        """
        uv = np.asarray(uv, dtype=float)
        x = uv[:, 0] - self.u0
        y = uv[:, 1] - self.v0
        h, w = self.shape
        cx, cy = np.clip(x, 0, w - 1.000001), np.clip(y, 0, h - 1.000001)
        i, j = cx.astype(int), cy.astype(int)
        fx, fy = (cx - i)[:, None], (cy - j)[:, None]
        index = j * w + i
        table = self._stacked
        top = table[index] * (1 - fx) + table[index + 1] * fx
        bottom = table[index + w] * (1 - fx) + table[index + w + 1] * fx
        out = top * (1 - fy) + bottom * fy
        value, gradient = out[:, 0], out[:, 1:]
        # Beyond the window: add the distance to it, and point the gradient away from it.
        dx, dy = x - cx, y - cy
        beyond = np.hypot(dx, dy)
        far = beyond > 1e-6
        if np.any(far):
            value[far] += beyond[far]
            gradient[far] = np.stack([dx[far], dy[far]], axis=1) / beyond[far, None]
        return value, gradient
