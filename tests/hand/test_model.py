"""The hand in Drake: the SDF against the CGA kinematics, the Jacobian, and a simulation."""

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (AddMultibodyPlant, DiscreteContactApproximation,
                                     MultibodyPlant, MultibodyPlantConfig)
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from drake_grasp.hand import (BarrettKinematics, BarrettParams, add_barrett_hand,
                              get_hand_positions, hand_desired_state, hand_frames,
                              set_hand_positions)
from drake_grasp.hand.model import HAND_URL, JOINT_SOURCES, model_directory, register_package
from drake_grasp.hand.sdf import DEFAULT_SDF, barrett_hand_sdf

from .test_kinematics import random_configurations


def welded_hand(params=BarrettParams()):
    plant = MultibodyPlant(time_step=0.001)
    hand = add_barrett_hand(plant, plant.world_frame(), params=params)
    plant.Finalize()
    return plant, hand, plant.CreateDefaultContext()


def tip_positions(plant, hand, context):
    palm, tips = hand_frames(plant, hand)
    return np.array([plant.CalcPointsPositions(context, tip, np.zeros(3), palm)[:, 0]
                     for tip in tips])


@pytest.mark.parametrize("params", [BarrettParams(), BarrettParams(A1=0.055, A3=0.06,
                                                                   D3=0.011, Phi2=0.1)])
def test_plant_fingertips_equal_cga_fingertips(params):
    plant, hand, context = welded_hand(params)
    kinematics = BarrettKinematics(params)
    worst = 0.0
    for q in random_configurations(200, seed=11, params=params):
        set_hand_positions(plant, context, hand, q)
        worst = max(worst, np.abs(tip_positions(plant, hand, context)
                                  - kinematics.fingertip_positions(q)).max())
        np.testing.assert_allclose(get_hand_positions(plant, context, hand), q, atol=1e-15)
    assert worst < 1e-9


def decoupled_matrix(plant, hand):
    """d(plant positions)/d(decoupled q) for the welded hand, (nq, 7): the spread moves
    both spread joints."""
    C = np.zeros((plant.num_positions(), 7))
    for name, index in JOINT_SOURCES.items():
        C[plant.GetJointByName(name, hand).position_start(), index] = 1.0
    return C


def coupling_matrix(plant, hand):
    """d(plant positions)/dq for the welded hand, (nq, 4): the outer joints at 1/3."""
    return decoupled_matrix(plant, hand) @ np.vstack([np.eye(4), np.c_[np.zeros(3),
                                                                         np.eye(3) / 3]])


def test_cga_jacobian_equals_plant_jacobian():
    plant, hand, context = welded_hand()
    kinematics = BarrettKinematics()
    palm, tips = hand_frames(plant, hand)
    C = coupling_matrix(plant, hand)
    for q in random_configurations(50, seed=12):
        set_hand_positions(plant, context, hand, q)
        J = kinematics.fingertip_jacobian(q)
        for k, tip in enumerate(tips):
            J_plant = plant.CalcJacobianTranslationalVelocity(
                context, JacobianWrtVariable.kQDot, tip, np.zeros(3), palm, palm) @ C
            np.testing.assert_allclose(J[k], J_plant, atol=1e-8)


def test_plant_equals_cga_kinematics_at_decoupled_configurations():
    """The fingertips and their Jacobian at outer angles off the coupling, against the
    plant's own frames and Jacobian (d(positions)/dq: spread moves both spread joints)."""
    from .test_kinematics import random_decoupled

    plant, hand, context = welded_hand()
    kinematics = BarrettKinematics()
    palm, tips = hand_frames(plant, hand)
    C = decoupled_matrix(plant, hand)
    worst = 0.0
    for q in random_decoupled(100, seed=13):
        set_hand_positions(plant, context, hand, q)
        np.testing.assert_allclose(get_hand_positions(plant, context, hand, size=7), q,
                                   atol=1e-15)
        worst = max(worst, np.abs(tip_positions(plant, hand, context)
                                  - kinematics.fingertip_positions(q)).max())
        J = kinematics.fingertip_jacobian(q)
        for k, tip in enumerate(tips):
            J_plant = plant.CalcJacobianTranslationalVelocity(
                context, JacobianWrtVariable.kQDot, tip, np.zeros(3), palm, palm) @ C
            np.testing.assert_allclose(J[k], J_plant, atol=1e-8)
    assert worst < 1e-9


