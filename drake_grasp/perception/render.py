"""The stereo pair in Drake: two RgbdSensors on a VTK renderer (headless), and a
one-call renderer of an object for tests and benchmarks."""

import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike
from pydrake.geometry import (ClippingRange, ColorRenderCamera, DepthRange,
                              DepthRenderCamera, LightParameter, MakeRenderEngineVtk,
                              RenderCameraCore, RenderEngineVtkParams)
from pydrake.math import RigidTransform
from pydrake.systems.sensors import CameraInfo, RgbdSensor

from ..objects.surface import ParametricSurface
from .rig import StereoRigParams

if TYPE_CHECKING:
    from pydrake.geometry import FrameId, SceneGraph
    from pydrake.systems.framework import DiagramBuilder

RENDERER = "drake_grasp_vtk"
#: Six world-fixed directional lights along ±x, ±y, ±z, so every surface gets at least
#: 0.45 of full light whatever its normal. Drake's default is one light at the camera,
#: which leaves the object's rim, where the silhouette is, nearly black, and colour
#: segmentation loses it.
LIGHT_DIRECTIONS = ((0, 0, -1), (0, 0, 1), (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0))
LIGHT_INTENSITY = 0.45


#: VTK's graphics library: EGL, which needs no display (Drake's default on Linux, named
#: so that no future default can ask for an X server).
BACKEND = "EGL"


def render_engine_params() -> RenderEngineVtkParams:
    """RenderEngineVtkParams with the studio lights (:data:`LIGHT_DIRECTIONS`) on the
    headless :data:`BACKEND`."""
    lights = [LightParameter(type="directional", frame="world", direction=list(d),
                             intensity=LIGHT_INTENSITY) for d in LIGHT_DIRECTIONS]
    return RenderEngineVtkParams(lights=lights, backend=BACKEND)


def _cameras(params: StereoRigParams) -> tuple[ColorRenderCamera, DepthRenderCamera]:
    intrinsics = CameraInfo(params.width, params.height, params.fov_y)
    near, far = params.depth_range
    core = RenderCameraCore(RENDERER, intrinsics, ClippingRange(0.5 * near, 2.0 * far),
                            RigidTransform())
    return ColorRenderCamera(core, False), DepthRenderCamera(core, DepthRange(near, far))


def add_stereo_rig(builder: "DiagramBuilder", scene_graph: "SceneGraph",
                   params: StereoRigParams, parent_frame_id: "FrameId | None" = None,
                   name: str = "stereo") -> tuple[RgbdSensor, RgbdSensor]:
    """Add the VTK renderer (once) and the left and right RgbdSensors.

    Parameters
    ----------
    builder : DiagramBuilder
    scene_graph : SceneGraph
    params : StereoRigParams
    parent_frame_id : FrameId, optional
        The frame the rig hangs from at ``params.T_WR`` (the world by default), so a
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
        scene_graph.AddRenderer(RENDERER, MakeRenderEngineVtk(render_engine_params()))
    if parent_frame_id is None:
        parent_frame_id = scene_graph.world_frame_id()
    color, depth = _cameras(params)
    sensors = []
    for side, T_PC in zip(("left", "right"), params.camera_poses()):
        sensor = builder.AddSystem(RgbdSensor(parent_frame_id, RigidTransform(T_PC), color,
                                              depth))
        sensor.set_name(f"{name}_{side}")
        builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
        sensors.append(sensor)
    return tuple(sensors)


@dataclass(frozen=True)
class StereoImages:
    """Rendered images of both cameras: colour (h, w, 4) uint8, label (h, w) int, depth
    (h, w) float32 metres; ``object_label`` is the object's value in the label images."""

    color_left: np.ndarray | None
    color_right: np.ndarray | None
    label_left: np.ndarray
    label_right: np.ndarray
    depth_left: np.ndarray
    depth_right: np.ndarray
    object_label: int


