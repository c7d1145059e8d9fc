"""HoldTestForce: the hold test's force on the object during the sequencer's ``test``
phase (:mod:`drake_grasp.hold_test`)."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.multibody.tree import Body
from pydrake.systems.framework import Context, DiscreteValues, LeafSystem

from ..fields import check
from ..hold_test import HoldTestConfig, force_at
from ..policy import Phase
from .callbacks import weak
from .push_force import at_centre_of_mass


class HoldTestForce(LeafSystem):
    """Pushes the object through the hold test's six directions once the test begins.

    Input port ``phase`` (vector 1): GraspSequencer's. Output port ``force`` (abstract
    list of ExternallyAppliedSpatialForce), for the plant's applied spatial force input:
    ``config.force`` × the body's mass × g at its centre of mass, along the direction of
    the moment (world frame); none outside the test.

    The state is the time the ``test`` phase was first seen (NaN before), checked every
    ``period`` s.

    Parameters
    ----------
    config : HoldTestConfig
    body : Body
        The object's body: its default mass and centre of mass are the plant's (the
        scenario's, centre-of-mass offset included).
    period : float
        The control period (s), the sequencer's.
    """

    def __init__(self, config: HoldTestConfig, body: Body, period: float) -> None:
        super().__init__()
        if not period > 0:
            raise ValueError(f"period must be > 0 s; got {period!r}")
        self.config = check(config, "hold_test")
        self._body = body
        self._mass = float(body.default_mass())
        self.phase_input = self.DeclareVectorInputPort(name="phase", size=1)
        self._start = self.DeclareDiscreteState([np.nan])
        self.DeclarePeriodicDiscreteUpdateEvent(period_sec=period, offset_sec=0.0,
                                                update=weak(self.Update))
        self.force_output = self.DeclareAbstractOutputPort(
            name="force", alloc=lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            calc=weak(self.CalcForce), prerequisites_of_calc={self.time_ticket(),
                                                              self.xd_ticket()})

    def Update(self, context: Context, state: DiscreteValues) -> None:
        start = context.get_discrete_state(self._start).value()[0]
        if np.isnan(start) and round(self.phase_input.Eval(context)[0]) == Phase.TEST:
            state.get_mutable_vector(self._start).SetAtIndex(0, context.get_time())

    def elapsed(self, context: Context) -> float:
        """Seconds since the test began (NaN before)."""
        return context.get_time() - context.get_discrete_state(self._start).value()[0]

    def CalcForce(self, context: Context, output: AbstractValue) -> None:
        elapsed = self.elapsed(context)
        f = np.zeros(3) if np.isnan(elapsed) else force_at(self.config, elapsed, self._mass)
        output.set_value([at_centre_of_mass(self._body, f)] if np.any(f) else [])
