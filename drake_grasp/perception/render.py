"""The stereo pair in Drake: two RgbdSensors on a VTK renderer (headless), and a
one-call renderer of an object for tests and benchmarks."""

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import (ClippingRange, ColorRenderCamera, DepthRange,
                              DepthRenderCamera, MakeRenderEngineVtk, RenderCameraCore,
                              RenderEngineVtkParams)
from pydrake.math import RigidTransform
from pydrake.systems.sensors import CameraInfo, RgbdSensor

RENDERER = "drake_grasp_vtk"


def _cameras(params):
    intrinsics = CameraInfo(params.width, params.height, params.fov_y)
    near, far = params.depth_range
    core = RenderCameraCore(RENDERER, intrinsics, ClippingRange(0.5 * near, 2.0 * far),
                            RigidTransform())
    return ColorRenderCamera(core, False), DepthRenderCamera(core, DepthRange(near, far))


def add_stereo_rig(builder, scene_graph, params, parent_frame_id=None, name="stereo"):
    """Add the VTK renderer (once) and the left and right RgbdSensors.

    Parameters
    ----------
    builder : DiagramBuilder
    scene_graph : SceneGraph
    params : StereoRigParams
    parent_frame_id : FrameId, optional
        The frame the rig hangs from at ``params.X_WR`` (the world by default), so a
        rig on a moving body moves with it.
    name : str
        Prefix of the sensors' names: "<name>_left", "<name>_right".

    Returns
    -------
    (RgbdSensor, RgbdSensor)
        Left and right; their ports are ``color_image``, ``depth_image_32f``,
        ``label_image`` and ``body_pose_in_world``.
    """
    if not scene_graph.HasRenderer(RENDERER):
        scene_graph.AddRenderer(RENDERER, MakeRenderEngineVtk(RenderEngineVtkParams()))
    if parent_frame_id is None:
        parent_frame_id = scene_graph.world_frame_id()
    color, depth = _cameras(params)
    sensors = []
    for side, X_PC in zip(("left", "right"), params.camera_poses()):
        sensor = builder.AddSystem(RgbdSensor(parent_frame_id, RigidTransform(X_PC), color,
                                              depth))
        sensor.set_name(f"{name}_{side}")
        builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
        sensors.append(sensor)
    return tuple(sensors)


@dataclass(frozen=True)
class StereoImages:
    """Rendered images of both cameras: colour (h, w, 4) uint8, label (h, w) int, depth
    (h, w) float32 metres; ``object_label`` is the object's value in the label images."""

    color_left: np.ndarray
    color_right: np.ndarray
    label_left: np.ndarray
    label_right: np.ndarray
    depth_left: np.ndarray
    depth_right: np.ndarray
    object_label: int


def render_stereo(obj, X_WO, params, sdf=None):
    """Render ``obj`` at pose X_WO (4x4 or RigidTransform) with the rig ``params``.

    Returns
    -------
    StereoImages
    """
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
    from pydrake.systems.framework import DiagramBuilder

    from ..objects import object_sdf

    X_WO = X_WO if isinstance(X_WO, RigidTransform) else RigidTransform(np.asarray(X_WO))
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.0), builder)
    (instance,) = Parser(plant).AddModels(str(sdf or object_sdf(obj)))
    body = plant.GetBodyByName(obj.name, instance)
    plant.WeldFrames(plant.world_frame(), body.body_frame(), X_WO)
    plant.Finalize()
    left, right = add_stereo_rig(builder, scene_graph, params)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    images = {}
    for side, sensor in (("left", left), ("right", right)):
        sensor_context = sensor.GetMyContextFromRoot(context)
        images[f"color_{side}"] = np.array(
            sensor.color_image_output_port().Eval(sensor_context).data, copy=True)
        images[f"label_{side}"] = np.array(
            sensor.label_image_output_port().Eval(sensor_context).data, copy=True)[..., 0]
        images[f"depth_{side}"] = np.array(
            sensor.depth_image_32F_output_port().Eval(sensor_context).data, copy=True)[..., 0]
    return StereoImages(**images, object_label=int(body.index()))
