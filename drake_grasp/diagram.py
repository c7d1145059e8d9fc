"""The closed loop of sec. 9 as one Drake diagram (``build_grasp_diagram``).

    MultibodyPlant (table, free object, Barrett hand on a 6-dof wrist) ── SceneGraph
      │ stereo rig (two RgbdSensors) ──► CgaPoseEstimator ──► GraspTargetLookup
      │                                                         │ X_WH_pregrasp, X_WH_target,
      │                                                         │ q_target (α_t), error (ε),
      │                                                         │ q_pregrasp (α_a)
      │                      GraspSequencer (wrist: approach, reach, close, lift, hold)
      │                              │ wrist desired state, grip error, latched
      │                      ExponentialBlendController (fingers, eq. 59 + eq. 40)
      └──────────────◄───────────────┘ desired-state ports (PD actuators)

The wrist stands in for the arm the paper's hand was mounted on: three prismatic and three
revolute joints (x, y, z, then yaw, pitch, roll), PD-actuated, with gravity off for the
wrist and the hand (an arm's controller would compensate their weight); the object has
gravity. Everything downstream of the cameras uses the estimate, never the true pose.
Every system and connection is named; ``drake-grasp diagram`` draws them
(docs/diagram.svg) and writes ``GetGraphvizString()`` beside it (docs/diagram.dot).
"""

from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import (PdControllerGains, PrismaticJoint, RevoluteJoint,
                                    SpatialInertia, UnitInertia)
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput, MatrixGain

from .grasping import build_target_table, support_plane
from .hand import add_barrett_hand
from .hand.model import ACTUATED_JOINTS
from .objects import object_sdf
from .perception import StereoRigParams
from .perception.rig import look_at
from .perception.render import add_stereo_rig
from .systems import CgaPoseEstimator, ExponentialBlendController, GraspTargetLookup
from .systems.grasp_sequencer import GraspSequencer, wrist_positions

#: The plant's step (s).
TIME_STEP = 0.002
#: Wrist PD gains: prismatic (N/m, N s/m) and revolute (N m/rad, N m s/rad).
PRISMATIC_GAINS = (4000.0, 200.0)
REVOLUTE_GAINS = (60.0, 3.0)

#: A grey-blue table: no orange in it, so colour segmentation does not take it for the
#: object (a brown one did, and the object was never found).
_TABLE_SDF = """<?xml version="1.0"?>
<sdf version="1.9" xmlns:drake="http://drake.mit.edu">
<model name="table">
  <link name="table">
    <visual name="top"><pose>0 0 -0.025 0 0 0</pose>
      <geometry><box><size>0.9 0.9 0.05</size></box></geometry>
      <material><diffuse>0.45 0.5 0.55 1</diffuse></material></visual>
    <collision name="top"><pose>0 0 -0.025 0 0 0</pose>
      <geometry><box><size>0.9 0.9 0.05</size></box></geometry>
      <drake:proximity_properties><drake:rigid_hydroelastic/>
        <drake:mu_dynamic>{friction}</drake:mu_dynamic>
      </drake:proximity_properties></collision>
  </link>
</model>
</sdf>
"""


@dataclass
class GraspDiagram:
    """What ``build_grasp_diagram`` returns: the diagram and handles into it."""

    diagram: object
    plant: object
    scene_graph: object
    obj: object
    object_body: object
    hand: object
    palm: object
    rig: StereoRigParams
    estimator: CgaPoseEstimator
    lookup: GraspTargetLookup
    sequencer: GraspSequencer
    fingers: ExponentialBlendController
    sensors: tuple
    loggers: dict
    visualizer: object = None
    model_center: np.ndarray = None   # the centre of the object's bounding box, in O


class _BodyPose(LeafSystem):
    """The pose X_WB of one body of a plant, from its body-poses port."""

    def __init__(self, body):
        super().__init__()
        self._index = int(body.index())
        self.DeclareAbstractInputPort("body_poses", AbstractValue.Make([RigidTransform()]))
        self.DeclareAbstractOutputPort("X_WB", lambda: AbstractValue.Make(RigidTransform()),
                                       self._calc)

    def _calc(self, context, output):
        output.set_value(self.get_input_port(0).Eval(context)[self._index])