def test_model_has_the_documented_structure():
    plant, hand, context = welded_hand()
    assert plant.num_actuators(hand) == 7
    assert plant.num_positions(hand) == 8
    assert plant.num_constraints() == 1                    # spread_2 mimics spread_1
    actuated = sorted(plant.get_joint_actuator(i).joint().name()
                      for i in plant.GetJointActuatorIndices(hand))
    assert actuated == sorted(["spread_1", "inner_1", "inner_2", "inner_3", "outer_1",
                               "outer_2", "outer_3"])
    mass = sum(plant.get_body(b).default_mass() for b in plant.GetBodyIndices(hand))
    assert mass == pytest.approx(1.18)
    np.testing.assert_allclose(np.degrees(plant.GetJointByName("outer_1", hand)
                                          .position_upper_limits()), [90.0])
    # Fingertip frames: z is the outward normal of the pad (pointing at the object).
    set_hand_positions(plant, context, hand, np.zeros(4))
    palm, tips = hand_frames(plant, hand)
    z_tip = tips[2].CalcPose(context, palm).rotation().matrix()[:, 2]
    angle = BarrettParams().Phi2 + BarrettParams().Phi3
    np.testing.assert_allclose(z_tip, [0, -np.sin(angle), np.cos(angle)], atol=1e-12)


def test_committed_sdf_is_the_generated_one():
    assert DEFAULT_SDF.read_text() == barrett_hand_sdf(), (
        "models/sdf/barrett_hand.sdf is stale: run python -m drake_grasp.hand.sdf")


def test_package_url_resolves_from_the_checkout():
    parser = Parser(MultibodyPlant(0.001))
    register_package(parser)
    register_package(parser)  # idempotent
    assert parser.package_map().ResolveUrl(HAND_URL) == str(model_directory() /
                                                             "barrett_hand.sdf")


def test_add_barrett_hand_rejects_unsuitable_plants():
    with pytest.raises(ValueError, match="discrete MultibodyPlant"):
        add_barrett_hand(MultibodyPlant(time_step=0.0))
    tamsi = MultibodyPlant(time_step=0.001)
    tamsi.set_discrete_contact_approximation(DiscreteContactApproximation.kTamsi)
    with pytest.raises(ValueError, match="SAP contact approximation"):
        add_barrett_hand(tamsi)
    finalized = MultibodyPlant(time_step=0.001)
    finalized.Finalize()
    with pytest.raises(ValueError, match="not finalized"):
        add_barrett_hand(finalized)
    with pytest.raises(ValueError, match="without a parent_frame"):
        from pydrake.math import RigidTransform

        add_barrett_hand(MultibodyPlant(time_step=0.001), X_PH=RigidTransform())


def test_two_hands_and_a_floating_hand():
    plant = MultibodyPlant(time_step=0.001)
    first = add_barrett_hand(plant)
    second = add_barrett_hand(plant, name="left")
    plant.Finalize()
    assert plant.GetModelInstanceName(second) == "left::barrett_hand"
    assert plant.num_positions(first) == 8 + 7  # a free palm


def test_set_hand_positions_rejects_bad_q():
    plant, hand, context = welded_hand()
    with pytest.raises(ValueError, match="outside its range"):
        set_hand_positions(plant, context, hand, [0, 0, 0, -1])
    with pytest.raises(ValueError, match=r"shape \(4,\)"):
        set_hand_positions(plant, context, hand, np.zeros((2, 4)))


