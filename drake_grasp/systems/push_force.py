"""PushForce: the scenario's pushes on the object (:class:`~drake_grasp.config.Push`),
each a constant force at its centre of mass over its time."""

from collections.abc import Sequence

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.multibody.tree import Body
from pydrake.systems.framework import Context, LeafSystem

from .callbacks import weak


def at_centre_of_mass(body: Body, force: np.ndarray) -> ExternallyAppliedSpatialForce:
    """``force`` (N, world, (3,)) on ``body`` at its default centre of mass, no torque."""
    applied = ExternallyAppliedSpatialForce()
    applied.body_index = body.index()
    applied.p_BoBq_B = np.asarray(body.default_com(), dtype=float)
    applied.F_Bq_W = SpatialForce(np.zeros(3), np.asarray(force, dtype=float))
    return applied


class PushForce(LeafSystem):
    """Output port ``force`` (abstract list of ExternallyAppliedSpatialForce), for the
    plant's applied spatial force input: the sum of the pushes under way at the time
    (world frame, at the body's centre of mass); none between them.

    Parameters
    ----------
    pushes : sequence of (time, duration, force)
        Each push's start (s), its length (s) and its force (N, world).
    body : Body
        The object's body.
    """

    def __init__(self, pushes: Sequence[tuple[float, float, Sequence[float]]],
                 body: Body) -> None:
        super().__init__()
        self.pushes = [(float(t), float(d), np.asarray(f, dtype=float)) for t, d, f in pushes]
        self._body = body
        self.force_output = self.DeclareAbstractOutputPort(
            name="force", alloc=lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            calc=weak(self.CalcForce), prerequisites_of_calc={self.time_ticket()})

    def force_at(self, time: float) -> np.ndarray:
        """The total push (N, world, (3,)) at ``time`` s."""
        total = np.zeros(3)
        for start, duration, force in self.pushes:
            if start <= time < start + duration:
                total += force
        return total

    def CalcForce(self, context: Context, output: AbstractValue) -> None:
        force = self.force_at(context.get_time())
        output.set_value([at_centre_of_mass(self._body, force)] if np.any(force) else [])
