"""The closed loop of sec. 9 as one Drake diagram, built from a Scenario in named steps
that a user can also call to assemble a diagram of their own:

    add_plant          MultibodyPlant (table, free object, Barrett hand on the wrist)
    add_perception     the stereo rig (two RgbdSensors, ImageNoise on the colour images
                       with rig.noise) → CgaPoseEstimator, and with hand_pose:
                       estimated CgaHandEstimator (the object against the seen hand)
    add_control        ObjectMotion (the object's motion filter) → GraspTargetLookup →
                       GraspSequencer (the wrist, and before the latch the fingers,
                       by the receding-horizon servo) and ExponentialBlendController
                       (eq. 59's α_d, the fingers' motor commands) →
                       TorqueSwitch (the seven finger joints) → the plant's
                       desired-state ports (PD actuators)
    add_object_forces  HoldTestForce (the hold test's pushes, when enabled) and
                       PushForce (the scenario's pushes) on the object
    add_contact_record ObjectContacts: the object's contacts before the latch
    add_logging        vector loggers of ε, the joint angles, the phase, found, which
                       fingers' clutch broke away, the servo's solves and the filter
    add_visualization  Meshcat: the scene, the estimate's translucent copy and the
                       servo's planned horizon

    MultibodyPlant ── SceneGraph ──► stereo rig ──► CgaPoseEstimator ── X_WO, found
        ▲   palm pose X_WH, hand q, motor angles          │
        │                          (CgaHandEstimator: X_WO against the seen hand, ready)
        │                                 GraspTargetLookup: X_WH_pregrasp, X_WH_target,
        │                                 q_target, q_reach (α_t), q_preshape (α_a), ε
        │              GraspSequencer (approach, reach, close, lift, hold, test): latched
        ├── wrist desired state ◄── GraspSequencer ◄─α_d─► ExponentialBlendController
        ├── hand desired state ◄── TorqueSwitch ◄── motor commands (eq. 59, eq. 40)
        └── applied force ◄── HoldTestForce (in the test phase, with a hold test)

The object's pose that the lookup, the sequencer and the fingers see is the estimate,
never the true one. In both modes the wrist is servoed in its own kinematics (the palm's
pose the lookup and the sequencer get is the plant's). With ``hand_pose: measured`` the
object's estimate goes to them as it is, in the world of the rig's calibration; with
``hand_pose: estimated`` the hand is estimated from its pixels too (CgaHandEstimator),
and they get the object where the cameras see it against the hand, placed on the
measured hand, so that a calibration error of the rig, which moves the seen hand and the
seen object alike, drops out (once the hand has been found: before, the calibration is
trusted).
The hand's joint angles are measured (the motors' encoders). Every system and connection
is named; ``drake-grasp diagram`` draws them.
"""

from dataclasses import dataclass
from typing import Any

import numpy as np
from pydrake.geometry import Meshcat, SceneGraph
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant
from pydrake.multibody.plant import ExternallyAppliedSpatialForceMultiplexer
from pydrake.multibody.tree import (Body, ModelInstanceIndex, PdControllerGains,
                                    PrismaticJoint, SpatialInertia, UnitInertia)
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial
from pydrake.systems.framework import Context, Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput, MatrixGain, VectorLogSink
from pydrake.systems.sensors import RgbdSensor

from .config import ConfigError, Scenario, TableConfig
from .grasping import TargetCatalog, build_target_catalog, support_plane
from .grasping.target import hand_surface_points
from .hand import BarrettKinematics, add_barrett_hand
from .hand.model import ACTUATED_JOINTS, joint_indices
from .hand.torque_switch import command_for
from .objects import ParametricSurface, object_sdf
from .objects.mesh import winding_numbers
from .perception import StereoRigParams
from .perception.render import add_stereo_rig
from .servo import HorizonServo
from .systems import (BodyPose, CgaHandEstimator, CgaPoseEstimator,
                      ExponentialBlendController, GraspSequencer, GraspTargetLookup,
                      HoldTestForce, ImageNoise, ObjectContacts, ObjectMotion, PushForce,
                      TorqueSwitch, add_torque_switch)
from .wrist import JOINTS, add_wrist, wrist_positions


@dataclass
class PlantParts:
    """What :func:`add_plant` adds: the plant, its scene graph and handles into them,
    and the palm's pose by the wrist's kinematics (``palm_pose``)."""

    plant: MultibodyPlant
    scene_graph: SceneGraph
    object_body: Body
    hand: ModelInstanceIndex
    wrist: ModelInstanceIndex
    palm: Body
    palm_pose: BodyPose
    table: Body