class StereoRenderer:
    """Renders one object, at any pose, with the rig at any pose: one diagram built
    once, for tests and benchmarks (a few ms per camera after the first image).

    Parameters
    ----------
    obj : ParametricSurface
    params : StereoRigParams
    sdf : path, optional
        The object's model; ``object_sdf(obj)`` by default.
    occluders : list of ((3,) size, (4, 4) T_WB), optional
        Grey boxes in the world, e.g. a finger in front of the object.
    """

    def __init__(self, obj: ParametricSurface, params: StereoRigParams,
                 sdf: str | os.PathLike[str] | None = None,
                 occluders: Iterable[tuple[Sequence[float] | np.ndarray,
                                           ArrayLike]] = ()) -> None:
        from pydrake.geometry import Box
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
        from pydrake.multibody.tree import SpatialInertia
        from pydrake.systems.framework import DiagramBuilder

        from ..objects import object_sdf

        self.params = params
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.0), builder)
        (instance,) = Parser(plant).AddModels(str(sdf or object_sdf(obj)))
        self._body = plant.GetBodyByName(obj.name, instance)
        inertia = SpatialInertia.SolidBoxWithMass(0.1, 0.05, 0.05, 0.05)
        scene = plant.AddModelInstance("render_scene")
        self._rig = plant.AddRigidBody("stereo_rig", scene, inertia)
        self.occluder_labels: list[int] = []
        for k, (size, T_WB) in enumerate(occluders):
            body = plant.AddRigidBody(f"occluder_{k}", scene, inertia)
            plant.WeldFrames(plant.world_frame(), body.body_frame(),
                             RigidTransform(np.asarray(T_WB, dtype=float)))
            plant.RegisterVisualGeometry(body, RigidTransform(), Box(*size), f"occluder_{k}",
                                         np.array([0.4, 0.4, 0.45, 1.0]))
            self.occluder_labels.append(int(body.index()))
        plant.Finalize()
        relative = replace(params, T_WR=np.eye(4))
        self._sensors = add_stereo_rig(builder, scene_graph, relative,
                                       plant.GetBodyFrameIdOrThrow(self._rig.index()))
        self._plant = plant
        self._diagram = builder.Build()
        self._context = self._diagram.CreateDefaultContext()
        self._plant_context = plant.GetMyContextFromRoot(self._context)
        #: The object's value in the label images.
        self.object_label = int(self._body.index())

    def render(self, T_WO: ArrayLike | RigidTransform,
               T_WR: ArrayLike | RigidTransform | None = None,
               color: bool = True) -> StereoImages:
        """StereoImages of the object at T_WO with the rig at T_WR (4x4 arrays or
        RigidTransforms; ``params.T_WR`` by default); ``color=False`` skips the colour
        images (None), which cost most."""
        T_WR = self.params.T_WR if T_WR is None else T_WR
        X_WO, X_WR = (T if isinstance(T, RigidTransform) else RigidTransform(np.asarray(T))
                      for T in (T_WO, T_WR))
        self._plant.SetFreeBodyPose(self._plant_context, self._body, X_WO)
        self._plant.SetFreeBodyPose(self._plant_context, self._rig, X_WR)
        images: dict[str, Any] = {}
        for side, sensor in zip(("left", "right"), self._sensors):
            sensor_context = sensor.GetMyContextFromRoot(self._context)
            images[f"color_{side}"] = (np.array(
                sensor.color_image_output_port().Eval(sensor_context).data, copy=True)
                if color else None)
            images[f"label_{side}"] = np.array(
                sensor.label_image_output_port().Eval(sensor_context).data, copy=True)[..., 0]
            images[f"depth_{side}"] = np.array(
                sensor.depth_image_32F_output_port().Eval(sensor_context).data,
                copy=True)[..., 0]
        return StereoImages(**images, object_label=self.object_label)


def render_stereo(obj: ParametricSurface, T_WO: ArrayLike | RigidTransform,
                  params: StereoRigParams,
                  sdf: str | os.PathLike[str] | None = None) -> StereoImages:
    """Render ``obj`` at pose T_WO (4x4 or RigidTransform) with the rig ``params``.

    Returns
    -------
    StereoImages
    """
    return StereoRenderer(obj, params, sdf).render(T_WO)
