"""Segmentation of the object in a camera image: the simulator's exact label mask, and
the colour path a real camera would use (OpenCV)."""

import cv2
import numpy as np

from ..objects.sdf import DEFAULT_COLOR


def segment_by_label(label_image, label):
    """The boolean mask (h, w) of pixels whose label is ``label``."""
    label_image = np.asarray(label_image)
    if label_image.ndim == 3 and label_image.shape[-1] == 1:
        label_image = label_image[..., 0]
    if label_image.ndim != 2:
        raise ValueError(f"label_image must be (h, w) or (h, w, 1); got {label_image.shape}")
    return label_image == label


def segment_by_color(color_image, color=DEFAULT_COLOR, hue_tolerance=10, min_saturation=120,
                     min_value=60, close=3):
    """The object's mask from a colour image: an HSV threshold around ``color``'s hue,
    a morphological close, and the largest connected component.

    Parameters
    ----------
    color_image : (h, w, 3 or 4) uint8 array
        RGB(A), as Drake renders it.
    color : RGB(A) in [0, 1]
        The object's colour (its SDF's diffuse colour).

    Returns
    -------
    (h, w) bool array
        Empty (all False) when nothing of that colour is in view.
    """
    image = np.asarray(color_image)
    if image.ndim != 3 or image.shape[-1] not in (3, 4) or image.dtype != np.uint8:
        raise ValueError(f"color_image must be (h, w, 3 or 4) uint8; got {image.shape} "
                         f"{image.dtype}")
    hsv = cv2.cvtColor(np.ascontiguousarray(image[..., :3]), cv2.COLOR_RGB2HSV)
    reference = cv2.cvtColor(np.uint8([[np.array(color[:3]) * 255]]), cv2.COLOR_RGB2HSV)[0, 0]
    hue = hsv[..., 0].astype(int)
    distance = np.minimum(np.abs(hue - int(reference[0])), 180 - np.abs(hue - int(reference[0])))
    mask = ((distance <= hue_tolerance) & (hsv[..., 1] >= min_saturation)
            & (hsv[..., 2] >= min_value)).astype(np.uint8)
    if close > 0:
        kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (close, close))
        mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, kernel)
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    if count <= 1:
        return np.zeros(mask.shape, dtype=bool)
    largest = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    return labels == largest
