"""ImageNoise alone: Gaussian noise of the given spread on the colour channels, afresh
every frame and repeatable."""

import numpy as np
import pytest
from pydrake.systems.sensors import ImageRgba8U

from drake_grasp.systems import ImageNoise


def _image(value=128):
    image = ImageRgba8U(64, 48)
    image.mutable_data[:] = value
    image.mutable_data[..., 3] = 255
    return image


def _noisy(system, context, t):
    context.SetTime(t)
    return system.noisy_image_output.Eval(context).data.astype(float)


def test_the_noise_has_the_given_spread_on_rgb_and_leaves_alpha():
    system = ImageNoise(4.0, seed=3)
    context = system.CreateDefaultContext()
    system.color_image_input.FixValue(context, _image())
    frame = _noisy(system, context, 0.1)
    difference = frame[..., :3] - 128
    assert abs(difference.mean()) < 0.1 and difference.std() == pytest.approx(4.0, rel=0.05)
    assert np.all(frame[..., 3] == 255)
    again = _noisy(system, context, 0.1)
    later = _noisy(system, context, 0.2)
    assert np.array_equal(frame, again) and not np.array_equal(frame, later)
    other = ImageNoise(4.0, seed=4)
    other_context = other.CreateDefaultContext()
    other.color_image_input.FixValue(other_context, _image())
    assert not np.array_equal(frame, _noisy(other, other_context, 0.1))


def test_the_noise_is_clipped_to_the_pixel_range():
    system = ImageNoise(20.0, seed=0)
    context = system.CreateDefaultContext()
    system.color_image_input.FixValue(context, _image(250))
    frame = _noisy(system, context, 0.0)
    assert frame.max() == 255 and frame[..., :3].mean() < 250
    with pytest.raises(ValueError, match="sigma"):
        ImageNoise(0.0, seed=0)
