"""Stereo pose tracking in a Drake diagram (sec. 6), watched in Meshcat.

An object drifts and spins in front of the stereo rig (gravity off, so it keeps its
initial velocity), or the rig moves past a still object (--move rig). The rig's two
RgbdSensors feed CgaPoseEstimator at the camera rate; EstimateVisualizer draws the
estimate as a translucent blue copy beside the true object. Augmented-reality frames
(the model's outline over the left image, the paper's fig. 10) are saved as PNG.

    python examples/pose_tracking.py --object bottle --ar out/ar --record out/tracking.html
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from pydrake.geometry import MeshcatVisualizer, StartMeshcat
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_grasp.objects import GRASPABLE, make_object, object_sdf
from drake_grasp.perception import EstimatorConfig, StereoRigParams
from drake_grasp.perception.overlay import augmented_reality
from drake_grasp.perception.render import add_stereo_rig
from drake_grasp.perception.rig import RigConfig
from drake_grasp.systems import CgaPoseEstimator
from drake_grasp.systems.estimate_visualizer import EstimateVisualizer


def build(kind, move, segmentation, rate, meshcat):
    """The diagram, its plant, the object body, the left sensor and the estimator."""
    obj = make_object(kind)
    rig = StereoRigParams()
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.0), builder)
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    (instance,) = Parser(plant).AddModels(str(object_sdf(obj)))
    body = plant.GetBodyByName(obj.name, instance)
    rig_body = plant.AddRigidBody("stereo_rig", plant.AddModelInstance("stereo_rig"),
                                  SpatialInertia.SolidBoxWithMass(0.2, 0.12, 0.03, 0.03))
    plant.Finalize()
    relative = StereoRigParams(T_WR=np.eye(4))       # the cameras on the rig's body
    left, right = add_stereo_rig(builder, scene_graph, relative,
                                 plant.GetBodyFrameIdOrThrow(rig_body.index()))
    estimator = builder.AddSystem(CgaPoseEstimator(
        obj, rig, EstimatorConfig(segmentation=segmentation), rate=rate,
        object_label=int(body.index()), moving_rig=True))
    for side, sensor in (("left", left), ("right", right)):
        if segmentation == "label":
            builder.Connect(sensor.label_image_output_port(), estimator.label_inputs[side])
        else:
            builder.Connect(sensor.color_image_output_port(), estimator.color_inputs[side])
    builder.Connect(left.body_pose_in_world_output_port(), estimator.X_WR_input)
    visualizer = None
    if meshcat is not None:
        meshcat.SetCameraPose(rig.T_WR[:3, 3] + [0.35, 0.2, 0.0], [0.0, 0.15, 0.05])
        visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
        shown = builder.AddSystem(EstimateVisualizer(meshcat, obj))
        builder.Connect(estimator.X_WO_output, shown.X_WO_input)
        builder.Connect(estimator.found_output, shown.found_input)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyContextFromRoot(context)
    T_WO = np.eye(4)
    T_WO[:3, 3] = [-0.08, 0.15, 0.02] if move == "object" else [0.0, 0.15, 0.02]
    plant.SetFreeBodyPose(plant_context, body, RigidTransform(T_WO))
    plant.SetFreeBodyPose(plant_context, rig_body, RigidTransform(rig.T_WR))
    if move == "object":       # drift across the view, turning about a tilted axis
        plant.SetFreeBodySpatialVelocity(plant_context, body,
                                         SpatialVelocity([0.3, 0.2, 0.6], [0.05, 0.0, 0.0]))
    else:                      # the rig slides sideways and turns to keep looking
        plant.SetFreeBodySpatialVelocity(plant_context, rig_body,
                                         SpatialVelocity([0.0, 0.0, 0.08], [0.04, 0.0, 0.0]))
    return obj, rig, diagram, context, plant, body, left, estimator, visualizer


def run(kind="bottle", move="object", segmentation="color", duration=2.0, rate=RigConfig().rate,
        ar=None, record=None, meshcat=None):
    """Simulate; print the estimate against the truth at every camera frame. Returns the
    largest (rotation deg, translation mm) error of the frames found, and the count of
    frames not found."""
    if record and meshcat is None:
        meshcat = StartMeshcat()
    obj, rig, diagram, context, plant, body, left, estimator, visualizer = build(
        kind, move, segmentation, rate, meshcat)
    simulator = Simulator(diagram, context)
    if visualizer is not None and record:
        visualizer.StartRecording()
    simulator.Initialize()
    frames = np.arange(0.0, duration + 1e-9, estimator.period)
    ar_times = {frames[len(frames) // 3], frames[-1]} if ar else set()
    worst, missed, fits = np.zeros(2), 0, []
    print(f"pose_tracking: {kind}, {move} moving, {segmentation} masks, {rate:g} Hz, "
          f"{duration:g} s")
    print(f"{'t (s)':>6}{'found':>7}{'conf':>6}{'rot (deg)':>11}{'trans (mm)':>12}{'iters':>7}")
    for t in frames:
        start = time.perf_counter()
        simulator.AdvanceTo(t + 1e-6)     # just past the camera tick: its update is done
        fits.append(time.perf_counter() - start)
        estimate = estimator.last_estimate(estimator.GetMyContextFromRoot(context))
        T_WO = plant.EvalBodyPoseInWorld(plant.GetMyContextFromRoot(context), body).GetAsMatrix4()
        rotation, translation = obj.symmetry.difference(estimate.T_WO, T_WO)
        error = np.array([np.degrees(rotation), 1e3 * translation])
        if estimate.found:
            worst = np.maximum(worst, error)
        else:
            missed += 1
        print(f"{t:6.2f}{'yes' if estimate.found else 'no':>7}{estimate.confidence:6.2f}"
              f"{error[0]:11.3f}{error[1]:12.3f}{estimate.iterations:7d}", flush=True)
        if t in ar_times:
            Path(ar).mkdir(parents=True, exist_ok=True)
            image = left.color_image_output_port().Eval(left.GetMyContextFromRoot(context)).data
            T_WR = left.body_pose_in_world_output_port().Eval(
                left.GetMyContextFromRoot(context)).GetAsMatrix4()
            path = Path(ar) / f"ar_{kind}_{t:.2f}s.png"
            augmented_reality(image, estimate, estimator.estimator.model,
                              rig.camera("left", T_WR), path=path)
            print(f"pose_tracking: wrote {path}")
    if visualizer is not None and record:
        visualizer.StopRecording()
        visualizer.PublishRecording()
        Path(record).parent.mkdir(parents=True, exist_ok=True)
        Path(record).write_text(meshcat.StaticHtml())
        print(f"pose_tracking: wrote {record}")
    print(f"pose_tracking: largest error of the frames found {worst[0]:.3f} deg, "
          f"{worst[1]:.3f} mm; {missed} of {len(frames)} frames not found; "
          f"median {1e3 * np.median(fits[1:]):.0f} ms per frame (render + estimate)")
    return worst, missed


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--object", default="bottle", choices=GRASPABLE)
    parser.add_argument("--move", default="object", choices=("object", "rig"))
    parser.add_argument("--segmentation", default="color", choices=("label", "color"))
    parser.add_argument("--duration", type=float, default=2.0, help="simulated seconds")
    parser.add_argument("--rate", type=float, default=RigConfig().rate, help="camera rate (Hz)")
    parser.add_argument("--ar", help="folder for augmented-reality PNGs")
    parser.add_argument("--record", help="write a self-contained Meshcat HTML recording here")
    parser.add_argument("--meshcat", action="store_true", help="serve Meshcat while it runs")
    args = parser.parse_args(argv)
    if not args.duration > 0 or not args.rate > 0:
        parser.error(f"--duration and --rate must be positive; got {args.duration}, {args.rate}")
    meshcat = StartMeshcat() if args.meshcat else None
    if meshcat is not None:
        print(f"pose_tracking: open {meshcat.web_url()}", flush=True)
    run(args.object, args.move, args.segmentation, args.duration, args.rate, args.ar,
        args.record, meshcat)
    return 0


if __name__ == "__main__":
    sys.exit(main())
