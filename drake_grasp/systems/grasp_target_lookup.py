"""GraspTargetLookup: the grasp target for the object where it is now, and ε of eq. 59
(sec. 9: "the style of grasping is automatically chosen"); the choice is
:class:`~drake_grasp.policy.TargetChooser`'s."""

from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, Context, LeafSystem, State

from ..grasping import TargetCatalog
from ..policy import LookupConfig, TargetChoice, TargetChooser
from .callbacks import weak


class GraspTargetLookup(LeafSystem):
    """Chooses among a catalogue's grasp targets and reports the hand pose error ε.

    Input ports
    -----------
    X_WO : abstract RigidTransform
        The (estimated) object pose.
    X_WH : abstract RigidTransform
        The hand's (palm frame's) current pose.

    Output ports
    ------------
    style : vector (1)
        The chosen target's style (1, 2 or 3).
    X_WH_target, X_WH_pregrasp : abstract RigidTransform
        The chosen target's hand pose and pre-grasp pose, for the object at X_WO.
    q_target : vector (4)
        Its configuration α_t (eq. 59), once the grasp is latched.
    q_reach : vector (4)
        α_t before the grasp is latched (``GraspTarget.q_reach``): q_target, but for a
        style-2 target its fingers opened clear of the object all the way in (they wrap
        through the TorqueSwitch once latched).
    q_preshape : vector (4)
        Its pre-shape, α_a of eq. 59 (``GraspTarget.q_preshape``: the target's spread, each
        finger opened until its tip stands ``PRESHAPE_CLEARANCE`` off its contact; for
        style 2 the open hand).
    epsilon : vector (1)
        ε of eq. 59 between X_WH and X_WH_target.

    The choice (abstract state, a :class:`~drake_grasp.policy.TargetChoice`) is made at
    initialisation and every ``period`` s by :meth:`TargetChooser.choose`.

    Parameters
    ----------
    catalog : TargetCatalog
        The object's targets and the symmetry they were planned under.
    config : LookupConfig
    period : float
        Seconds between choices (the control period).
    """

    def __init__(self, catalog: TargetCatalog, config: LookupConfig | None = None,
                 period: float = 0.01) -> None:
        super().__init__()
        if not period > 0:
            raise ValueError(f"period must be > 0 s; got {period!r}")
        self.chooser = TargetChooser(catalog, config)
        self.X_WO_input = self.DeclareAbstractInputPort(
            name="X_WO", model_value=AbstractValue.Make(RigidTransform()))
        self.X_WH_input = self.DeclareAbstractInputPort(
            name="X_WH", model_value=AbstractValue.Make(RigidTransform()))
        self._choice = self.DeclareAbstractState(AbstractValue.Make(None))
        self.DeclareInitializationUnrestrictedUpdateEvent(weak(self.UpdateChoice))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_sec=period, offset_sec=0.0,
                                                    update=weak(self.UpdateChoice))
        self.DeclareForcedUnrestrictedUpdateEvent(weak(self.UpdateChoice))
        state = {self.abstract_state_ticket(self._choice)}
        object_pose = {self.input_port_ticket(self.X_WO_input.get_index())}
        hand_pose = {self.input_port_ticket(self.X_WH_input.get_index())}
        self.style_output = self.DeclareVectorOutputPort(
            name="style", size=1, calc=weak(self.CalcStyle), prerequisites_of_calc=state)
        self.X_WH_target_output = self.DeclareAbstractOutputPort(
            name="X_WH_target", alloc=lambda: AbstractValue.Make(RigidTransform()),
            calc=weak(self.CalcTarget), prerequisites_of_calc=state | object_pose)
        self.X_WH_pregrasp_output = self.DeclareAbstractOutputPort(
            name="X_WH_pregrasp", alloc=lambda: AbstractValue.Make(RigidTransform()),
            calc=weak(self.CalcPregrasp), prerequisites_of_calc=state | object_pose)
        self.q_target_output = self.DeclareVectorOutputPort(
            name="q_target", size=4, calc=weak(self.CalcQTarget), prerequisites_of_calc=state)
        self.q_reach_output = self.DeclareVectorOutputPort(
            name="q_reach", size=4, calc=weak(self.CalcQReach), prerequisites_of_calc=state)
        self.q_preshape_output = self.DeclareVectorOutputPort(
            name="q_preshape", size=4, calc=weak(self.CalcQPreshape), prerequisites_of_calc=state)
        self.epsilon_output = self.DeclareVectorOutputPort(
            name="epsilon", size=1, calc=weak(self.CalcEpsilon),
            prerequisites_of_calc=state | object_pose | hand_pose)

    def UpdateChoice(self, context: Context, state: State) -> None:
        T_WO = self.X_WO_input.Eval(context).GetAsMatrix4()
        T_WH = self.X_WH_input.Eval(context).GetAsMatrix4()
        previous = context.get_abstract_state(self._choice).get_value()
        state.get_mutable_abstract_state(self._choice).set_value(
            self.chooser.choose(T_WO, T_WH, previous))

    def choice(self, context: Context) -> TargetChoice:
        """The current choice (its ``index`` in the catalogue's targets)."""
        choice = context.get_abstract_state(self._choice).get_value()
        if choice is None:
            raise RuntimeError(
                "GraspTargetLookup has not chosen a target yet: its initialization event "
                "runs when a Simulator initializes (or call ExecuteForcedEvents(context))")
        return choice

    def CalcStyle(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, float(self.chooser.styles[self.choice(context).index]))

    def CalcTarget(self, context: Context, output: AbstractValue) -> None:
        T_WO = self.X_WO_input.Eval(context).GetAsMatrix4()
        output.set_value(RigidTransform(self.chooser.target(self.choice(context), T_WO)))

    def CalcPregrasp(self, context: Context, output: AbstractValue) -> None:
        T_WO = self.X_WO_input.Eval(context).GetAsMatrix4()
        output.set_value(RigidTransform(self.chooser.pregrasp(self.choice(context), T_WO)))

    def CalcQTarget(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self.chooser.q_target[self.choice(context).index])

    def CalcQReach(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self.chooser.q_reach[self.choice(context).index])

    def CalcQPreshape(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self.chooser.q_preshape[self.choice(context).index])

    def CalcEpsilon(self, context: Context, output: BasicVector) -> None:
        T_WO = self.X_WO_input.Eval(context).GetAsMatrix4()
        T_WH = self.X_WH_input.Eval(context).GetAsMatrix4()
        target = self.chooser.target(self.choice(context), T_WO)
        output.SetAtIndex(0, float(self.chooser.epsilon(target, T_WH)))