@dataclass
class Perception:
    """What :func:`add_perception` adds: the rig as calibrated, its two sensors, the
    object's estimator and, with ``hand_pose: estimated``, the hand's."""

    rig: StereoRigParams
    sensors: tuple[RgbdSensor, RgbdSensor]
    estimator: CgaPoseEstimator
    hand: CgaHandEstimator | None = None

    @property
    def object_pose(self) -> Any:
        """The port of the object's pose the controllers use: the estimate, or with an
        estimated hand the estimate relative to the seen hand (CgaHandEstimator's
        ``X_WO_relative``)."""
        return (self.estimator.X_WO_output if self.hand is None
                else self.hand.X_WO_relative_output)


@dataclass
class Control:
    """What :func:`add_control` adds: the object's motion filter, the three controllers,
    the palm's pose, the hand's configuration q (4) read off the plant, and the
    TorqueSwitch that drives the hand's joints from the finger controller's commands."""

    motion: ObjectMotion
    lookup: GraspTargetLookup
    sequencer: GraspSequencer
    fingers: ExponentialBlendController
    palm_pose: LeafSystem
    hand_configuration: MatrixGain
    torque_switch: TorqueSwitch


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
    contacts: ObjectContacts
    visualizer: Any = None
    hold_test: HoldTestForce | None = None
    pushes: PushForce | None = None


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
    """Raise ConfigError unless every vertex of the object's mesh at T_WO projects into
    both images, within the cameras' depth range."""
    vertices, _ = obj.mesh(24)
    pixels, depths = rig.project(vertices @ T_WO[:3, :3].T + T_WO[:3, 3])
    x, y = T_WO[:2, 3] + 0.0
    if not (np.all(depths > 0) and pixels.min() >= 0 and np.all(pixels[..., 0] < rig.width)
            and np.all(pixels[..., 1] < rig.height)):
        raise ConfigError(f"object.position: the {obj.name} at ({x:.3f}, {y:.3f}) m is out of "
                          "the cameras' view (rig.eye, rig.target)")
    near, far = rig.depth_range
    if depths.min() < near or depths.max() > far:
        raise ConfigError(f"object.position: the {obj.name} at ({x:.3f}, {y:.3f}) m is "
                          f"{depths.min():.3f}-{depths.max():.3f} m from the cameras, outside "
                          f"the depth they render ({near:g}-{far:g} m, rig.depth_range)")


def check_on_table(obj: ParametricSurface, T_WO: np.ndarray, table: TableConfig) -> None:
    """Raise ConfigError unless the object at T_WO stands wholly on the table's top."""
    vertices, _ = obj.mesh(24)
    footprint = vertices @ T_WO[:2, :3].T + T_WO[:2, 3]
    half = np.asarray(table.size) / 2
    if np.any(np.abs(footprint) > half):
        x, y = T_WO[:2, 3] + 0.0
        raise ConfigError(f"object.position: the {obj.name} at ({x:.3f}, {y:.3f}) m overhangs "
                          f"the table, whose top spans x in ±{half[0]:g} m and y in "
                          f"±{half[1]:g} m (table.size)")


def check_hand_start(obj: ParametricSurface, T_WO: np.ndarray, scenario: Scenario) -> None:
    """Raise ConfigError unless the open hand at its start is clear of the table's top
    and of the object at T_WO (every point of its collision geometry outside them)."""
    wrist = scenario.wrist
    X_WH = RigidTransform(RollPitchYaw(wrist.start_rpy), np.asarray(wrist.start_position))
    points, _ = hand_surface_points(BarrettKinematics(), np.zeros(4))
    points = points @ X_WH.rotation().matrix().T + X_WH.translation()
    lowest = float(points[:, 2].min())
    if lowest < 0.0:
        raise ConfigError(f"wrist.start_position: the open hand would start "
                          f"{1000 * -lowest:.0f} mm below the table's top (z = 0 m); raise "
                          "it or turn it (wrist.start_rpy)")
    vertices, triangles = obj.mesh(24)
    local = (points - T_WO[:3, 3]) @ T_WO[:3, :3]
    # Only points inside the mesh's bounding box can be inside the mesh.
    local = local[np.all((local >= vertices.min(axis=0)) & (local <= vertices.max(axis=0)),
                         axis=1)]
    if len(local) and np.any(winding_numbers(local, vertices, triangles) > 0.5):
        where = (T_WO[:3, 3].round(3) + 0.0).tolist()
        raise ConfigError(f"wrist.start_position: the open hand would start inside the "
                          f"{obj.name} (at {where} m); move it away")