def _wrist(plant):
    """Six PD-actuated joints from the world to a body the palm is welded to."""
    instance = plant.AddModelInstance("wrist")
    inertia = SpatialInertia(0.05, np.zeros(3), UnitInertia.SolidSphere(0.02))
    parent = plant.world_frame()
    axes = (("x", PrismaticJoint, [1, 0, 0]), ("y", PrismaticJoint, [0, 1, 0]),
            ("z", PrismaticJoint, [0, 0, 1]), ("yaw", RevoluteJoint, [0, 0, 1]),
            ("pitch", RevoluteJoint, [0, 1, 0]), ("roll", RevoluteJoint, [1, 0, 0]))
    for name, kind, axis in axes:
        body = plant.AddRigidBody(f"wrist_{name}", instance, inertia)
        joint = plant.AddJoint(kind(f"wrist_{name}", parent, body.body_frame(), axis))
        actuator = plant.AddJointActuator(f"wrist_{name}", joint)
        gains = PRISMATIC_GAINS if kind is PrismaticJoint else REVOLUTE_GAINS
        actuator.set_controller_gains(PdControllerGains(p=gains[0], d=gains[1]))
        parent = body.body_frame()
    return instance, parent


def object_start_pose(obj, position, yaw):
    """X_WO of the object standing on the table (z = 0 is its top) at (x, y), turned by yaw."""
    _, height = support_plane(obj)
    T = np.eye(4)
    T[:3, :3] = RotationMatrix.MakeZRotation(yaw).matrix()
    T[:3, 3] = [position[0], position[1], -height]
    return T


