"""Augmented reality (the paper's fig. 10, upper row): the model's outline at the
estimated pose drawn over a camera image."""

import os
from typing import TYPE_CHECKING

import cv2
import numpy as np
from numpy.typing import ArrayLike

from ..objects.surface import ParametricSurface
from .rig import PinholeCamera
from .silhouette import SilhouetteModel

if TYPE_CHECKING:
    from .estimation import PoseEstimate


def augmented_reality(color_image: ArrayLike, estimate: "PoseEstimate | ArrayLike",
                      model: SilhouetteModel | ParametricSurface, camera: PinholeCamera,
                      color: tuple[int, int, int] = (40, 255, 40), thickness: int = 1,
                      path: str | os.PathLike[str] | None = None) -> np.ndarray:
    """Draw the object's outline at ``estimate`` over ``color_image``: the edges of
    its mesh's contour generator that lie on the outline of its projection.

    Parameters
    ----------
    color_image : (h, w, 3 or 4) uint8 array
        RGB(A), as Drake renders it.
    estimate : PoseEstimate or (4, 4) array
        The object's pose T_WO.
    model : SilhouetteModel or ParametricSurface
        The object (a ParametricSurface is meshed as the estimator meshes it).
    camera : PinholeCamera
        The camera that took the image, e.g. ``rig.camera("left")``.
    color : (r, g, b)
        Colour of the outline.
    path : path, optional
        Also write the picture here as PNG.

    Returns
    -------
    (h, w, 3) uint8 array
        The RGB picture.
    """
    image = np.asarray(color_image)
    if image.ndim != 3 or image.shape[-1] not in (3, 4) or image.dtype != np.uint8:
        raise ValueError(f"color_image must be (h, w, 3 or 4) uint8; got {image.shape} "
                         f"{image.dtype}")
    if image.shape[:2] != (camera.height, camera.width):
        raise ValueError(f"color_image is {image.shape[1]}x{image.shape[0]} but the camera "
                         f"takes {camera.width}x{camera.height}")
    model = model if isinstance(model, SilhouetteModel) else SilhouetteModel(model)
    T_WO = np.asarray(getattr(estimate, "T_WO", estimate), dtype=float)
    picture = np.ascontiguousarray(image[..., :3]).copy()
    camera_O = np.linalg.solve(T_WO, np.append(camera.T_WC[:3, 3], 1.0))[:3]
    edges = model.contour_edges(camera_O)
    if not model.convex:                 # draw only the edges on the outline
        def project(points_O: np.ndarray) -> np.ndarray:
            return camera.project(points_O @ T_WO[:3, :3].T + T_WO[:3, 3])[0]

        samples, front = model.contour(camera_O)
        keep = model.outline(samples, front, project(model.points[samples]), project,
                             (camera.height, camera.width))
        edges = np.unique(model.sample_edges[samples[keep]])
    edges = model.edge_vertices[edges]
    ends, depths = camera.project(model.vertices[edges] @ T_WO[:3, :3].T + T_WO[:3, 3])
    shift = 4
    for (a, b), (za, zb) in zip(np.round(ends * (1 << shift)).astype(np.int64), depths):
        if za > 0 and zb > 0:
            cv2.line(picture, tuple(int(x) for x in a), tuple(int(x) for x in b), color,
                     thickness, cv2.LINE_AA, shift)
    if path is not None:
        cv2.imwrite(str(path), cv2.cvtColor(picture, cv2.COLOR_RGB2BGR))
    return picture
