"""TorqueSwitch in a plant: a finger wrapping a fixed rod, and free fingers coupled."""

import numpy as np
import pytest
from pydrake.geometry import Cylinder, ProximityProperties
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, Multiplexer, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from drake_grasp.hand import BarrettParams, add_barrett_hand, set_hand_positions
from drake_grasp.systems import TorqueSwitch, add_torque_switch

#: A rod across finger 3's path (axis along x, the inner joint's axis), 35 mm out from its
#: knuckle and 30 mm above: the inner link's pad meets it at about 0.23 rad.
ROD_CENTER, ROD_RADIUS = np.array([0.0, 0.085, 0.114]), 0.01
#: The command ramps at 1 rad/s to this angle, then holds (s, rad).
RAMP_END, CLOSED = 1.6, 1.6


def _hand(rod: bool, body_before: bool = False):
    """A welded hand (after a free body when ``body_before``), with the rod if asked."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=0.002, discrete_contact_approximation="sap"), builder)
    if body_before:
        from pydrake.multibody.tree import SpatialInertia

        plant.AddRigidBody("elsewhere", SpatialInertia.SolidBoxWithMass(0.1, 0.01, 0.01, 0.01))
        plant.set_gravity_enabled(plant.world_frame().model_instance(), False)
    hand = add_barrett_hand(plant, plant.world_frame())
    if rod:
        properties = ProximityProperties()
        properties.AddProperty("material", "coulomb_friction", CoulombFriction(0.5, 0.5))
        plant.RegisterCollisionGeometry(
            plant.world_body(), RigidTransform(RollPitchYaw(0, np.pi / 2, 0), ROD_CENTER),
            Cylinder(ROD_RADIUS, 0.04), "rod", properties)
    plant.Finalize()
    return builder, plant, scene_graph, hand


def _rod_distances(plant, scene_graph, hand, context, q):
    """Drake's signed distance (m) from the rod to each of finger 3's links at q (7,)."""
    plant_context = plant.GetMyMutableContextFromRoot(context)
    set_hand_positions(plant, plant_context, hand, q)
    query = scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(context))
    inspector = query.inspector()
    found = {"inner": np.inf, "outer": np.inf}
    for pair in query.ComputeSignedDistancePairwiseClosestPoints(0.1):
        names = {inspector.GetName(pair.id_A), inspector.GetName(pair.id_B)}
        if "rod" in names:
            (other,) = names - {"rod"}
            for link in found:
                if f"{link}_link_3" in other:
                    found[link] = min(found[link], pair.distance)
    return found


def command_switch(builder, switch, knots, angles, rates):
    """Drive ``switch``'s command: the angles (4, k) piecewise linear between the knots (k,),
    the rates (4, k) held from each knot to the next."""
    sources = [builder.AddSystem(TrajectorySource(f(knots, v))) for f, v in
               ((PiecewisePolynomial.FirstOrderHold, angles),
                (PiecewisePolynomial.ZeroOrderHold, rates))]
    command = builder.AddSystem(Multiplexer([4, 4]))
    for k, source in enumerate(sources):
        builder.Connect(source.get_output_port(), command.get_input_port(k))
    builder.Connect(command.get_output_port(), switch.command_input)


def _close(rod: bool, duration: float = 2.0):
    builder, plant, scene_graph, hand = _hand(rod)
    switch = add_torque_switch(builder, plant, hand)
    angles, rates = np.zeros((4, 3)), np.zeros((4, 3))
    angles[1:, 1:] = CLOSED                  # the fingers ramp at 1 rad/s, then hold
    rates[1:, 0] = CLOSED / RAMP_END          # during the ramp; zero in the hold
    command_switch(builder, switch, [0.0, RAMP_END, duration], angles, rates)
    state_log = LogVectorOutput(plant.get_state_output_port(hand), builder, 0.002)
    broken_log = LogVectorOutput(switch.broken_output, builder, 0.002)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    Simulator(diagram, context).AdvanceTo(duration)
    log = state_log.FindLog(context)
    joints = {name: log.data()[plant.GetJointByName(name, hand).position_start()]
              for name in ("inner_1", "inner_3", "outer_1", "outer_3")}
    return (diagram, plant, scene_graph, hand, log.sample_times(), joints,
            broken_log.FindLog(context).data())


def test_a_finger_wraps_a_fixed_rod_its_inner_link_stopped_at_its_contact():
    diagram, plant, scene_graph, hand, times, joints, broken = _close(rod=True)
    scratch = diagram.CreateDefaultContext()

    def inner_gap(theta):
        return _rod_distances(plant, scene_graph, hand, scratch,
                              [0, 0, 0, theta, 0, 0, theta / 3])["inner"]

    low, high = 0.0, 1.0                      # the inner link's contact angle, coupled
    assert inner_gap(low) > 0 > inner_gap(high)
    for _ in range(30):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if inner_gap(middle) > 0 else (low, middle)
    contact = 0.5 * (low + high)
    final_inner, final_outer = joints["inner_3"][-1], joints["outer_3"][-1]
    # Measured: stopped 0.015 rad past the rigid contact angle (the pad's compliance
    # under the breakaway torque), and the outer joint closed to 1.17 rad.
    assert abs(final_inner - contact) < 0.03
    assert broken[2, -1] == 1.0 and broken[:2, -1].tolist() == [0.0, 0.0]
    after = times >= times[np.argmax(broken[2] > 0.5)]
    assert np.ptp(joints["inner_3"][after]) < 0.02           # the inner link stays put
    assert final_outer > contact / 3 + 0.5                   # the outer kept closing ...
    gaps = _rod_distances(plant, scene_graph, hand, scratch,
                          [0, 0, 0, final_inner, 0, 0, final_outer])
    assert gaps["outer"] < 1e-3                               # ... onto the rod
    # The free finger 1 beside it followed the coupling.
    assert abs(joints["outer_1"][-1] - joints["inner_1"][-1] / 3) < 1e-3


def test_a_free_finger_follows_the_one_third_coupling():
    diagram, plant, scene_graph, hand, times, joints, broken = _close(rod=False)
    assert not broken.any()
    coupling = np.abs(joints["outer_1"] - joints["inner_1"] / 3)
    # Measured: the coupling held to 7.4e-4 rad, and the finger 6.0e-4 rad off its
    # command 0.4 s after the ramp.
    assert coupling.max() < 1e-3
    assert abs(joints["inner_1"][-1] - CLOSED) < 1e-3


def test_the_switch_refuses_a_breakaway_torque_it_cannot_reach():
    _, plant, _, hand = _hand(rod=False)
    with pytest.raises(ValueError, match="breakaway_torque = 1.5 N m must be below"):
        TorqueSwitch(plant, hand, BarrettParams(breakaway_torque=1.5))


def test_the_clutch_re_engages_when_the_finger_opens_with_other_bodies_before_the_hand():
    """A free body added before the hand shifts the hand's velocities in the plant's
    state (the switch must read its own inner joints' contact torques); the finger closes
    on the rod, breaks away, then opens below its breakaway and is coupled again."""
    builder, plant, _, hand = _hand(rod=True, body_before=True)
    assert plant.GetJointByName("inner_3", hand).velocity_start() >= 6
    switch = add_torque_switch(builder, plant, hand)
    knots = [0.0, 1.0, 1.5, 2.5, 3.0]          # close to 1 rad, hold, open to 0.1, hold
    angles = np.zeros((4, 5))
    angles[3] = [0.0, 1.0, 1.0, 0.1, 0.1]
    rates = np.zeros((4, 5))
    rates[3] = [1.0, 0.0, -0.9, 0.0, 0.0]
    command_switch(builder, switch, knots, angles, rates)
    broken_log = LogVectorOutput(switch.broken_output, builder, 0.01)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    simulator = Simulator(diagram, context)
    simulator.AdvanceTo(1.5)
    assert switch.broken_output.Eval(switch.GetMyContextFromRoot(context))[2] == 1.0
    simulator.AdvanceTo(3.0)
    plant_context = plant.GetMyContextFromRoot(context)
    inner = plant.GetJointByName("inner_3", hand).get_angle(plant_context)
    outer = plant.GetJointByName("outer_3", hand).get_angle(plant_context)
    log = broken_log.FindLog(context)
    assert log.data()[2, -1] == 0.0 and log.data()[2].max() == 1.0      # broke, re-engaged
    assert abs(inner - 0.1) < 5e-3 and abs(outer - 0.1 / 3) < 5e-3, (inner, outer)
