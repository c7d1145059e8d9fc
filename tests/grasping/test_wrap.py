"""Style 2's targets: the palm on the object, the fingers wrapped on it as the
TorqueSwitch closes them (drake_grasp.grasping.wrap), checked against Drake's signed
distances between the hand's SDF and the object's."""

import numpy as np
import pytest

from drake_grasp.grasping import build_target_catalog
from drake_grasp.grasping.clearance import HandAndObject
from drake_grasp.grasping.target import PENETRATION_LIMIT
from drake_grasp.hand import BarrettParams
from drake_grasp.hand.params import OUTER_RATIO
from drake_grasp.objects import make_object

WRAPPED = ("cylinder", "bottle", "box")


@pytest.fixture(scope="module")
def catalogs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("targets")
    return {kind: build_target_catalog(make_object(kind), styles=(2,), cache_dir=folder)
            for kind in WRAPPED}


@pytest.mark.parametrize("kind", WRAPPED)
def test_style_2_targets_wrap_the_fingers_with_the_palm_on_the_object(catalogs, kind):
    targets = catalogs[kind].targets
    assert targets, catalogs[kind].reasons
    scene = HandAndObject(make_object(kind))
    params = BarrettParams()
    for target in targets:
        assert target.feasible and target.style == 2
        wrap = target.wrap
        np.testing.assert_allclose(target.T_OH[:3, 2], -target.grasp.palm.normal, atol=1e-9)
        # The plant's stopping joints are tested below; here, a clutch is broken exactly
        # where the outer joint is not at a third of the inner.
        coupled = np.isclose(target.joints[4:], OUTER_RATIO * target.joints[1:4])
        assert np.all(coupled != wrap.broken)
        assert np.all(target.joints[4:] <= params.outer_range[1])
        # By Drake's signed distances: the palm or its knuckles touch, each finger's
        # last link touches, a broken finger's inner link too, nothing is deeper than
        # PENETRATION_LIMIT and the table is clear.
        distances = scene.distances(target.T_OH, target.joints)
        on_object = {name: d for (name, other), d in distances.items() if other == "object"}
        table = [d for (_, other), d in distances.items() if other == "table"]
        assert min(on_object.values()) >= -PENETRATION_LIMIT
        assert min(table, default=1.0) > 0.0
        # Touching is within TOUCHING = 1 mm by the sampled distance, whose tangent planes
        # read short near a box's edges: Drake measured up to 1.96 mm there.
        assert min(d for name, d in on_object.items()
                   if name.startswith(("palm", "knuckle"))) < 2.5e-3
        for k in (1, 2, 3):
            last = [d for name, d in on_object.items()
                    if name.startswith(f"outer_link_{k}_")]
            assert min(last) < 2.5e-3, (kind, k, last)
            if wrap.broken[k - 1]:
                inner = [d for name, d in on_object.items()
                         if name.startswith(f"inner_link_{k}_")]
                assert min(inner) < 2.5e-3, (kind, k, inner)
        # The quality counts every contact: the palm's, the links' and the tips'.
        assert len(wrap.contacts) > 3 and target.grasp.quality.force_closure
        assert {"inner link"} <= set(wrap.parts) or not wrap.broken.any()


def test_the_box_s_style_2_fingers_break_away_and_wrap(catalogs):
    """Measured: on the box, F1's and F2's inner links meet its side and their clutches
    break away; their outer joints close on past a third of the inner (0.66 rad against
    0.53)."""
    wrap = catalogs["box"].targets[0].wrap
    assert wrap.broken.tolist() == [True, True, False]
    assert np.all(wrap.joints[4:6] > OUTER_RATIO * wrap.joints[1:3] + 0.1)