def build_grasp_diagram(scenario, meshcat=None):
    """The closed-loop diagram of ``scenario`` (a :class:`~drake_grasp.scenario.Scenario`).

    Returns
    -------
    GraspDiagram
        Call :func:`set_initial_state` on a context of its diagram before simulating.
    """
    scenario.check()
    obj = scenario.make_object()
    table_of_targets = build_target_table(obj)
    if not table_of_targets.targets:
        raise ValueError(f"no feasible grasp of the {obj.name}: {table_of_targets.reasons}")
    width, height = scenario.image_size
    rig = StereoRigParams(width=int(width), height=int(height),
                          X_WR=look_at(scenario.rig_eye, scenario.rig_target))
    X_WO = object_start_pose(obj, scenario.object.position, scenario.object.yaw)
    vertices, _ = obj.mesh(24)
    pixels, depths = rig.project(vertices @ X_WO[:3, :3].T + X_WO[:3, 3])
    if not (np.all(depths > 0) and pixels.min() >= 0 and np.all(pixels[..., 0] < width)
            and np.all(pixels[..., 1] < height)):
        raise ValueError(f"the {obj.name} at {scenario.object.position} is out of the "
                         "cameras' view")

    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=TIME_STEP, discrete_contact_approximation="sap"),
        builder)
    parser = Parser(plant)
    (table,) = parser.AddModelsFromString(_TABLE_SDF.format(friction=scenario.object.friction),
                                          "sdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("table", table))
    (instance,) = parser.AddModels(str(object_sdf(obj, mass=scenario.object.mass,
                                                  friction=scenario.object.friction)))
    object_body = plant.GetBodyByName(obj.name, instance)
    wrist, wrist_frame = _wrist(plant)
    hand = add_barrett_hand(plant, wrist_frame)
    plant.set_gravity_enabled(wrist, False)
    plant.set_gravity_enabled(hand, False)
    plant.Finalize()
    palm = plant.GetFrameByName("palm", hand).body()

    left, right = add_stereo_rig(builder, scene_graph, rig)
    hand_labels = [int(index) for index in plant.GetBodyIndices(hand)]
    hand_labels += [int(index) for index in plant.GetBodyIndices(wrist)]
    estimator = builder.AddNamedSystem("pose_estimator", CgaPoseEstimator(
        obj, rig, object_label=int(object_body.index()), segmentation=scenario.segmentation,
        occluder_labels=hand_labels, rate=scenario.camera_rate))
    for side, sensor in (("left", left), ("right", right)):
        builder.Connect(sensor.label_image_output_port(),
                        estimator.GetInputPort(f"{side}_label_image"))
        if scenario.segmentation == "color":
            builder.Connect(sensor.color_image_output_port(),
                            estimator.GetInputPort(f"{side}_color_image"))

    palm_pose = builder.AddNamedSystem("palm_pose", _BodyPose(palm))
    builder.Connect(plant.get_body_poses_output_port(), palm_pose.get_input_port(0))
    # q (4) of the hand from its state: the actuated joints' positions.
    hand_state = plant.get_state_output_port(hand)
    select = np.zeros((4, plant.num_positions(hand) + plant.num_velocities(hand)))
    for k, name in enumerate(ACTUATED_JOINTS):
        marker = np.zeros(plant.num_positions())
        marker[plant.GetJointByName(name, hand).position_start()] = 1.0
        select[k, :plant.num_positions(hand)] = plant.GetPositionsFromArray(hand, marker)
    configuration = builder.AddNamedSystem("hand_configuration", MatrixGain(select))
    builder.Connect(hand_state, configuration.get_input_port())

    lookup = builder.AddNamedSystem("target_lookup", GraspTargetLookup(
        table_of_targets, symmetry=obj.symmetry))
    builder.Connect(estimator.GetOutputPort("X_WO"), lookup.GetInputPort("X_WO"))
    builder.Connect(palm_pose.get_output_port(), lookup.GetInputPort("X_WH"))
    builder.Connect(configuration.get_output_port(), lookup.GetInputPort("q"))

    X_WP_start = RigidTransform(RollPitchYaw(scenario.hand_rpy),
                                np.asarray(scenario.hand_position)).GetAsMatrix4()
    sequencer = builder.AddNamedSystem("sequencer", GraspSequencer(scenario, X_WP_start))
    for name in ("X_WH_pregrasp", "X_WH_target", "error"):
        builder.Connect(lookup.GetOutputPort(name), sequencer.GetInputPort(name))
    builder.Connect(estimator.GetOutputPort("found"), sequencer.GetInputPort("found"))
    builder.Connect(sequencer.GetOutputPort("wrist_desired_state"),
                    plant.get_desired_state_input_port(wrist))

    fingers = builder.AddNamedSystem("finger_controller", ExponentialBlendController(
        period=scenario.control_period, squeeze=scenario.squeeze))
    builder.Connect(lookup.GetOutputPort("q_target"), fingers.GetInputPort("q_target"))
    builder.Connect(lookup.GetOutputPort("q_pregrasp"), fingers.GetInputPort("q_preshape"))
    builder.Connect(configuration.get_output_port(), fingers.GetInputPort("q_actual"))
    builder.Connect(sequencer.GetOutputPort("grip_error"), fingers.GetInputPort("error"))
    builder.Connect(sequencer.GetOutputPort("latched"), fingers.GetInputPort("latched"))
    # (q, q̇) in ACTUATED_JOINTS order → the hand's desired-state port, in actuator order.
    order = [ACTUATED_JOINTS.index(plant.get_joint_actuator(index).joint().name())
             for index in plant.GetJointActuatorIndices(hand)]
    permutation = np.zeros((8, 8))
    for row, column in enumerate(order + [4 + k for k in order]):
        permutation[row, column] = 1.0
    to_actuators = builder.AddNamedSystem("to_hand_actuators", MatrixGain(permutation))
    builder.Connect(fingers.GetOutputPort("q_desired"), to_actuators.get_input_port())
    builder.Connect(to_actuators.get_output_port(), plant.get_desired_state_input_port(hand))

    period = scenario.control_period
    loggers = {
        "error": LogVectorOutput(lookup.GetOutputPort("error"), builder, period),
        "q_actual": LogVectorOutput(configuration.get_output_port(), builder, period),
        "q_blend": LogVectorOutput(fingers.GetOutputPort("q_blend"), builder, period),
        "q_target": LogVectorOutput(lookup.GetOutputPort("q_target"), builder, period),
        "phase": LogVectorOutput(sequencer.GetOutputPort("phase"), builder, period),
        "found": LogVectorOutput(estimator.GetOutputPort("found"), builder, period),
    }
    for name, logger in loggers.items():
        logger.set_name(f"log_{name}")
    visualizer = None
    if meshcat is not None:
        from pydrake.geometry import MeshcatVisualizer

        from .systems.estimate_visualizer import EstimateVisualizer

        meshcat.SetCameraPose([0.45, -0.25, 0.35], [0.0, 0.15, 0.08])
        visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
        shown = builder.AddNamedSystem("estimate_visualizer", EstimateVisualizer(meshcat, obj))
        builder.Connect(estimator.GetOutputPort("X_WO"), shown.get_input_port(0))
        builder.Connect(estimator.GetOutputPort("found"), shown.get_input_port(1))
    diagram = builder.Build()
    diagram.set_name("drake_grasp")
    return GraspDiagram(diagram, plant, scene_graph, obj, object_body, hand, palm, rig,
                        estimator, lookup, sequencer, fingers, (left, right), loggers,
                        visualizer, estimator.estimator.model.center)


def set_initial_state(grasp, context, scenario):
    """Put the object on the table and the hand at its start, fingers open."""
    plant_context = grasp.plant.GetMyContextFromRoot(context)
    X_WO = object_start_pose(grasp.obj, scenario.object.position, scenario.object.yaw)
    grasp.plant.SetFreeBodyPose(plant_context, grasp.object_body, RigidTransform(X_WO))
    X_WP = RigidTransform(RollPitchYaw(scenario.hand_rpy), np.asarray(scenario.hand_position))
    q = wrist_positions(X_WP.GetAsMatrix4())
    for name, value in zip(("x", "y", "z"), q[:3]):
        grasp.plant.GetJointByName(f"wrist_{name}").set_translation(plant_context, value)
    for name, value in zip(("yaw", "pitch", "roll"), q[3:]):
        grasp.plant.GetJointByName(f"wrist_{name}").set_angle(plant_context, value)
    return X_WO
