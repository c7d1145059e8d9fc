"""The closed loop of sec. 9 as one Drake diagram, built from a Scenario in named steps
that a user can also call to assemble a diagram of their own:

    add_plant          MultibodyPlant (table, free object, Barrett hand on the wrist)
    add_perception     the stereo rig (two RgbdSensors) → CgaPoseEstimator
    add_control        GraspTargetLookup → GraspSequencer (the wrist) and
                       ExponentialBlendController (the fingers) → the plant's
                       desired-state ports (PD actuators)
    add_logging        vector loggers of ε, the joint angles, the phase, found
    add_visualization  Meshcat: the scene and the estimate's translucent copy

    MultibodyPlant ── SceneGraph ──► stereo rig ──► CgaPoseEstimator ── X_WO, found
        ▲   palm pose X_WH, hand q                      │
        │                                 GraspTargetLookup: X_WH_pregrasp, X_WH_target,
        │                                 q_target (α_t), q_preshape (α_a), epsilon (ε)
        │                    GraspSequencer (approach, reach, close, lift, hold): latched
        └── wrist and hand desired states ◄── ExponentialBlendController (eq. 59, eq. 40)

The object's pose that the lookup, the sequencer and the fingers see is the estimate,
never the true one; the palm's pose and the hand's joint angles are measured on the
plant (the hand is not estimated from the images). Every system and connection is named;
``drake-grasp diagram`` draws them.
"""

from dataclasses import dataclass
from typing import Any

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Meshcat, SceneGraph
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant
from pydrake.multibody.tree import Body, ModelInstanceIndex
from pydrake.systems.framework import Context, Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput, MatrixGain, VectorLogSink
from pydrake.systems.sensors import RgbdSensor

from .config import Scenario, TableConfig
from .grasping import TargetCatalog, build_target_catalog, support_plane
from .hand import add_barrett_hand
from .hand.model import ACTUATED_JOINTS
from .objects import ParametricSurface, object_sdf
from .perception import StereoRigParams
from .perception.render import add_stereo_rig
from .systems import (CgaPoseEstimator, ExponentialBlendController, GraspSequencer,
                      GraspTargetLookup)
from .wrist import JOINTS, add_wrist, wrist_positions


@dataclass
class PlantParts:
    """What :func:`add_plant` adds: the plant, its scene graph and handles into them."""

    plant: MultibodyPlant
    scene_graph: SceneGraph
    object_body: Body
    hand: ModelInstanceIndex
    wrist: ModelInstanceIndex
    palm: Body


@dataclass
class Perception:
    """What :func:`add_perception` adds."""

    rig: StereoRigParams
    sensors: tuple[RgbdSensor, RgbdSensor]
    estimator: CgaPoseEstimator


@dataclass
class Control:
    """What :func:`add_control` adds: the three controllers, the palm's pose and the
    hand's configuration q (4) read off the plant."""

    lookup: GraspTargetLookup
    sequencer: GraspSequencer
    fingers: ExponentialBlendController
    palm_pose: LeafSystem
    hand_configuration: MatrixGain


@dataclass
class ClosedLoop:
    """What :func:`build_closed_loop` returns: the diagram and handles into it. Call
    :func:`set_initial_state` on a context of its diagram before simulating."""

    diagram: Diagram
    obj: ParametricSurface
    catalog: TargetCatalog
    parts: PlantParts
    perception: Perception
    control: Control
    loggers: dict[str, VectorLogSink]
    visualizer: Any = None


def table_sdf(config: TableConfig, friction: float) -> str:
    """The table's SDFormat text: a box whose top is the plane z = 0."""
    (x, y), z = config.size, config.thickness
    color = " ".join(repr(float(c)) for c in config.color)
    geometry = (f"<pose>0 0 {-z / 2!r} 0 0 0</pose>\n"
                f"      <geometry><box><size>{float(x)!r} {float(y)!r} {float(z)!r}</size></box>"
                f"</geometry>")
    return f"""<?xml version="1.0"?>
<sdf version="1.9" xmlns:drake="http://drake.mit.edu">
<model name="table">
  <link name="table">
    <visual name="top">{geometry}
      <material><diffuse>{color}</diffuse></material></visual>
    <collision name="top">{geometry}
      <drake:proximity_properties><drake:rigid_hydroelastic/>
        <drake:mu_dynamic>{float(friction)!r}</drake:mu_dynamic>
      </drake:proximity_properties></collision>
  </link>
</model>
</sdf>
"""