def check_scenario(scenario: Scenario) -> ParametricSurface:
    """Check ``scenario`` whole, before anything is built: its fields
    (:meth:`Scenario.check`), then that the object stands on the table and in the
    cameras' view at its start and after each disturbance, and that the hand starts
    clear of the table and the object. Returns the scenario's object.

    Raises
    ------
    ConfigError
        One line naming the field to change.
    """
    scenario.check()
    obj = scenario.make_object()
    T_WO = object_start_pose(obj, scenario.object.position, scenario.object.yaw)
    check_on_table(obj, T_WO, scenario.table)
    check_in_view(obj, scenario.rig.params(), T_WO)
    check_hand_start(obj, T_WO, scenario)
    moved = T_WO.copy()
    order = sorted(range(len(scenario.disturbances)),
                   key=lambda i: scenario.disturbances[i].time)
    for i in order:                   # where each disturbance puts the object, in turn
        dx, dy, dyaw = scenario.disturbances[i].offset
        moved[:3, :3] = RotationMatrix.MakeZRotation(dyaw).matrix() @ moved[:3, :3]
        moved[:2, 3] += [dx, dy]          # as run.py moves it: turned in place, then shifted
        try:
            check_on_table(obj, moved, scenario.table)
            check_in_view(obj, scenario.rig.params(), moved)
        except ConfigError as error:
            raise ConfigError(f"disturbances[{i}].offset: after it, "
                              + str(error).removeprefix("object.position: ")) from None
    return obj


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
    mass, density = (None, spec.density) if spec.density > 0 else (spec.mass, None)
    (instance,) = parser.AddModels(str(object_sdf(obj, mass=mass, density=density,
                                                  friction=spec.friction,
                                                  com_offset=spec.com_offset)))
    object_body = plant.GetBodyByName(obj.name, instance)
    if scenario.conveyor.moving:
        _mount_conveyor(plant, table)
    else:
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("table", table))
    wrist, wrist_frame = add_wrist(plant, scenario.wrist)
    hand = add_barrett_hand(plant, wrist_frame)
    plant.set_gravity_enabled(wrist, False)
    plant.set_gravity_enabled(hand, False)
    plant.Finalize()
    if scenario.conveyor.moving:
        _drive_conveyor(builder, plant, table, scenario)
    palm = plant.GetFrameByName("palm", hand).body()
    palm_pose = builder.AddNamedSystem("palm_pose", BodyPose(palm, "X_WH"))
    builder.Connect(plant.get_body_poses_output_port(), palm_pose.body_poses_input)
    return PlantParts(plant, scene_graph, object_body, hand, wrist, palm, palm_pose,
                      plant.GetBodyByName("table", table))


#: PD gains (N/m, N s/m) of the conveyor's two joints: the belt keeps to its speed
#: under the object's friction.
CONVEYOR_GAINS = (2e4, 2e3)


def _mount_conveyor(plant: MultibodyPlant, table: ModelInstanceIndex) -> None:
    """The table on two PD-actuated prismatic joints (x, then y) from the world."""
    carriage = plant.AddRigidBody("conveyor_carriage", table, SpatialInertia(
        1.0, np.zeros(3), UnitInertia.SolidSphere(0.05)))
    parent = plant.world_frame()
    for name, axis, child in (("x", (1, 0, 0), carriage.body_frame()),
                              ("y", (0, 1, 0), plant.GetFrameByName("table", table))):
        joint = plant.AddJoint(PrismaticJoint(f"conveyor_{name}", parent, child, list(axis)))
        actuator = plant.AddJointActuator(f"conveyor_{name}", joint)
        actuator.set_controller_gains(PdControllerGains(p=CONVEYOR_GAINS[0],
                                                        d=CONVEYOR_GAINS[1]))
        parent = child


