"""Rendered scenes the perception and system tests share."""

import numpy as np
from scipy.spatial.transform import Rotation

from drake_grasp.objects import make_object
from drake_grasp.perception.render import StereoRenderer


def cylinder_behind_a_bar(rig, size, across=False, sideways=0.0):
    """A tilted cylinder at (0, 0.15, 0) and a grey bar of ``size`` between it and the
    rig, 60% of the way, ``sideways`` m along the camera's x; ``across`` turns the bar a
    quarter about the view, so that it cuts the cylinder's outline in two.

    Returns
    -------
    (obj, X_WO, renderer, images, occluders)
        ``occluders``: the bar's pixels in the (left, right) label images.
    """
    obj = make_object("cylinder")
    X_WO = np.eye(4)
    X_WO[:3, :3] = Rotation.from_euler("xyz", [0.3, 0.2, 0.0]).as_matrix()
    X_WO[:3, 3] = [0.0, 0.15, 0.0]
    centre = X_WO[:3, :3] @ [0.0, 0.0, 0.06] + X_WO[:3, 3]
    X_WB = np.eye(4)
    X_WB[:3, :3] = rig.X_WR[:3, :3]
    if across:
        X_WB[:3, :3] = X_WB[:3, :3] @ Rotation.from_rotvec([0, 0, np.pi / 2]).as_matrix()
    X_WB[:3, 3] = (rig.X_WR[:3, 3] + 0.6 * (centre - rig.X_WR[:3, 3])
                   + rig.X_WR[:3, :3] @ [sideways, 0.0, 0.0])
    renderer = StereoRenderer(obj, rig, occluders=[(size, X_WB)])
    images = renderer.render(X_WO)
    occluders = tuple(np.isin(getattr(images, f"label_{side}"), renderer.occluder_labels)
                      for side in ("left", "right"))
    return obj, X_WO, renderer, images, occluders
