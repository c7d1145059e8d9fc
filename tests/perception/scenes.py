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
    (obj, T_WO, renderer, images, occluders)
        ``occluders``: the bar's pixels in the (left, right) label images.
    """
    obj = make_object("cylinder")
    T_WO = np.eye(4)
    T_WO[:3, :3] = Rotation.from_euler("xyz", [0.3, 0.2, 0.0]).as_matrix()
    T_WO[:3, 3] = [0.0, 0.15, 0.0]
    centre = T_WO[:3, :3] @ [0.0, 0.0, 0.06] + T_WO[:3, 3]
    T_WB = np.eye(4)
    T_WB[:3, :3] = rig.T_WR[:3, :3]
    if across:
        T_WB[:3, :3] = T_WB[:3, :3] @ Rotation.from_rotvec([0, 0, np.pi / 2]).as_matrix()
    T_WB[:3, 3] = (rig.T_WR[:3, 3] + 0.6 * (centre - rig.T_WR[:3, 3])
                   + rig.T_WR[:3, :3] @ [sideways, 0.0, 0.0])
    renderer = StereoRenderer(obj, rig, occluders=[(size, T_WB)])
    images = renderer.render(T_WO)
    occluders = tuple(np.isin(getattr(images, f"label_{side}"), renderer.occluder_labels)
                      for side in ("left", "right"))
    return obj, T_WO, renderer, images, occluders


def seen_from_the_left_camera(rig, T_WO):
    """(the rig's left camera, its centre in O, ``project(points_O)`` → its pixels) for
    an object at T_WO."""
    camera = rig.camera("left")
    camera_O = np.linalg.solve(T_WO, np.append(camera.T_WC[:3, 3], 1.0))[:3]

    def project(points_O):
        return camera.project(points_O @ T_WO[:3, :3].T + T_WO[:3, 3])[0]

    return camera, camera_O, project
