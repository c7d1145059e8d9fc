"""TorqueSwitch: the hand's four motor commands turned into its seven joints' desired
state, with each finger's breakaway clutch (:mod:`drake_grasp.hand.torque_switch`)."""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import (BasicVector, Context, DiagramBuilder, DiscreteValues,
                                       LeafSystem)

from ..hand import BarrettParams
from ..hand.model import ACTUATED_JOINTS, actuator_order, joint_indices
from ..hand.torque_switch import finger_drive, switch_update
from .callbacks import weak

_FINGERS = 3


class TorqueSwitch(LeafSystem):
    """The BH8's drive: one motor per finger through its TorqueSwitch, and the spread.

    Input ports
    -----------
    command : vector (8)
        (spread, c_1, c_2, c_3) and their rates: each finger's command c_k is its motor
        angle over the 125:1 inner reduction, the inner joint's angle while the clutch
        holds (ExponentialBlendController's ``q_desired``).
    contact_torques : vector
        The generalized contact forces on the hand's joints
        (``plant.get_generalized_contact_forces_output_port(hand)``).

    Output ports
    ------------
    desired_state : vector (14)
        Desired positions, then rates, of the hand's seven actuators in the plant's
        actuator order (``plant.get_desired_state_input_port(hand)``).
    broken : vector (3)
        1 where a finger's clutch has broken away (its inner link held), else 0.

    The clutches are discrete state, updated every plant step: a finger breaks away
    once the contacts on it load its inner joint against closing with
    ``params.breakaway_torque``. The load, not the PD's torque, decides: the PD's torque
    also carries its tracking transients (0.6 N m for a free finger starting at 2 rad/s),
    which would break the clutch of a finger that touches nothing.

    Parameters
    ----------
    plant : MultibodyPlant
        Finalized and discrete, with a hand added by ``add_barrett_hand``.
    hand : ModelInstanceIndex
    params : BarrettParams
        The hand's parameters (its breakaway torque).
    """

    def __init__(self, plant: MultibodyPlant, hand: ModelInstanceIndex,
                 params: BarrettParams = BarrettParams()) -> None:
        super().__init__()
        if not plant.is_finalized() or not plant.time_step() > 0:
            raise ValueError("TorqueSwitch needs a finalized, discrete MultibodyPlant")
        self._order = actuator_order(plant, hand)
        if sorted(self._order) != list(range(len(ACTUATED_JOINTS))):
            raise ValueError(f"TorqueSwitch needs the hand's actuators {ACTUATED_JOINTS}; the "
                             f"model instance has {len(self._order)} of them")
        actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices(hand)]
        effort = min(actuator.effort_limit() for actuator, joint in zip(actuators, self._order)
                     if ACTUATED_JOINTS[joint].startswith("inner"))
        self._breakaway = float(params.breakaway_torque)
        if not self._breakaway < effort:
            raise ValueError(f"BarrettParams.breakaway_torque = {self._breakaway} N m must be "
                             f"below the inner joints' effort limit ({effort:g} N m), or the "
                             f"clutch could never break away")
        _, self._v_index = joint_indices(plant, hand, ACTUATED_JOINTS[1:4])   # inner_1..3
        self._outer_range = params.outer_range
        self.command_input = self.DeclareVectorInputPort(name="command", size=8)
        self.contact_torques_input = self.DeclareVectorInputPort(
            name="contact_torques", size=plant.num_velocities(hand))
        # State: per finger, broken (1.0 or 0.0), then the command at its breakaway.
        self._state = self.DeclareDiscreteState(2 * _FINGERS)
        self.DeclarePeriodicDiscreteUpdateEvent(period_sec=plant.time_step(), offset_sec=0.0,
                                                update=weak(self.Update))
        depends = {self.input_port_ticket(self.command_input.get_index()), self.xd_ticket()}
        self.desired_state_output = self.DeclareVectorOutputPort(
            name="desired_state", size=2 * len(ACTUATED_JOINTS), calc=weak(self.CalcDesired),
            prerequisites_of_calc=depends)
        self.broken_output = self.DeclareVectorOutputPort(
            name="broken", size=_FINGERS, calc=weak(self.CalcBroken),
            prerequisites_of_calc={self.xd_ticket()})

    def _drive(self, context: Context) -> tuple[np.ndarray, np.ndarray]:
        """The decoupled configuration (7) and rates (7) the motors drive to."""
        command = self.command_input.Eval(context)
        state = context.get_discrete_state(self._state).get_value()
        drive = finger_drive(command[1:4], command[5:8], state[:_FINGERS] > 0.5,
                             state[_FINGERS:])
        outer = np.clip(drive.outer, *self._outer_range)
        outer_rate = np.where(outer == drive.outer, drive.outer_rate, 0.0)
        return (np.r_[command[0], drive.inner, outer],
                np.r_[command[4], drive.inner_rate, outer_rate])

    def inner_load(self, context: Context) -> np.ndarray:
        """The contacts' torques (3,; N m) on the inner joints, against closing positive."""
        return -self.contact_torques_input.Eval(context)[self._v_index]

    def Update(self, context: Context, state: DiscreteValues) -> None:
        current = context.get_discrete_state(self._state).get_value()
        broken, at_break = switch_update(current[:_FINGERS] > 0.5, current[_FINGERS:],
                                         self.command_input.Eval(context)[1:4],
                                         self.inner_load(context), self._breakaway)
        state.get_mutable_vector(self._state).SetFromVector(
            np.r_[broken.astype(float), at_break])

    def CalcDesired(self, context: Context, output: BasicVector) -> None:
        q, rate = self._drive(context)
        output.SetFromVector(np.r_[q[self._order], rate[self._order]])

    def CalcBroken(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(context.get_discrete_state(self._state).get_value()[:_FINGERS])


def add_torque_switch(builder: DiagramBuilder, plant: MultibodyPlant,
                      hand: ModelInstanceIndex, params: BarrettParams = BarrettParams(),
                      name: str = "torque_switch") -> TorqueSwitch:
    """Add a :class:`TorqueSwitch` between the hand's contact torques and its
    desired-state input port; its ``command_input`` is left for the finger controller.

    Examples
    --------
    >>> from pydrake.systems.framework import DiagramBuilder
    >>> from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
    >>> from drake_grasp.hand import add_barrett_hand
    >>> builder = DiagramBuilder()
    >>> plant, _ = AddMultibodyPlant(MultibodyPlantConfig(
    ...     time_step=0.002, discrete_contact_approximation="sap"), builder)
    >>> hand = add_barrett_hand(plant, plant.world_frame())
    >>> plant.Finalize()
    >>> switch = add_torque_switch(builder, plant, hand)
    >>> switch.command_input.size()
    8
    """
    switch = builder.AddNamedSystem(name, TorqueSwitch(plant, hand, params))
    builder.Connect(plant.get_generalized_contact_forces_output_port(hand),
                    switch.contact_torques_input)
    builder.Connect(switch.desired_state_output, plant.get_desired_state_input_port(hand))
    return switch


__all__ = ["TorqueSwitch", "add_torque_switch"]