@pytest.mark.parametrize("kind", WRAPPED)
def test_the_fingers_stay_clear_all_the_way_in(catalogs, kind):
    """Until the latch the fingers blend the open hand (α_a) and ``q_reach`` (α_t) by eq.
    59's ε of a palm h from the target on its way in; ``q_reach`` keeps every finger 2 cm
    (less the sampling of the hand's surface) off the object at every h, or stands fully
    open, and no blend touches it, by Drake's signed distances."""
    from drake_grasp.cga import to_matrix, translator
    from drake_grasp.policy import LookupConfig

    scene = HandAndObject(make_object(kind))
    lowest = BarrettParams().inner_range[0]
    for target in catalogs[kind].targets:
        np.testing.assert_allclose(target.q_preshape[1:], lowest)           # the open hand
        back = to_matrix(target.M_OH_pregrasp)[:3, 3] - target.T_OH[:3, 3]
        back /= np.linalg.norm(back)
        for h in np.linspace(0.0, 0.08, 9):
            T_OH = to_matrix(translator(h * back) * target.M_OH)
            weight = np.exp(-(h / LookupConfig().position_scale) ** 2)
            blend = weight * target.q_reach + (1 - weight) * target.q_preshape
            for q, least in ((target.q_reach, 0.015), (blend, 0.0)):
                distances = scene.distances(T_OH, q)
                for k in (1, 2, 3):
                    finger = min((d for (name, other), d in distances.items()
                                  if other == "object" and name.startswith(
                                      (f"inner_link_{k}_", f"outer_link_{k}_"))), default=1.0)
                    # A fully open finger may stand nearer (the box's F1: 5.9 mm), clear.
                    bound = 0.0 if q[k] == lowest else least
                    assert finger > bound, (kind, k, h, q, finger)


def _closed_in_the_plant(obj, target, duration=2.5):
    """The hand welded at the target's pose on the object (welded too), its fingers driven
    through the plant's TorqueSwitch from the open hand to the target's command at
    1 rad/s: the joints (7,) where they stop, and which clutches broke away."""
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder

    from drake_grasp.hand import add_barrett_hand, get_hand_positions
    from drake_grasp.objects import object_sdf
    from drake_grasp.systems import add_torque_switch

    from ..systems.test_torque_switch import command_switch

    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=0.002, discrete_contact_approximation="sap"), builder)
    (instance,) = Parser(plant).AddModels(str(object_sdf(obj)))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(obj.name, instance))
    hand = add_barrett_hand(plant, plant.world_frame(), target.X_OH)
    plant.Finalize()
    switch = add_torque_switch(builder, plant, hand)
    ramp = float(np.max(target.q[1:] - target.q_preshape[1:]))      # s, at 1 rad/s
    knots = [0.0, ramp, duration]
    angles = np.stack([target.q_preshape, target.q, target.q], axis=1)
    rates = np.zeros((4, 3))
    rates[:, 0] = (target.q - target.q_preshape) / ramp
    command_switch(builder, switch, knots, angles, rates)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    Simulator(diagram, context).AdvanceTo(duration)
    plant_context = plant.GetMyContextFromRoot(context)
    return (get_hand_positions(plant, plant_context, hand, size=7),
            switch.broken_output.Eval(switch.GetMyContextFromRoot(context)))


@pytest.mark.parametrize("kind", WRAPPED)
def test_the_plants_fingers_stop_where_the_wrap_says(catalogs, kind):
    """The oracle of the wrap's joints: the plant's TorqueSwitch closing the fingers on
    the object, the hand at the target. Measured: the cylinder's and the bottle's fingers
    stop where the wrap's do (they reach their commands as their outer links touch);
    the box's broken fingers 0.013 rad further on their inner joints (the plant's clutch
    slips once the load reaches the breakaway torque) and 0.025 rad short on the outer;
    the clutches that the wrap breaks break in the plant too."""
    obj = make_object(kind)
    target = catalogs[kind].targets[0]
    joints, broken = _closed_in_the_plant(obj, target)
    assert np.abs(joints[1:4] - target.joints[1:4]).max() < 0.018
    assert np.abs(joints[4:] - target.joints[4:]).max() < 0.035
    assert np.all(broken[target.wrap.broken] > 0.5)