def _drive_conveyor(builder: DiagramBuilder, plant: MultibodyPlant,
                    table: ModelInstanceIndex, scenario: Scenario) -> None:
    """The conveyor's desired state: still until ``conveyor.start``, then moving at
    ``conveyor.velocity`` to the end of the run."""
    start, end = scenario.conveyor.start, scenario.duration + 1.0
    velocity = np.asarray(scenario.conveyor.velocity, dtype=float)
    times = [0.0, start, end] if start > 0 else [0.0, end]
    positions = np.stack([velocity * (t - start) if t > start else np.zeros(2)
                          for t in times], axis=1)
    source = builder.AddNamedSystem("conveyor_drive", TrajectorySource(
        PiecewisePolynomial.FirstOrderHold(times, positions), output_derivative_order=1))
    builder.Connect(source.get_output_port(), plant.get_desired_state_input_port(table))


def add_perception(builder: DiagramBuilder, parts: PlantParts, scenario: Scenario,
                   obj: ParametricSurface) -> Perception:
    """The stereo rig (``scenario.rig``, rendered from its true pose) and the pose
    estimator (``scenario.estimator``, which uses the rig's calibrated pose: the true one
    moved by ``rig.calibration_error``), its images connected, through ImageNoise when
    ``rig.noise`` is set; the hand's and the wrist's bodies are the estimator's
    occluders."""
    rig = scenario.rig.params(calibrated=True)
    left, right = add_stereo_rig(builder, parts.scene_graph, scenario.rig.params())
    plant = parts.plant
    occluders = [int(index) for index in plant.GetBodyIndices(parts.hand)]
    occluders += [int(index) for index in plant.GetBodyIndices(parts.wrist)]
    estimator = builder.AddNamedSystem("pose_estimator", CgaPoseEstimator(
        obj, rig, scenario.estimator, rate=scenario.rig.rate,
        object_label=int(parts.object_body.index()), occluder_labels=occluders))
    estimator.estimator.lines        # its viewpoints built (or read) now, not in a frame
    for k, (sensor, side) in enumerate(((left, "left"), (right, "right"))):
        builder.Connect(sensor.label_image_output_port(), estimator.label_inputs[side])
        if side in estimator.color_inputs:
            color = sensor.color_image_output_port()
            if scenario.rig.noise > 0:
                noise = builder.AddNamedSystem(f"{side}_image_noise", ImageNoise(
                    scenario.rig.noise, seed=2 * scenario.seed + k))
                builder.Connect(color, noise.color_image_input)
                color = noise.noisy_image_output
            builder.Connect(color, estimator.color_inputs[side])
    hand = None
    if scenario.hand_pose == "estimated":
        hand = builder.AddNamedSystem("hand_estimator", CgaHandEstimator(
            rig, scenario.estimator, scenario.rig.rate, scenario.frames_per_hand_fit,
            hand_labels=[int(i) for i in plant.GetBodyIndices(parts.hand)],
            object_label=int(parts.object_body.index())))
        for sensor, side in ((left, "left"), (right, "right")):
            builder.Connect(sensor.label_image_output_port(), hand.label_inputs[side])
        builder.Connect(parts.palm_pose.pose_output, hand.X_WH_measured_input)
        joints = builder.AddNamedSystem("hand_joints", MatrixGain(
            _joint_selection(plant, parts.hand, ACTUATED_JOINTS)))
        builder.Connect(plant.get_state_output_port(parts.hand), joints.get_input_port())
        builder.Connect(joints.get_output_port(), hand.joints_input)
        builder.Connect(estimator.X_WO_output, hand.X_WO_input)
    return Perception(rig, (left, right), estimator, hand)


def _joint_selection(plant: MultibodyPlant, hand: ModelInstanceIndex,
                     names: tuple[str, ...]) -> np.ndarray:
    """The matrix (len(names), nq + nv) that reads the named joints' angles off the
    hand's state."""
    select = np.zeros((len(names), plant.num_positions(hand) + plant.num_velocities(hand)))
    positions, _ = joint_indices(plant, hand, names)
    select[np.arange(len(names)), positions] = 1.0
    return select


def _motor_angles(plant: MultibodyPlant, hand: ModelInstanceIndex) -> np.ndarray:
    """The matrix (4, nq + nv) that reads the motor angles (spread, fingers 1-3) off
    the hand's state: :func:`~drake_grasp.hand.torque_switch.command_for` of its seven
    joints, which is linear."""
    return command_for(np.eye(7)).T @ _joint_selection(plant, hand, ACTUATED_JOINTS)


