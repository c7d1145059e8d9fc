"""The hand at an object's grasp target, rendered by Drake's VTK camera to a PNG.

    python examples/render_target.py --object box --style 2 --png wrap.png
    python examples/render_target.py --object cylinder --style 1 --png tips.png

The object stands at the origin and the Barrett hand (its Drake model, visual geometry)
at the target's pose, its joints where the target leaves them: for style 2 the fingers
wrapped as the TorqueSwitch leaves them (``target.joints``). Headless: VTK renders
without a display.
"""

import argparse
import sys

import numpy as np

from drake_grasp.grasping import build_target_catalog
from drake_grasp.objects import GRASPABLE, make_object

#: The camera: its distance from the object's centre (m), elevation (rad), image size.
DISTANCE, ELEVATION, SIZE = 0.32, 0.5, (800, 600)


def render(obj, target, path, azimuth):
    """Render ``target`` on ``obj`` (the object at the origin, H at X_OH) to ``path``."""
    from PIL import Image
    from pydrake.geometry import (ClippingRange, ColorRenderCamera, DepthRange,
                                  DepthRenderCamera, MakeRenderEngineVtk, RenderCameraCore,
                                  RenderEngineVtkParams)
    from pydrake.math import RigidTransform, RotationMatrix
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.sensors import CameraInfo, RgbdSensor

    from drake_grasp.hand import add_barrett_hand, set_hand_positions
    from drake_grasp.objects import object_sdf
    from drake_grasp.perception.render import BACKEND

    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=0.001, discrete_contact_approximation="sap"), builder)
    (instance,) = Parser(plant).AddModels(str(object_sdf(obj)))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(obj.name, instance))
    hand = add_barrett_hand(plant, plant.world_frame(), target.X_OH)
    plant.Finalize()
    scene_graph.AddRenderer("vtk", MakeRenderEngineVtk(RenderEngineVtkParams(backend=BACKEND)))
    centre = np.asarray(obj.mesh(16)[0]).mean(axis=0)
    eye = centre + DISTANCE * np.array([np.cos(ELEVATION) * np.cos(azimuth),
                                        np.cos(ELEVATION) * np.sin(azimuth),
                                        np.sin(ELEVATION)])
    z = (centre - eye) / np.linalg.norm(centre - eye)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    core = RenderCameraCore("vtk", CameraInfo(*SIZE, np.radians(45.0)),
                            ClippingRange(0.02, 3.0), RigidTransform())
    sensor = builder.AddSystem(RgbdSensor(
        scene_graph.world_frame_id(), RigidTransform(RotationMatrix(np.c_[x, np.cross(z, x), z]),
                                                     eye),
        ColorRenderCamera(core, False), DepthRenderCamera(core, DepthRange(0.03, 2.9))))
    builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    set_hand_positions(plant, plant.GetMyMutableContextFromRoot(context), hand, target.joints)
    image = sensor.color_image_output_port().Eval(sensor.GetMyContextFromRoot(context)).data
    Image.fromarray(np.asarray(image)[:, :, :3]).save(path)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--object", default="box", choices=GRASPABLE)
    parser.add_argument("--style", type=int, default=2, choices=(1, 2, 3))
    parser.add_argument("--png", required=True, help="where to write the image")
    parser.add_argument("--azimuth", type=float, default=None,
                        help="the camera's direction about the object's vertical (rad; "
                             "default: beyond the object from the palm, turned 0.7 rad)")
    args = parser.parse_args(argv)
    obj = make_object(args.object)
    catalog = build_target_catalog(obj)
    targets = catalog.for_style(args.style)
    if not targets:
        print(f"render_target: the {args.object} has no style-{args.style} target: "
              f"{catalog.reasons.get(args.style, '')}", file=sys.stderr)
        return 1
    target = targets[0]
    z_H = target.T_OH[:3, 2]
    azimuth = args.azimuth if args.azimuth is not None else np.arctan2(z_H[1], z_H[0]) + 0.7
    render(obj, target, args.png, azimuth)
    broken = "" if target.wrap is None else (
        f", broken away: {[int(k) + 1 for k in np.flatnonzero(target.wrap.broken)]}")
    print(f"render_target: style {target.style}, joints (deg) "
          f"{np.degrees(target.joints).round(1).tolist()}{broken}; wrote {args.png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
