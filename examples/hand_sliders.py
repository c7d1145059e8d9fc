"""The Barrett hand in Meshcat, with sliders that respect its couplings.

Four sliders (spread and the three fingers, in degrees) drive the plant through
``set_hand_positions`` (Drake's own JointSliders ignore mimic joints). On top of the
plant's geometry, the CGA model is drawn: fingertip points (red), joint points (yellow)
and the current joint axes (blue lines, eqs. 38-39), so the two models can be compared
by eye; the status line shows their largest disagreement.

    python examples/hand_sliders.py                  # until the Stop button is pressed
    python examples/hand_sliders.py --duration 30    # for 30 s
    python examples/hand_sliders.py --test           # sweep the sliders, check, exit
    python examples/hand_sliders.py --test --record hand.html   # also save a recording

Runs headless: Meshcat serves on localhost and needs no browser.
"""

import argparse
import sys
import time

import numpy as np
from pydrake.geometry import MeshcatVisualizer, Rgba, Sphere, StartMeshcat
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder

from drake_grasp.hand import (JOINT_NAMES, BarrettKinematics, add_barrett_hand,
                              hand_frames, set_hand_positions)

_RED, _YELLOW, _BLUE = Rgba(0.9, 0.1, 0.1, 1), Rgba(0.95, 0.8, 0.1, 1), Rgba(0.1, 0.3, 0.9, 1)
_AXIS_HALF_LENGTH = 0.03


class HandSliders:
    """The hand in Meshcat with the CGA overlay; ``update(q)`` shows configuration q."""

    def __init__(self, meshcat):
        self.meshcat = meshcat
        builder = DiagramBuilder()
        self.plant, scene_graph = AddMultibodyPlant(
            MultibodyPlantConfig(time_step=0.001, discrete_contact_approximation="sap"),
            builder)
        self.hand = add_barrett_hand(self.plant, self.plant.world_frame())
        self.plant.Finalize()
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
        self.diagram = builder.Build()
        self.context = self.diagram.CreateDefaultContext()
        self.plant_context = self.plant.GetMyMutableContextFromRoot(self.context)
        self.kinematics = BarrettKinematics()
        params = self.kinematics.params
        limits = np.degrees(np.stack([params.lower_limits, params.upper_limits], axis=1))
        for name, (low, high) in zip(JOINT_NAMES, limits):
            meshcat.AddSlider(name, low, high, 0.5, low)
        meshcat.AddButton("Stop")
        meshcat.SetProperty("/Grid", "visible", False)
        meshcat.SetProperty("/Axes", "visible", False)
        meshcat.SetCameraPose([0.20, -0.26, 0.24], [0.0, 0.0, 0.10])
        for k in range(3):
            for n in range(4):
                color, radius = (_RED, 0.004) if n == 3 else (_YELLOW, 0.003)
                meshcat.SetObject(f"cga/finger_{k + 1}/point_{n}", Sphere(radius), color)

    def slider_configuration(self):
        """The sliders' configuration q (rad)."""
        return np.radians([self.meshcat.GetSliderValue(name) for name in JOINT_NAMES])

    def set_sliders(self, q):
        for name, value in zip(JOINT_NAMES, np.degrees(q)):
            self.meshcat.SetSliderValue(name, value)

    def update(self, q):
        """Show q: set the plant, draw the CGA points and axes; return their mismatch (m)."""
        set_hand_positions(self.plant, self.plant_context, self.hand, q)
        hand = self.kinematics.forward(q)
        points = np.concatenate([hand.joint_points, hand.fingertips[:, None]], axis=1)
        for k in range(3):
            for n in range(4):
                self.meshcat.SetTransform(f"cga/finger_{k + 1}/point_{n}",
                                          RigidTransform(points[k, n]))
            for j, name in enumerate(("spread", "inner", "outer")):
                if k == 2 and j == 0:
                    continue  # F3 does not spread
                anchor = hand.axes[k, j].point if j == 0 else points[k, j - 1]
                direction = hand.axes[k, j].direction
                ends = np.stack([anchor - _AXIS_HALF_LENGTH * direction,
                                 anchor + _AXIS_HALF_LENGTH * direction], axis=1)
                self.meshcat.SetLine(f"cga/finger_{k + 1}/axis_{name}", ends, 2.0, _BLUE)
        self.diagram.ForcedPublish(self.context)
        palm, tips = hand_frames(self.plant, self.hand)
        plant_tips = np.array([tip.CalcPose(self.plant_context, palm).translation()
                               for tip in tips])
        return float(np.abs(plant_tips - hand.fingertips).max())


def sweep(n):
    """n configurations sweeping every joint across its range and back."""
    params = BarrettKinematics().params
    phase = np.linspace(0.0, 2.0 * np.pi, n)[:, None] + np.array([0.0, 0.5, 1.0, 1.5])
    middle = 0.5 * (params.lower_limits + params.upper_limits)
    half = 0.5 * (params.upper_limits - params.lower_limits)
    return middle + half * np.sin(phase)


def run(*, duration=None, test=False, record=None, meshcat=None):
    """Run the sliders. Returns the largest plant/CGA fingertip mismatch seen (m)."""
    meshcat = meshcat or StartMeshcat()
    app = HandSliders(meshcat)
    worst = app.update(app.slider_configuration())
    if record:
        meshcat.StartRecording()
    if test:
        for step, q in enumerate(sweep(60)):
            app.set_sliders(q)
            app.context.SetTime(step / 30.0)
            worst = max(worst, app.update(app.slider_configuration()))
    else:
        print(f"hand_sliders: open {meshcat.web_url()} (Stop button or Ctrl-C to end)",
              flush=True)
        start, last = time.monotonic(), None
        while meshcat.GetButtonClicks("Stop") == 0:
            if duration is not None and time.monotonic() - start > duration:
                break
            q = app.slider_configuration()
            if last is None or not np.array_equal(q, last):
                worst = max(worst, app.update(q))
                last = q
            time.sleep(0.02)
    if record:
        meshcat.StopRecording()
        meshcat.PublishRecording()
        with open(record, "w") as f:
            f.write(meshcat.StaticHtml())
        print(f"hand_sliders: wrote {record}")
    print(f"hand_sliders: largest plant/CGA fingertip mismatch {worst:.1e} m")
    return worst


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, help="exit after this many seconds")
    parser.add_argument("--test", action="store_true",
                        help="sweep the sliders through the joint ranges, check, and exit")
    parser.add_argument("--record", help="write a self-contained Meshcat HTML recording here")
    args = parser.parse_args(argv)
    if args.duration is not None and not args.duration > 0:
        parser.error(f"--duration must be positive; got {args.duration}")
    if args.duration is not None and args.test:
        parser.error("--test runs a fixed sweep; it does not take --duration")
    worst = run(duration=args.duration, test=args.test, record=args.record)
    return 0 if worst < 1e-9 else 1


if __name__ == "__main__":
    sys.exit(main())