def add_control(builder: DiagramBuilder, parts: PlantParts, perception: Perception,
                scenario: Scenario, catalog: TargetCatalog, obj: ParametricSurface) -> Control:
    """The object's motion filter (``scenario.prediction``), the target lookup
    (``scenario.lookup``), the sequencer (``scenario.sequencer``, the wrist, servoed as
    ``scenario.servo`` says, clear of the object ``obj``) and the finger controller
    (``scenario.fingers``), all ticking every ``scenario.control_period`` (the filter
    at the estimator's rate), wired between the estimator and the plant."""
    plant, period = parts.plant, scenario.control_period
    estimator = perception.estimator
    palm_pose = parts.palm_pose
    configuration = builder.AddNamedSystem(
        "hand_configuration", MatrixGain(_joint_selection(plant, parts.hand, ACTUATED_JOINTS[:4])))
    builder.Connect(plant.get_state_output_port(parts.hand), configuration.get_input_port())
    motors = builder.AddNamedSystem("motor_angles",
                                    MatrixGain(_motor_angles(plant, parts.hand)))
    builder.Connect(plant.get_state_output_port(parts.hand), motors.get_input_port())

    motion = builder.AddNamedSystem("object_motion", ObjectMotion(
        scenario.prediction, scenario.rig.rate, period))
    builder.Connect(perception.object_pose, motion.X_WO_input)
    builder.Connect(estimator.found_output, motion.found_input)
    builder.Connect(estimator.confidence_output, motion.confidence_input)
    lookup = builder.AddNamedSystem("target_lookup", GraspTargetLookup(
        catalog, scenario.lookup, period))
    builder.Connect(motion.X_WO_output, lookup.X_WO_input)
    builder.Connect(palm_pose.pose_output, lookup.X_WH_input)

    wrist = scenario.wrist
    X_WH_start = RigidTransform(RollPitchYaw(wrist.start_rpy), np.asarray(wrist.start_position))
    sequencer = builder.AddNamedSystem("sequencer", GraspSequencer(
        scenario.sequencer, period, X_WH_start,
        # The test phase runs a tick past the force's schedule, which HoldTestForce starts
        # at the tick after it sees the phase.
        test_time=scenario.hold_test.total_time + period if scenario.hold_test.enabled else 0.0,
        servo=(HorizonServo(scenario.servo, period, obj,
                            finger_speed=scenario.fingers.max_speed)
               if scenario.servo.planner == "horizon" else None)))
    builder.Connect(lookup.X_WH_pregrasp_output, sequencer.X_WH_pregrasp_input)
    builder.Connect(lookup.X_WH_target_output, sequencer.X_WH_target_input)
    builder.Connect(estimator.found_output, sequencer.found_input)
    builder.Connect(motion.X_WO_output, sequencer.X_WO_input)
    builder.Connect(motion.velocity_output, sequencer.object_velocity_input)
    builder.Connect(configuration.get_output_port(), sequencer.hand_configuration_input)
    builder.Connect(sequencer.wrist_desired_state_output,
                    plant.get_desired_state_input_port(parts.wrist))

    fingers = builder.AddNamedSystem("finger_controller", ExponentialBlendController(
        scenario.fingers, period))
    builder.Connect(lookup.q_target_output, fingers.q_target_input)
    builder.Connect(lookup.q_reach_output, fingers.q_reach_input)
    builder.Connect(lookup.q_preshape_output, fingers.q_preshape_input)
    builder.Connect(motors.get_output_port(), fingers.q_actual_input)
    builder.Connect(lookup.epsilon_output, fingers.epsilon_input)
    builder.Connect(sequencer.latched_output, fingers.latched_input)
    if (scenario.servo.planner == "horizon" and scenario.servo.fingers
            and scenario.fingers.law == "preshape"):
        # The horizon plans the fingers from their command towards eq. 59's α_d.
        builder.Connect(fingers.q_blend_output, sequencer.q_blend_input)
        builder.Connect(fingers.q_desired_output, sequencer.q_desired_input)
        builder.Connect(sequencer.finger_goal_output, fingers.finger_goal_input)
    switch = add_torque_switch(builder, plant, parts.hand)
    builder.Connect(fingers.q_desired_output, switch.command_input)
    return Control(motion, lookup, sequencer, fingers, palm_pose, configuration, switch)