def object_start_pose(obj: ParametricSurface, position: list[float], yaw: float) -> np.ndarray:
    """T_WO (4x4) of the object standing on the table (z = 0 is its top) at (x, y), turned
    by yaw about the table's normal."""
    _, height = support_plane(obj)
    T = np.eye(4)
    T[:3, :3] = RotationMatrix.MakeZRotation(yaw).matrix()
    T[:3, 3] = [position[0], position[1], -height]
    return T


def check_in_view(obj: ParametricSurface, rig: StereoRigParams, T_WO: np.ndarray) -> None:
    """Raise ValueError unless every vertex of the object's mesh at T_WO projects into
    both images, in front of the cameras."""
    vertices, _ = obj.mesh(24)
    pixels, depths = rig.project(vertices @ T_WO[:3, :3].T + T_WO[:3, 3])
    if not (np.all(depths > 0) and pixels.min() >= 0 and np.all(pixels[..., 0] < rig.width)
            and np.all(pixels[..., 1] < rig.height)):
        raise ValueError(f"the {obj.name} at {T_WO[:2, 3].tolist()} is out of the cameras' "
                         "view (object.position)")


def add_plant(builder: DiagramBuilder, scenario: Scenario,
              obj: ParametricSurface) -> PlantParts:
    """The plant (``scenario.plant``): the table welded to the world, the object free on
    it, the Barrett hand welded to the wrist's last body; gravity off for the wrist and
    the hand. Finalized."""
    plant, scene_graph = AddMultibodyPlant(scenario.plant, builder)
    parser = Parser(plant)
    spec = scenario.object
    table_friction = spec.friction if scenario.table.friction is None else scenario.table.friction
    (table,) = parser.AddModelsFromString(table_sdf(scenario.table, table_friction), "sdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("table", table))
    (instance,) = parser.AddModels(str(object_sdf(obj, mass=spec.mass, friction=spec.friction)))
    object_body = plant.GetBodyByName(obj.name, instance)
    wrist, wrist_frame = add_wrist(plant, scenario.wrist)
    hand = add_barrett_hand(plant, wrist_frame)
    plant.set_gravity_enabled(wrist, False)
    plant.set_gravity_enabled(hand, False)
    plant.Finalize()
    palm = plant.GetFrameByName("palm", hand).body()
    return PlantParts(plant, scene_graph, object_body, hand, wrist, palm)


def add_perception(builder: DiagramBuilder, parts: PlantParts, scenario: Scenario,
                   obj: ParametricSurface) -> Perception:
    """The stereo rig (``scenario.rig``) and the pose estimator (``scenario.estimator``),
    its images connected; the hand's and the wrist's bodies are the estimator's
    occluders."""
    rig = scenario.rig.params()
    left, right = add_stereo_rig(builder, parts.scene_graph, rig)
    plant = parts.plant
    occluders = [int(index) for index in plant.GetBodyIndices(parts.hand)]
    occluders += [int(index) for index in plant.GetBodyIndices(parts.wrist)]
    estimator = builder.AddNamedSystem("pose_estimator", CgaPoseEstimator(
        obj, rig, scenario.estimator, rate=scenario.rig.rate,
        object_label=int(parts.object_body.index()), occluder_labels=occluders))
    for sensor, side in ((left, "left"), (right, "right")):
        builder.Connect(sensor.label_image_output_port(), estimator.label_inputs[side])
        if side in estimator.color_inputs:
            builder.Connect(sensor.color_image_output_port(), estimator.color_inputs[side])
    return Perception(rig, (left, right), estimator)


class BodyPose(LeafSystem):
    """The pose of one body of a plant, from its body-poses port.

    Input port ``body_poses`` (abstract list of RigidTransform); output port ``name``
    (abstract RigidTransform)."""

    def __init__(self, body: Body, name: str) -> None:
        super().__init__()
        self._index = int(body.index())
        self.body_poses_input = self.DeclareAbstractInputPort(
            name="body_poses", model_value=AbstractValue.Make([RigidTransform()]))
        self.pose_output = self.DeclareAbstractOutputPort(
            name=name, alloc=lambda: AbstractValue.Make(RigidTransform()), calc=self.CalcPose)

    def CalcPose(self, context: Context, output: AbstractValue) -> None:
        output.set_value(self.body_poses_input.Eval(context)[self._index])


def _hand_configuration(plant: MultibodyPlant, hand: ModelInstanceIndex) -> np.ndarray:
    """The matrix (4, nq + nv) that reads q (ACTUATED_JOINTS) off the hand's state."""
    select = np.zeros((4, plant.num_positions(hand) + plant.num_velocities(hand)))
    for k, name in enumerate(ACTUATED_JOINTS):
        marker = np.zeros(plant.num_positions())
        marker[plant.GetJointByName(name, hand).position_start()] = 1.0
        select[k, :plant.num_positions(hand)] = plant.GetPositionsFromArray(hand, marker)
    return select


def _to_hand_actuators(plant: MultibodyPlant, hand: ModelInstanceIndex) -> np.ndarray:
    """The permutation (8, 8) from (q, q̇) in ACTUATED_JOINTS order to the hand's
    desired-state port, in actuator order."""
    order = [ACTUATED_JOINTS.index(plant.get_joint_actuator(index).joint().name())
             for index in plant.GetJointActuatorIndices(hand)]
    permutation = np.zeros((8, 8))
    for row, column in enumerate(order + [4 + k for k in order]):
        permutation[row, column] = 1.0
    return permutation


def add_control(builder: DiagramBuilder, parts: PlantParts, perception: Perception,
                scenario: Scenario, catalog: TargetCatalog) -> Control:
    """The target lookup (``scenario.lookup``), the sequencer (``scenario.sequencer``,
    the wrist) and the finger controller (``scenario.fingers``), all ticking every
    ``scenario.control_period``, wired between the estimator and the plant."""
    plant, period = parts.plant, scenario.control_period
    estimator = perception.estimator
    palm_pose = builder.AddNamedSystem("palm_pose", BodyPose(parts.palm, "X_WH"))
    builder.Connect(plant.get_body_poses_output_port(), palm_pose.body_poses_input)
    configuration = builder.AddNamedSystem(
        "hand_configuration", MatrixGain(_hand_configuration(plant, parts.hand)))
    builder.Connect(plant.get_state_output_port(parts.hand), configuration.get_input_port())

    lookup = builder.AddNamedSystem("target_lookup", GraspTargetLookup(
        catalog, scenario.lookup, period))
    builder.Connect(estimator.X_WO_output, lookup.X_WO_input)
    builder.Connect(palm_pose.pose_output, lookup.X_WH_input)

    wrist = scenario.wrist
    X_WH_start = RigidTransform(RollPitchYaw(wrist.start_rpy), np.asarray(wrist.start_position))
    sequencer = builder.AddNamedSystem("sequencer", GraspSequencer(
        scenario.sequencer, period, X_WH_start))
    builder.Connect(lookup.X_WH_pregrasp_output, sequencer.X_WH_pregrasp_input)
    builder.Connect(lookup.X_WH_target_output, sequencer.X_WH_target_input)
    builder.Connect(estimator.found_output, sequencer.found_input)
    builder.Connect(sequencer.wrist_desired_state_output,
                    plant.get_desired_state_input_port(parts.wrist))

    fingers = builder.AddNamedSystem("finger_controller", ExponentialBlendController(
        scenario.fingers, period))
    builder.Connect(lookup.q_target_output, fingers.q_target_input)
    builder.Connect(lookup.q_preshape_output, fingers.q_preshape_input)
    builder.Connect(configuration.get_output_port(), fingers.q_actual_input)
    builder.Connect(lookup.epsilon_output, fingers.epsilon_input)
    builder.Connect(sequencer.latched_output, fingers.latched_input)
    to_actuators = builder.AddNamedSystem(
        "to_hand_actuators", MatrixGain(_to_hand_actuators(plant, parts.hand)))
    builder.Connect(fingers.q_desired_output, to_actuators.get_input_port())
    builder.Connect(to_actuators.get_output_port(),
                    plant.get_desired_state_input_port(parts.hand))
    return Control(lookup, sequencer, fingers, palm_pose, configuration)


def add_logging(builder: DiagramBuilder, perception: Perception, control: Control,
                period: float) -> dict[str, VectorLogSink]:
    """Loggers, every ``period`` s, of ε, the hand's angles (actual, α_d of eq. 59,
    α_t), the phase and whether the estimate is found; named ``log_<signal>``."""
    signals = {
        "epsilon": control.lookup.epsilon_output,
        "q_actual": control.hand_configuration.get_output_port(),
        "q_blend": control.fingers.q_blend_output,
        "q_target": control.lookup.q_target_output,
        "phase": control.sequencer.phase_output,
        "found": perception.estimator.found_output,
    }
    loggers = {}
    for name, port in signals.items():
        loggers[name] = LogVectorOutput(port, builder, period)
        loggers[name].set_name(f"log_{name}")
    return loggers


def add_visualization(builder: DiagramBuilder, parts: PlantParts, perception: Perception,
                      meshcat: Meshcat, obj: ParametricSurface) -> Any:
    """Meshcat: the scene (MeshcatVisualizer) and the estimate as a translucent copy of
    the object (EstimateVisualizer), the camera framing the hand and the object."""
    from pydrake.geometry import MeshcatVisualizer

    from .systems.estimate_visualizer import EstimateVisualizer

    meshcat.SetCameraPose([0.45, -0.25, 0.35], [0.0, 0.15, 0.08])
    visualizer = MeshcatVisualizer.AddToBuilder(builder, parts.scene_graph, meshcat)
    shown = builder.AddNamedSystem("estimate_visualizer", EstimateVisualizer(meshcat, obj))
    builder.Connect(perception.estimator.X_WO_output, shown.X_WO_input)
    builder.Connect(perception.estimator.found_output, shown.found_input)
    return visualizer


def build_closed_loop(scenario: Scenario, meshcat: Meshcat | None = None) -> ClosedLoop:
    """The closed-loop diagram of ``scenario``: the object and its target catalogue, the
    view check, then the steps above.

    Raises
    ------
    ValueError
        For a bad scenario (naming the field), an object with no feasible target, or
        one out of the cameras' view.
    """
    scenario.check()
    obj = scenario.make_object()
    check_in_view(obj, scenario.rig.params(),
                  object_start_pose(obj, scenario.object.position, scenario.object.yaw))
    catalog = build_target_catalog(obj, styles=tuple(scenario.lookup.styles))
    if not catalog.targets:
        raise ValueError(f"no feasible grasp of the {obj.name}: {catalog.reasons}")
    builder = DiagramBuilder()
    parts = add_plant(builder, scenario, obj)
    perception = add_perception(builder, parts, scenario, obj)
    control = add_control(builder, parts, perception, scenario, catalog)
    loggers = add_logging(builder, perception, control, scenario.control_period)
    visualizer = (add_visualization(builder, parts, perception, meshcat, obj)
                  if meshcat is not None else None)
    diagram = builder.Build()
    diagram.set_name("drake_grasp")
    return ClosedLoop(diagram, obj, catalog, parts, perception, control, loggers, visualizer)


def set_initial_state(loop: ClosedLoop, context: Context, scenario: Scenario) -> np.ndarray:
    """Put the object on the table and the hand at its start, fingers open; returns the
    object's start pose T_WO (4x4)."""
    plant = loop.parts.plant
    plant_context = plant.GetMyContextFromRoot(context)
    T_WO = object_start_pose(loop.obj, scenario.object.position, scenario.object.yaw)
    plant.SetFreeBodyPose(plant_context, loop.parts.object_body, RigidTransform(T_WO))
    wrist = scenario.wrist
    X_WH = RigidTransform(RollPitchYaw(wrist.start_rpy), np.asarray(wrist.start_position))
    for (name, _, _), value in zip(JOINTS, wrist_positions(X_WH.GetAsMatrix4())):
        joint = plant.GetJointByName(f"wrist_{name}")
        if name in ("x", "y", "z"):
            joint.set_translation(plant_context, value)
        else:
            joint.set_angle(plant_context, value)
    return T_WO


__all__ = ["build_closed_loop", "set_initial_state", "ClosedLoop", "PlantParts",
           "Perception", "Control", "add_plant", "add_perception", "add_control",
           "add_logging", "add_visualization", "object_start_pose", "check_in_view",
           "table_sdf", "BodyPose"]
