"""ObjectContacts: every contact of the object before the grasp latched, with anything
but the table it stands on and the hand's fingertips, read off the plant's contact
results every control period."""

from typing import Any

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import SceneGraphInspector
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.multibody.tree import Body
from pydrake.systems.framework import Context, LeafSystem, State

from ..policy import Phase
from .callbacks import weak

#: The fingertips' collision geometry: the rounded tip of each outer link.
FINGERTIP = "tip_collision"


class ObjectContacts(LeafSystem):
    """Records the object's contacts before the latch.

    Input ports
    -----------
    contact_results : abstract ContactResults
        The plant's.
    phase : vector (1)
        GraspSequencer's; recording stops at ``close`` (the latch).

    The state is {geometry name: (body name, first time (s), peak force (N), phase at
    the first touch)}, updated every ``period`` s; :meth:`contacts` lists it. Contacts
    with the table, and those of a fingertip (its rounded tip, geometry
    :data:`FINGERTIP`), are not recorded: the object stands on the one and is meant to
    be touched by the other.

    Parameters
    ----------
    plant : MultibodyPlant
    inspector : SceneGraphInspector
    body : Body
        The object's body.
    table : Body
        The table's body.
    period : float
        The control period (s).
    """

    def __init__(self, plant: MultibodyPlant, inspector: SceneGraphInspector, body: Body,
                 table: Body, period: float) -> None:
        super().__init__()
        self._plant, self._inspector = plant, inspector
        self._object, self._table = body.index(), table.index()
        self.contact_results_input = self.DeclareAbstractInputPort(
            name="contact_results", model_value=AbstractValue.Make(ContactResults()))
        self.phase_input = self.DeclareVectorInputPort(name="phase", size=1)
        self._state = self.DeclareAbstractState(AbstractValue.Make({}))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_sec=period, offset_sec=period,
                                                    update=weak(self.Update))

    def _touches(self, results: ContactResults) -> list[tuple[str, str, float]]:
        """(geometry, body, force) of each contact of the object with anything but the
        table and a fingertip."""
        plant, inspector = self._plant, self._inspector
        found = []
        pairs = [(info.contact_surface().id_M(), info.contact_surface().id_N(),
                  float(np.linalg.norm(info.F_Ac_W().translational())))
                 for info in (results.hydroelastic_contact_info(i)
                              for i in range(results.num_hydroelastic_contacts()))]
        pairs += [(info.point_pair().id_A, info.point_pair().id_B,
                   float(np.linalg.norm(info.contact_force())))
                  for info in (results.point_pair_contact_info(i)
                               for i in range(results.num_point_pair_contacts()))]
        for a, b, force in pairs:
            bodies = [plant.GetBodyFromFrameId(inspector.GetFrameId(g)) for g in (a, b)]
            indices = [body.index() for body in bodies]
            if self._object not in indices or self._table in indices:
                continue
            other = 1 if indices[0] == self._object else 0
            name = inspector.GetName((a, b)[other])
            if not name.endswith(FINGERTIP):
                found.append((name, bodies[other].name(), force))
        return found

    def Update(self, context: Context, state: State) -> None:
        phase = Phase(int(round(self.phase_input.Eval(context)[0])))
        if phase >= Phase.CLOSE:
            return
        touches = self._touches(self.contact_results_input.Eval(context))
        if not touches:
            return
        record = dict(context.get_abstract_state(self._state).get_value())
        for name, body, force in touches:
            body_name, first, peak, at = record.get(name, (body, context.get_time(), 0.0,
                                                           phase.label))
            record[name] = (body_name, first, max(peak, force), at)
        state.get_mutable_abstract_state(self._state).set_value(record)

    def contacts(self, context: Context) -> list[dict[str, Any]]:
        """The contacts recorded, by their first time: geometry, body, first_s, peak_n,
        phase."""
        record = context.get_abstract_state(self._state).get_value()
        rows = [{"geometry": name, "body": body, "first_s": float(first), "peak_n": float(peak),
                 "phase": at} for name, (body, first, peak, at) in record.items()]
        return sorted(rows, key=lambda row: row["first_s"])