def add_object_forces(builder: DiagramBuilder, parts: PlantParts, control: Control,
                      scenario: Scenario) -> tuple[HoldTestForce | None, PushForce | None]:
    """The forces on the object through the plant's spatial-force input: the hold test's
    (``scenario.hold_test``, during the sequencer's ``test`` phase, when enabled) and the
    scenario's ``pushes``; (None, None) when it has neither."""
    ports = []
    hold_test = pushes = None
    if scenario.hold_test.enabled:
        hold_test = builder.AddNamedSystem("hold_test", HoldTestForce(
            scenario.hold_test, parts.object_body, scenario.control_period))
        builder.Connect(control.sequencer.phase_output, hold_test.phase_input)
        ports.append(hold_test.force_output)
    if scenario.pushes:
        pushes = builder.AddNamedSystem("pushes", PushForce(
            [(p.time, p.duration, p.force) for p in scenario.pushes], parts.object_body))
        ports.append(pushes.force_output)
    target = parts.plant.get_applied_spatial_force_input_port()
    if len(ports) == 1:
        builder.Connect(ports[0], target)
    elif ports:
        mux = builder.AddNamedSystem("object_forces",
                                     ExternallyAppliedSpatialForceMultiplexer(len(ports)))
        for k, port in enumerate(ports):
            builder.Connect(port, mux.get_input_port(k))
        builder.Connect(mux.get_output_port(), target)
    return hold_test, pushes


def add_contact_record(builder: DiagramBuilder, parts: PlantParts, control: Control,
                       period: float) -> ObjectContacts:
    """ObjectContacts: the object's contacts with anything but the table and the
    fingertips, before the latch, every ``period`` s."""
    contacts = builder.AddNamedSystem("object_contacts", ObjectContacts(
        parts.plant, parts.scene_graph.model_inspector(), parts.object_body, parts.table,
        period))
    builder.Connect(parts.plant.get_contact_results_output_port(),
                    contacts.contact_results_input)
    builder.Connect(control.sequencer.phase_output, contacts.phase_input)
    return contacts


def add_logging(builder: DiagramBuilder, perception: Perception, control: Control,
                period: float) -> dict[str, VectorLogSink]:
    """Loggers, every ``period`` s, of ε, the hand's angles (actual, α_d of eq. 59,
    α_t), the phase, whether the estimate is found (and the hand's, when estimated),
    which fingers' TorqueSwitch has broken away, the servo's solve (time, success,
    slack) and where it has the fingers (its ``finger_goal``), and the motion filter's
    state and variances; named ``log_<signal>``."""
    signals = {
        "epsilon": control.lookup.epsilon_output,
        "q_actual": control.hand_configuration.get_output_port(),
        "q_blend": control.fingers.q_blend_output,
        "q_target": control.lookup.q_target_output,
        "phase": control.sequencer.phase_output,
        "found": perception.estimator.found_output,
        "broken": control.torque_switch.broken_output,
        "servo": control.sequencer.servo_output,
        "finger_goal": control.sequencer.finger_goal_output,
        "motion": control.motion.state_output,
    }
    if perception.hand is not None:
        signals["hand_found"] = perception.hand.found_output
    variance = builder.AddNamedSystem("motion_variance", MatrixGain(
        np.eye(144)[::13]))                           # the covariance's diagonal
    builder.Connect(control.motion.covariance_output, variance.get_input_port())
    signals["motion_variance"] = variance.get_output_port()
    loggers = {}
    for name, port in signals.items():
        loggers[name] = LogVectorOutput(port, builder, period)
        loggers[name].set_name(f"log_{name}")
    return loggers


