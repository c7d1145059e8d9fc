"""Targets against an independent oracle: Drake's signed distances between the hand's
SDF geometry and the object's, with the hand posed at each target."""

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder

from drake_grasp.grasping import build_target_catalog, support_plane
from drake_grasp.hand import add_barrett_hand, set_hand_positions
from drake_grasp.objects import GRASPABLE, make_object, object_sdf


def closest_hand_geometry(obj, target):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=0.001, discrete_contact_approximation="sap"), builder)
    (instance,) = Parser(plant).AddModels(str(object_sdf(obj)))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(obj.name, instance))
    # The table the object stands on: a slab below its lowest point.
    from pydrake.geometry import Box, ProximityProperties
    from pydrake.math import RigidTransform

    _, lowest = support_plane(obj)
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform([0, 0, lowest - 0.05]),
                                    Box(2, 2, 0.1), "table", ProximityProperties())
    hand = add_barrett_hand(plant, plant.world_frame(), target.X_OH)
    plant.Finalize()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    set_hand_positions(plant, plant.GetMyMutableContextFromRoot(context), hand, target.q)
    query = scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(context))
    inspector = query.inspector()
    closest = (np.inf, None)
    for pair in query.ComputeSignedDistancePairwiseClosestPoints(0.05):
        names = {inspector.GetName(pair.id_A), inspector.GetName(pair.id_B)}
        hand_names = [n for n in names if n.startswith("barrett_hand::")]
        # The hand against the object or the table (not against itself).
        if len(hand_names) == 1 and pair.distance < closest[0]:
            closest = (pair.distance, hand_names[0])
    return closest


@pytest.mark.parametrize("kind", GRASPABLE)
def test_targets_touch_with_the_tips_and_nothing_else(kind):
    obj = make_object(kind)
    catalog = build_target_catalog(obj)
    assert catalog.targets
    for target in catalog.targets:
        distance, name = closest_hand_geometry(obj, target)
        assert distance > -1e-3, (kind, target.grasp.style, distance, name)
        assert name.endswith("_tip_collision"), name            # the rounded tips touch