def test_simulated_hand_reaches_a_constant_desired_state():
    """hand_desired_state holds the hand at q (no TorqueSwitch): each joint's PD takes it
    there; the free finger's coupling through the switch is tested in
    tests/systems/test_torque_switch.py."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.001,
                                                      discrete_contact_approximation="sap"),
                                 builder)
    hand = add_barrett_hand(plant, plant.world_frame())
    plant.Finalize()
    target = np.array([0.5, 1.0, 1.2, 0.8])
    source = builder.AddSystem(ConstantVectorSource(hand_desired_state(plant, hand, target)))
    builder.Connect(source.get_output_port(), plant.get_desired_state_input_port(hand))
    logger = LogVectorOutput(plant.get_state_output_port(hand), builder, publish_period=0.002)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(1.5)
    log = logger.FindLog(simulator.get_context())
    position = {name: log.data()[plant.GetJointByName(name, hand).position_start()]
                for name in JOINT_SOURCES}
    q = np.stack([position[n] for n in ("spread_1", "inner_1", "inner_2", "inner_3")])
    error = np.abs(q - target[:, None]).max(axis=0)
    times = log.sample_times()
    # docs/results.md: within 9.9e-3 rad from 0.1 s on, 1.4e-3 rad at 1.5 s (the PD's
    # gravity sag), each outer joint 3.5e-4 rad off a third of its inner target, the
    # spread joints together to 1.3e-6 rad; bounds 10-40% above those.
    assert error[0] > 0.5                                      # it starts far off
    assert np.all(error[times >= 0.1] < 0.011)
    assert error[-1] < 1.6e-3
    for k in (1, 2, 3):
        assert abs(position[f"outer_{k}"][-1] - target[k] / 3) < 5e-4
    assert np.abs(position["spread_1"] - position["spread_2"]).max() < 2e-6
    assert plant.GetJointByName("spread_1", hand).revolute_axis()[2] == -1.0
    assert plant.GetJointByName("spread_2", hand).revolute_axis()[2] == 1.0


def scene(params=BarrettParams(), box_size=None):
    """A welded hand with SceneGraph (and optionally a welded box between the fingers)."""
    from pydrake.geometry import AddCompliantHydroelasticProperties, Box, ProximityProperties
    from pydrake.math import RigidTransform
    from pydrake.multibody.plant import CoulombFriction

    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=0.001, discrete_contact_approximation="sap"), builder)
    hand = add_barrett_hand(plant, plant.world_frame(), params=params)
    if box_size is not None:
        properties = ProximityProperties()
        AddCompliantHydroelasticProperties(0.01, 1e6, properties)
        properties.AddProperty("material", "coulomb_friction", CoulombFriction(0.8, 0.8))
        plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform([0, 0, 0.14]),
                                        Box(*box_size), "box", properties)
    plant.Finalize()
    return builder, plant, scene_graph, hand


def test_fingertips_lie_on_the_pads_facing_outward():
    builder, plant, scene_graph, hand = scene()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    query = scene_graph.get_query_output_port().Eval(
        scene_graph.GetMyContextFromRoot(context))
    inspector = query.inspector()
    for q in random_configurations(5, seed=13):
        set_hand_positions(plant, plant_context, hand, q)
        query = scene_graph.get_query_output_port().Eval(
            scene_graph.GetMyContextFromRoot(context))
        palm, tips = hand_frames(plant, hand)
        for k, tip in enumerate(tips, start=1):
            X_WT = tip.CalcPoseInWorld(plant_context)
            distances = {inspector.GetName(d.id_G): d.distance for d in
                         query.ComputeSignedDistanceToPoint(X_WT.translation(), 0.02)}
            pad, body = f"barrett_hand::outer_link_{k}_pad_collision", \
                f"barrett_hand::outer_link_{k}_body_collision"
            assert abs(distances[pad]) < 1e-9          # on the pad's surface
            assert distances[body] == pytest.approx(BarrettParams().pad_thickness)
            # The pad's outward normal at the tip is the tip frame's z axis.
            gradient = [d.grad_W for d in query.ComputeSignedDistanceToPoint(
                X_WT.translation() + 1e-4 * X_WT.rotation().matrix()[:, 2], 0.02)
                if inspector.GetName(d.id_G) == pad][0]
            np.testing.assert_allclose(gradient, X_WT.rotation().matrix()[:, 2], atol=1e-9)


def test_contact_properties_are_the_documented_ones():
    from pydrake.geometry import Role

    builder, plant, scene_graph, hand = scene()
    inspector = scene_graph.model_inspector()
    found = {}
    for geometry in inspector.GetAllGeometryIds(Role.kProximity):
        name = inspector.GetName(geometry).split("::")[-1]
        properties = inspector.GetProximityProperties(geometry)
        compliant = properties.HasProperty("hydroelastic", "compliance_type")
        modulus = (properties.GetProperty("hydroelastic", "hydroelastic_modulus")
                   if properties.HasProperty("hydroelastic", "hydroelastic_modulus") else None)
        mu = properties.GetProperty("material", "coulomb_friction").dynamic_friction()
        found[name] = (compliant, modulus, mu)
    for k in (1, 2, 3):
        for link in ("inner", "outer"):
            assert found[f"{link}_link_{k}_pad_collision"] == (True, 5e6, 1.0)
            assert found[f"{link}_link_{k}_body_collision"][2] == 0.5
    assert found["palm_plate_collision"] == (True, 1e7, 0.8)


def test_every_joint_limit_follows_the_parameters():
    params = BarrettParams(spread_range=(0.0, 1.0), inner_range=(0.0, 2.6),
                           outer_range=(0.0, 1.2))
    plant, hand, context = welded_hand(params)
    ranges = {"spread": params.spread_range, "inner": params.inner_range,
              "outer": params.outer_range}
    for name in JOINT_SOURCES:
        joint = plant.GetJointByName(name, hand)
        np.testing.assert_allclose([joint.position_lower_limits()[0],
                                    joint.position_upper_limits()[0]],
                                   ranges[name.split("_")[0]], err_msg=name)
    set_hand_positions(plant, context, hand, [0.9, 2.55, 0.0, 0.0])   # custom range
    with pytest.raises(ValueError, match="spread.*outside its range \\[0, 1\\]"):
        set_hand_positions(plant, context, hand, [2.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="outer_2.*outside its range \\[0, 1.2\\]"):
        set_hand_positions(plant, context, hand, [0.0, 0.0, 0.0, 0.0, 0.0, 1.3, 0.0])


def test_pads_take_the_contact_when_the_hand_closes_on_a_box():
    builder, plant, scene_graph, hand = scene(box_size=(0.04, 0.04, 0.04))
    source = builder.AddSystem(ConstantVectorSource(hand_desired_state(
        plant, hand, [0.0, 2.0, 2.0, 2.0])))
    builder.Connect(source.get_output_port(), plant.get_desired_state_input_port(hand))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.5)
    context = plant.GetMyContextFromRoot(simulator.get_context())
    results = plant.get_contact_results_output_port().Eval(context)
    inspector = scene_graph.model_inspector()
    touching = set()
    for i in range(results.num_hydroelastic_contacts()):
        info = results.hydroelastic_contact_info(i)
        names = {inspector.GetName(info.contact_surface().id_M()),
                 inspector.GetName(info.contact_surface().id_N())}
        if "box" in names and np.linalg.norm(info.F_Ac_W().translational()) > 0.1:
            touching |= {n.split("::")[-1] for n in names if n != "box"}
    assert {f"outer_link_{k}_pad_collision" for k in (1, 2, 3)} <= touching
    assert not any("body" in name for name in touching)


def test_the_links_joint_housings_are_visual_only():
    """Each finger link's joint end and each knuckle's pivot is drawn rounded; none of the
    housings collides, so the collision geometry is the boxes the targets check."""
    from pydrake.geometry import Role

    builder, plant, scene_graph, hand = scene()
    inspector = scene_graph.model_inspector()

    def names(role):
        return {inspector.GetName(g).split("::")[-1]
                for g in inspector.GetAllGeometryIds(role)}

    housings = {f"{link}_link_{k}_joint_visual" for link in ("inner", "outer")
                for k in (1, 2, 3)} | {"knuckle_1_pivot_visual", "knuckle_2_pivot_visual"}
    assert housings <= names(Role.kIllustration)
    assert housings <= names(Role.kPerception)             # the cameras see them too
    collision = names(Role.kProximity)
    assert not {name.replace("_visual", "_collision") for name in housings} & collision
    assert {name.replace("_collision", "_visual") for name in collision} <= \
        names(Role.kIllustration)                          # every collision shape drawn
