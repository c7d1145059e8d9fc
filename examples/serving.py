"""What the diagram scripts share: their common options, framing a 3-D matplotlib view,
and keeping a Meshcat page up until asked to stop."""

import argparse
import time

import numpy as np

from drake_grasp.objects import GRASPABLE


def object_diagram_arguments(description, argv, add=None):
    """Parse --object, --png, --duration, --test (and ``add(parser)``'s own options)."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--object", default="bottle", choices=GRASPABLE)
    parser.add_argument("--png", help="also save a matplotlib PNG here")
    parser.add_argument("--duration", type=float, help="exit after this many seconds")
    parser.add_argument("--test", action="store_true", help="draw once and exit")
    if add is not None:
        add(parser)
    args = parser.parse_args(argv)
    if args.duration is not None and not args.duration > 0:
        parser.error(f"--duration must be positive; got {args.duration}")
    return args


def frame_cube(axes, points, half_span):
    """Frame 3-D ``axes`` on a cube around the mean of ``points`` (N x 3) whose half-width
    is ``half_span`` times the points' largest extent, with equal scales and no axes."""
    span = np.ptp(points, axis=0).max() * half_span
    for setter, c in zip((axes.set_xlim, axes.set_ylim, axes.set_zlim), points.mean(axis=0)):
        setter(c - span, c + span)
    axes.set_box_aspect((1, 1, 1))
    axes.set_axis_off()


def serve(meshcat, name, duration=None):
    """Print where to look, then wait for ``duration`` seconds (forever if None) or Ctrl-C."""
    print(f"{name}: open {meshcat.web_url()} (Ctrl-C to end)", flush=True)
    start = time.monotonic()
    try:
        while duration is None or time.monotonic() - start < duration:
            time.sleep(0.1)
    except KeyboardInterrupt:
        pass
    return 0
