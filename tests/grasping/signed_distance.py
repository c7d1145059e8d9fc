"""An independent oracle for penetration: Drake's signed distances between the hand's SDF
collision geometry and an object's (with the table it stands on), the hand at any pose."""

import numpy as np
from pydrake.geometry import Box, ProximityProperties
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder

from drake_grasp.grasping import support_plane
from drake_grasp.hand import add_barrett_hand, set_hand_positions
from drake_grasp.objects import object_sdf


class HandAndObject:
    """The hand welded at the world's origin, the object a free body posed relative to it,
    and a table slab fixed to the object below its lowest point (one plant, built once)."""

    def __init__(self, obj):
        builder = DiagramBuilder()
        self.plant, self.scene_graph = AddMultibodyPlant(MultibodyPlantConfig(
            time_step=0.001, discrete_contact_approximation="sap"), builder)
        (instance,) = Parser(self.plant).AddModels(str(object_sdf(obj)))
        self.body = self.plant.GetBodyByName(obj.name, instance)
        _, lowest = support_plane(obj)
        self.plant.RegisterCollisionGeometry(self.body, RigidTransform([0, 0, lowest - 0.05]),
                                             Box(2, 2, 0.1), "table", ProximityProperties())
        self.hand = add_barrett_hand(self.plant, self.plant.world_frame())
        self.plant.Finalize()
        self.diagram = builder.Build()
        self.context = self.diagram.CreateDefaultContext()

    def distances(self, T_OH, q, within=0.05):
        """{(hand geometry, "object" or "table"): signed distance (m)} for the hand at
        T_OH (4 x 4, H in O) with joint angles q, for the pairs nearer than ``within``."""
        plant_context = self.plant.GetMyMutableContextFromRoot(self.context)
        self.plant.SetFreeBodyPose(plant_context, self.body, RigidTransform(np.linalg.inv(T_OH)))
        set_hand_positions(self.plant, plant_context, self.hand, q)
        query = self.scene_graph.get_query_output_port().Eval(
            self.scene_graph.GetMyContextFromRoot(self.context))
        inspector = query.inspector()
        out = {}
        for pair in query.ComputeSignedDistancePairwiseClosestPoints(within):
            names = [inspector.GetName(pair.id_A), inspector.GetName(pair.id_B)]
            hand = [n for n in names if n.startswith("barrett_hand::")]
            if len(hand) == 1:                  # the hand against the object or the table
                other = "table" if any(n.endswith("::table") for n in names) else "object"
                key = (hand[0].removeprefix("barrett_hand::"), other)
                assert key not in out, key
                out[key] = pair.distance
        return out