def add_visualization(builder: DiagramBuilder, parts: PlantParts, perception: Perception,
                      meshcat: Meshcat, obj: ParametricSurface, scenario: Scenario,
                      control: Control | None = None) -> Any:
    """Meshcat: the scene (MeshcatVisualizer), the estimate as a translucent copy of the
    object (EstimateVisualizer), the two cameras (dark boxes with their axes) and, given
    the ``control``, the servo's planned horizon (HorizonVisualizer), the view framing
    the hand's start and the object."""
    from pydrake.geometry import Box, MeshcatVisualizer, Rgba

    from .systems.estimate_visualizer import EstimateVisualizer
    from .systems.horizon_visualizer import HorizonVisualizer

    axes = ((Box(0.06, 0.003, 0.003), [0.03, 0.0, 0.0], Rgba(0.9, 0.1, 0.1, 1.0)),
            (Box(0.003, 0.06, 0.003), [0.0, 0.03, 0.0], Rgba(0.1, 0.8, 0.1, 1.0)),
            (Box(0.003, 0.003, 0.06), [0.0, 0.0, 0.03], Rgba(0.1, 0.3, 0.9, 1.0)))
    for side, T_WC in zip(("left", "right"), scenario.rig.params().camera_poses()):  # true
        path = f"/drake_grasp/cameras/{side}"      # x right, y down, z the view
        meshcat.SetObject(f"{path}/body", Box(0.03, 0.02, 0.04), Rgba(0.15, 0.15, 0.18, 1.0))
        for name, (shape, offset, color) in zip("xyz", axes):
            meshcat.SetObject(f"{path}/{name}", shape, color)
            meshcat.SetTransform(f"{path}/{name}", RigidTransform(offset))
        meshcat.SetTransform(path, RigidTransform(T_WC))
    hand = np.asarray(scenario.wrist.start_position)
    thing = np.r_[scenario.object.position, 0.5 * obj.size]
    middle = 0.5 * (hand + thing)
    meshcat.SetCameraPose(middle + [0.45, -0.4, 0.15], middle)
    visualizer = MeshcatVisualizer.AddToBuilder(builder, parts.scene_graph, meshcat)
    shown = builder.AddNamedSystem("estimate_visualizer", EstimateVisualizer(meshcat, obj))
    builder.Connect(perception.estimator.X_WO_output, shown.X_WO_input)
    builder.Connect(perception.estimator.found_output, shown.found_input)
    if control is not None:
        horizon = builder.AddNamedSystem("horizon_visualizer", HorizonVisualizer(meshcat))
        builder.Connect(control.sequencer.horizon_output, horizon.horizon_input)
        builder.Connect(control.hand_configuration.get_output_port(),
                        horizon.hand_configuration_input)
    return visualizer


def build_closed_loop(scenario: Scenario, meshcat: Meshcat | None = None) -> ClosedLoop:
    """The closed-loop diagram of ``scenario``: the object and its target catalogue, the
    view check, then the steps above.

    Raises
    ------
    ConfigError
        For a bad scenario (naming the field), an object with no feasible target, or
        one out of the cameras' view.
    """
    obj = check_scenario(scenario)
    catalog = build_target_catalog(obj, styles=tuple(scenario.lookup.styles))
    if not catalog.targets:
        reasons = "; ".join(f"style {style}: {why}" for style, why in
                            sorted(catalog.reasons.items()))
        raise ConfigError(f"no feasible grasp of the {obj.name} ({reasons})")
    builder = DiagramBuilder()
    parts = add_plant(builder, scenario, obj)
    perception = add_perception(builder, parts, scenario, obj)
    control = add_control(builder, parts, perception, scenario, catalog, obj)
    hold_test, pushes = add_object_forces(builder, parts, control, scenario)
    contacts = add_contact_record(builder, parts, control, scenario.control_period)
    loggers = add_logging(builder, perception, control, scenario.control_period)
    visualizer = (add_visualization(builder, parts, perception, meshcat, obj, scenario,
                                    control) if meshcat is not None else None)
    diagram = builder.Build()
    diagram.set_name("drake_grasp")
    return ClosedLoop(diagram, obj, catalog, parts, perception, control, loggers, contacts,
                      visualizer, hold_test, pushes)


def release(loop: ClosedLoop) -> None:
    """Let Python free the diagram of ``loop`` and everything it holds; the loop is
    unusable afterwards.

    With pydrake 1.51, a diagram that holds systems written in Python is never freed:
    the collector does not break the cycles that pydrake's bindings make between such
    a system, its ports and its diagram (measured: 15 MiB kept by every closed-loop run;
    Drake issues 14387, 22515, 24162). Emptying the attributes of our systems breaks
    them: the diagram and the systems then go when their last reference does. Their
    callbacks hold them weakly (:func:`drake_grasp.systems.callbacks.weak`) for the
    same reason.
    """
    for system in loop.diagram.GetSystems():
        if not type(system).__module__.startswith("pydrake"):
            vars(system).clear()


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


__all__ = ["build_closed_loop", "set_initial_state", "release", "ClosedLoop", "PlantParts",
           "Perception", "Control", "add_plant", "add_perception", "add_control",
           "add_object_forces", "add_contact_record", "add_logging", "add_visualization", "object_start_pose",
           "check_in_view", "check_on_table", "check_hand_start", "check_scenario",
           "table_sdf"]
