"""Segmentation of the object in a camera image: the simulator's exact label mask, and
the colour path a real camera would use (OpenCV)."""

from collections.abc import Sequence

import cv2
import numpy as np
from numpy.typing import ArrayLike

from ..objects.sdf import DEFAULT_COLOR


def segment_by_label(label_image: ArrayLike, label: int) -> np.ndarray:
    """The boolean mask (h, w) of pixels whose label is ``label``."""
    label_image = np.asarray(label_image)
    if label_image.ndim == 3 and label_image.shape[-1] == 1:
        label_image = label_image[..., 0]
    if label_image.ndim != 2:
        raise ValueError(f"label_image must be (h, w) or (h, w, 1); got {label_image.shape}")
    return label_image == label


def segment_by_color(color_image: ArrayLike, color: Sequence[float] | np.ndarray = DEFAULT_COLOR,
                     hue_tolerance: int = 10, min_saturation: int = 70, min_value: int = 60,
                     close: int = 3, min_area: int | None = None) -> np.ndarray:
    """The object's mask from a colour image: an HSV threshold around ``color``'s hue,
    a morphological close, and the largest connected component (or, with
    ``min_area``, every component of at least that many pixels: a finger across the
    object cuts its mask in pieces).

    Parameters
    ----------
    color_image : (h, w, 3 or 4) uint8 array
        RGB(A), as Drake renders it.
    color : RGB(A) in [0, 1]
        The object's colour (its SDF's diffuse colour).
    hue_tolerance, min_saturation, min_value : int
        OpenCV HSV units (hue 0-179, the others 0-255). Lit by the studio lights,
        the orange's saturation drops to about 85 where the light is strongest; the
        background's is about 50 (measured: with 70, 0 pixels of 24 rendered masks
        are lost and 1 gained; with 120, 418 were lost).
    close : int
        Size (px) of the morphological close; 0 for none.

    Returns
    -------
    (h, w) bool array
        Empty (all False) when nothing of that colour is in view.
    """
    image = np.asarray(color_image)
    if image.ndim != 3 or image.shape[-1] not in (3, 4) or image.dtype != np.uint8:
        raise ValueError(f"color_image must be (h, w, 3 or 4) uint8; got {image.shape} "
                         f"{image.dtype}")
    rgb = cv2.cvtColor(image, cv2.COLOR_RGBA2RGB) if image.shape[-1] == 4 else image
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    reference = int(cv2.cvtColor(np.array([[np.array(color[:3]) * 255]], dtype=np.uint8),
                                 cv2.COLOR_RGB2HSV)[0, 0, 0])
    # OpenCV's hue runs over [0, 180): a band across 0 is two ranges.
    low, high = reference - hue_tolerance, reference + hue_tolerance
    bands = [(max(low, 0), min(high, 179))]
    if low < 0:
        bands.append((180 + low, 179))
    if high > 179:
        bands.append((0, high - 180))
    mask = np.zeros(hsv.shape[:2], dtype=np.uint8)
    for a, b in bands:
        mask |= cv2.inRange(hsv, (a, min_saturation, min_value), (b, 255, 255))
    if close > 0:
        kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (close, close))
        mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, kernel)
    out = np.zeros(mask.shape, dtype=bool)
    # The components of the box round every pixel in range are the image's, and
    # labelling that box alone costs a third of labelling the image (docs/results.md).
    u, v, w, h = cv2.boundingRect(mask)
    if w == 0:
        return out
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask[v:v + h, u:u + w],
                                                               connectivity=8)
    if count <= 1:
        return out
    areas = stats[1:, cv2.CC_STAT_AREA]
    if min_area is not None:
        out[v:v + h, u:u + w] = np.isin(labels, 1 + np.flatnonzero(areas >= min_area))
    else:
        out[v:v + h, u:u + w] = labels == 1 + int(np.argmax(areas))
    return out
