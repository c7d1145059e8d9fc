"""ImageNoise: a colour image with Gaussian noise on each channel of each pixel, as a
camera's sensor adds it."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import Context, LeafSystem
from pydrake.systems.sensors import ImageRgba8U

from .callbacks import timed, weak


class ImageNoise(LeafSystem):
    """Adds zero-mean Gaussian noise of ``sigma`` grey levels to the red, green and blue
    channels of every pixel (alpha untouched), rounded and clipped to [0, 255].

    Input port ``color_image`` and output port ``noisy_image`` (abstract ImageRgba8U).
    The noise is drawn afresh for every time it is evaluated at, from (``seed``, the
    time in µs), so a run is repeatable and two frames never share their noise.

    Parameters
    ----------
    sigma : float
        Standard deviation (grey levels), > 0.
    seed : int
        The run's seed (the scenario's); give the two cameras different ones.
    """

    def __init__(self, sigma: float, seed: int) -> None:
        super().__init__()
        if not (np.isfinite(sigma) and sigma > 0):
            raise ValueError(f"sigma must be > 0 grey levels; got {sigma!r}")
        self.sigma = float(sigma)
        self.seed = int(seed)
        self.color_image_input = self.DeclareAbstractInputPort(
            name="color_image", model_value=AbstractValue.Make(ImageRgba8U()))
        self.noisy_image_output = self.DeclareAbstractOutputPort(
            name="noisy_image", alloc=lambda: AbstractValue.Make(ImageRgba8U()),
            calc=weak(self.CalcNoisy),
            prerequisites_of_calc={self.time_ticket(),
                                   self.input_port_ticket(self.color_image_input.get_index())})

    def CalcNoisy(self, context: Context, output: AbstractValue) -> None:
        with timed("render: colour image"):
            image = self.color_image_input.Eval(context)
        rng = np.random.default_rng([self.seed, round(context.get_time() * 1e6)])
        data = image.data.astype(np.float32)
        data[..., :3] += rng.normal(0.0, self.sigma, data[..., :3].shape).astype(np.float32)
        noisy = ImageRgba8U(image.width(), image.height())
        noisy.mutable_data[:] = np.clip(np.rint(data), 0, 255).astype(np.uint8)
        output.set_value(noisy)
