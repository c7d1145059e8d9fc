"""The stereo rig's pinhole model against what Drake renders, and segmentation."""

import os
import subprocess
import sys

import numpy as np
import pytest

from drake_grasp.objects import make_object
from drake_grasp.perception import StereoRigParams, segment_by_color, segment_by_label
from drake_grasp.perception.render import BACKEND, render_engine_params, render_stereo

PARAMS = StereoRigParams()


def predicted_sphere_mask(params, camera, center, radius, offset):
    """Pixels whose ray (through the pixel centre, principal point w/2 - 0.5 + offset)
    hits the sphere: the silhouette the pinhole model predicts."""
    T_WC = params.camera_poses()[camera]
    u, v = np.meshgrid(np.arange(params.width), np.arange(params.height))
    cx, cy = 0.5 * params.width - 0.5 + offset, 0.5 * params.height - 0.5 + offset
    rays = np.stack([(u - cx) / params.focal, (v - cy) / params.focal, np.ones(u.shape)], -1)
    rays /= np.linalg.norm(rays, axis=-1, keepdims=True)
    c = (center - T_WC[:3, 3]) @ T_WC[:3, :3]                  # the centre in camera axes
    along = rays @ c
    return along**2 - (c @ c - radius**2) >= 0


@pytest.mark.parametrize("center", [[0.0, 0.15, 0.05], [0.08, 0.25, 0.02], [-0.1, 0.05, 0.1]])
def test_the_pinhole_model_matches_the_rendered_silhouettes(center):
    """Drake documents cx = w/2 - 0.5; its images sit 0.5 px further (RENDER_OFFSET)."""
    radius = 0.03
    T = np.eye(4)
    T[:3, 3] = center
    images = render_stereo(make_object("sphere", radius=radius), T, PARAMS)
    for camera, label in enumerate((images.label_left, images.label_right)):
        rendered = segment_by_label(label, images.object_label)
        ours = predicted_sphere_mask(PARAMS, camera, np.array(center), radius, -0.5)
        documented = predicted_sphere_mask(PARAMS, camera, np.array(center), radius, 0.0)
        mismatch_ours = np.count_nonzero(rendered ^ ours)
        mismatch_documented = np.count_nonzero(rendered ^ documented)
        # Measured: 0-2 pixels of 1400-2700 differ with ours, 58-91 with the documented one.
        assert mismatch_ours <= 5, mismatch_ours
        assert mismatch_documented > 40, mismatch_documented


def test_projection_of_a_point_lands_on_the_silhouette_centroid():
    center = np.array([0.03, 0.2, 0.1])
    T = np.eye(4)
    T[:3, 3] = center
    images = render_stereo(make_object("sphere", radius=0.01), T, PARAMS)
    pixels, depths = PARAMS.project(center)
    for camera, label in enumerate((images.label_left, images.label_right)):
        v, u = np.nonzero(segment_by_label(label, images.object_label))
        np.testing.assert_allclose([u.mean(), v.mean()], pixels[camera], atol=0.15)
    assert np.all(depths > 0)


def test_colour_segmentation_finds_the_object():
    T = np.eye(4)
    T[:3, 3] = [0.0, 0.15, 0.0]
    images = render_stereo(make_object("cylinder"), T, PARAMS)
    exact = segment_by_label(images.label_left, images.object_label)
    colour = segment_by_color(images.color_left)
    overlap = np.count_nonzero(exact & colour) / np.count_nonzero(exact | colour)
    assert overlap > 0.95
    empty = segment_by_color(np.zeros((48, 64, 4), dtype=np.uint8))
    assert not empty.any()


def test_the_cameras_render_with_no_display():
    """The renderer asks for EGL by name, so an unreachable X display changes nothing."""
    assert render_engine_params().backend == BACKEND == "EGL"
    script = ("import numpy as np; from drake_grasp.objects import make_object; "
              "from drake_grasp.perception.render import render_stereo; "
              "from drake_grasp.perception import StereoRigParams; "
              "T = np.eye(4); T[1, 3] = 0.15; "
              "i = render_stereo(make_object('sphere'), T, StereoRigParams()); "
              "print(int((i.label_left == i.object_label).sum()))")
    env = dict(os.environ, DISPLAY=":97")
    run = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                         text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    assert int(run.stdout.split()[-1]) > 1000


def test_rig_parameters_are_checked():
    with pytest.raises(ValueError, match="baseline must be > 0"):
        StereoRigParams(baseline=0.0)
    with pytest.raises(ValueError, match="fov_y"):
        StereoRigParams(fov_y=4.0)
    with pytest.raises(ValueError, match="T_WR must be a 4x4 rigid transform"):
        StereoRigParams(T_WR=np.ones((4, 4)))
    with pytest.raises(ValueError, match="color_image must be"):
        segment_by_color(np.zeros((4, 4)))


def test_a_calibration_error_moves_the_rig_the_estimator_believes_in_its_own_frame():
    from drake_grasp.perception.rig import RigConfig, RigError

    error = RigError(translation=[0.003, -0.002, 0.004], rpy=[0.01, -0.02, 0.005])
    config = RigConfig(calibration_error=error)
    true, believed = config.params().T_WR, config.params(calibrated=True).T_WR
    relative = np.linalg.inv(true) @ believed
    np.testing.assert_allclose(relative[:3, 3], error.translation, atol=1e-12)
    from scipy.spatial.transform import Rotation

    np.testing.assert_allclose(Rotation.from_matrix(relative[:3, :3]).as_euler("xyz"),
                               error.rpy, atol=1e-12)
    np.testing.assert_allclose(RigConfig().params(calibrated=True).T_WR, true)
