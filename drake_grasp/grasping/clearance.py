"""Drake's signed distances between the hand's collision geometry (its SDF) and an
object's with the table it stands on, the hand at any pose: the check of targets that is
independent of the target solve's own sampled ``penetration`` (tests and benchmarks use
it). pydrake is imported when a :class:`HandAndObject` is made, not with this module."""

from typing import Any

import numpy as np

from ..objects import ParametricSurface, object_sdf
from .planner import support_plane


class HandAndObject:
    """The hand welded at the world's origin, the object a free body posed relative to it,
    and a table slab fixed to the object below its lowest point (one plant, built once).

    Examples
    --------
    >>> from drake_grasp.grasping import build_target_catalog
    >>> from drake_grasp.objects import make_object
    >>> box = make_object("box")
    >>> target = build_target_catalog(box).targets[0]
    >>> nearest = min(HandAndObject(box).distances(target.T_OH, target.q).values())
    >>> bool(abs(nearest) < 1e-4)          # the rounded tips touch
    True
    """

    def __init__(self, obj: ParametricSurface) -> None:
        from pydrake.geometry import Box, ProximityProperties
        from pydrake.math import RigidTransform
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
        from pydrake.systems.framework import DiagramBuilder

        from ..hand import add_barrett_hand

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

    def distances(self, T_OH: np.ndarray, q: np.ndarray,
                  within: float = 0.05) -> dict[tuple[str, str], float]:
        """{(hand geometry, "object" or "table"): signed distance (m)} for the hand at
        T_OH (4 x 4, H in O) with joint angles q, for the pairs nearer than ``within`` (the
        nearest of an object's collision pieces)."""
        from pydrake.math import RigidTransform

        from ..hand import set_hand_positions

        plant_context = self.plant.GetMyMutableContextFromRoot(self.context)
        self.plant.SetFreeBodyPose(plant_context, self.body, RigidTransform(np.linalg.inv(T_OH)))
        set_hand_positions(self.plant, plant_context, self.hand, q)
        query = self.scene_graph.get_query_output_port().Eval(
            self.scene_graph.GetMyContextFromRoot(self.context))
        inspector = query.inspector()
        out: dict[tuple[str, str], float] = {}
        for pair in query.ComputeSignedDistancePairwiseClosestPoints(within):
            names = [inspector.GetName(pair.id_A), inspector.GetName(pair.id_B)]
            hand = [n for n in names if n.startswith("barrett_hand::")]
            if len(hand) == 1:                  # the hand against the object or the table
                other = "table" if any(n.endswith("::table") for n in names) else "object"
                key = (hand[0].removeprefix("barrett_hand::"), other)
                out[key] = min(pair.distance, out.get(key, np.inf))   # of the object's pieces
        return out


def deepest(scene: HandAndObject, T_OH: np.ndarray, q: np.ndarray) -> tuple[float, Any]:
    """The most negative signed distance (m) between the hand and the object or its table
    (0 if nothing is within 5 cm), and its (hand geometry, "object" or "table")."""
    distances = scene.distances(T_OH, q)
    if not distances:
        return 0.0, None
    pair = min(distances, key=distances.__getitem__)
    return min(distances[pair], 0.0), pair


__all__ = ["HandAndObject", "deepest"]
