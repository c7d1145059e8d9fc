"""The Barrett hand in a Drake MultibodyPlant: loading, and reading and writing q.

The only module of :mod:`drake_grasp.hand` that imports pydrake. The model is
``package://drake_grasp/barrett_hand.sdf`` (``models/sdf`` in a source checkout,
``drake_grasp/models/sdf`` in an installed wheel), generated from
:class:`BarrettParams` by :mod:`drake_grasp.hand.sdf`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import DiscreteContactApproximation, MultibodyPlant
from pydrake.multibody.tree import Frame, ModelInstanceIndex
from pydrake.systems.framework import Context

from .params import DECOUPLED_JOINT_NAMES, BarrettParams, check_within, decoupled
from .sdf import ACTUATED_JOINTS, JOINT_SOURCES, barrett_hand_sdf

PACKAGE_NAME = "drake_grasp"
HAND_URL = f"package://{PACKAGE_NAME}/barrett_hand.sdf"
_SAP = (DiscreteContactApproximation.kSap, DiscreteContactApproximation.kLagged,
        DiscreteContactApproximation.kSimilar)


def model_directory() -> Path:
    """The folder holding package.xml and barrett_hand.sdf.

    ``models/sdf`` beside the package in a source checkout, else the copy that the
    wheel installs in ``drake_grasp/models/sdf``.
    """
    package = Path(__file__).resolve().parents[1]
    for candidate in (package.parent / "models" / "sdf", package / "models" / "sdf"):
        if (candidate / "package.xml").is_file():
            return candidate
    raise FileNotFoundError(f"drake_grasp's models were not found beside {package}")


def register_package(parser: Parser) -> None:
    """Make ``package://drake_grasp/...`` URIs resolve for ``parser`` (idempotent)."""
    package_map = parser.package_map()
    if not package_map.Contains(PACKAGE_NAME):
        package_map.AddPackageXml(str(model_directory() / "package.xml"))


def _check_plant(plant: MultibodyPlant) -> None:
    if not isinstance(plant, MultibodyPlant):
        raise TypeError(f"plant must be a MultibodyPlant; got {type(plant).__name__}")
    if plant.is_finalized():
        raise ValueError("add_barrett_hand() needs a plant that is not finalized yet")
    if not plant.time_step() > 0:
        raise ValueError(
            "add_barrett_hand() needs a discrete MultibodyPlant (time_step > 0) with a SAP "
            "contact approximation ('sap', 'lagged' or 'similar'): the hand's coupled "
            "(mimic) spread joints and PD-controlled actuators need SAP; got a continuous "
            "plant")
    approximation = plant.get_discrete_contact_approximation()
    if approximation not in _SAP:
        raise ValueError(
            "add_barrett_hand() needs a SAP contact approximation ('sap', 'lagged' or "
            "'similar') for the hand's coupled spread joints and PD actuators; the plant has "
            f"{approximation}. Set it with plant.set_discrete_contact_approximation() or "
            "MultibodyPlantConfig(discrete_contact_approximation='sap')")


def add_barrett_hand(plant: MultibodyPlant, parent_frame: Frame | None = None,
                     X_PH: RigidTransform | None = None, params: BarrettParams = BarrettParams(),
                     name: str | None = None) -> ModelInstanceIndex:
    """Add the Barrett hand to a MultibodyPlant and return its model instance.

    Parameters
    ----------
    plant : MultibodyPlant
        Discrete, with a SAP contact approximation, not yet finalized.
    parent_frame : Frame, optional
        If given, the palm (frame H) is welded to it at ``X_PH``; otherwise the hand
        floats freely.
    X_PH : RigidTransform, optional
        Pose of the palm in ``parent_frame`` (identity by default).
    params : BarrettParams
        The default parameters load ``models/sdf/barrett_hand.sdf``; others load the
        SDF generated for them.
    name : str, optional
        A scope for the model instance's name ("name::barrett_hand"); needed to add a
        second hand.

    Returns
    -------
    ModelInstanceIndex

    Examples
    --------
    >>> from pydrake.multibody.plant import MultibodyPlant
    >>> plant = MultibodyPlant(time_step=0.001)
    >>> hand = add_barrett_hand(plant, plant.world_frame())
    >>> plant.Finalize()
    >>> plant.num_actuators(hand)
    7
    """
    _check_plant(plant)
    parser = Parser(plant) if name is None else Parser(plant, name)
    register_package(parser)
    if params == BarrettParams():
        (instance,) = parser.AddModelsFromUrl(HAND_URL)
    else:
        (instance,) = parser.AddModelsFromString(barrett_hand_sdf(params), "sdf")
    if parent_frame is not None:
        palm = plant.GetFrameByName("palm", instance)
        plant.WeldFrames(parent_frame, palm, X_PH if X_PH is not None else RigidTransform())
    elif X_PH is not None:
        raise ValueError("X_PH was given without a parent_frame to weld the palm to")
    return instance


def _decoupled(q: np.ndarray) -> np.ndarray:
    """A configuration (4,) or decoupled configuration (7,) as a decoupled one."""
    return q if q.shape[-1] == len(DECOUPLED_JOINT_NAMES) else decoupled(q)


def joint_positions(q: ArrayLike) -> dict[str, np.ndarray]:
    """The positions of the eight hand joints (dict name → (...) array) for a
    configuration q (..., 4), whose outer joints follow their inner ones at 1/3, or a
    decoupled one (..., 7)."""
    q = np.asarray(q, dtype=float)
    if not q.shape or q.shape[-1] not in (4, 7):
        raise ValueError(f"q must have shape (..., 4) or (..., 7) (decoupled); got {q.shape}")
    joints = _decoupled(q)
    return {joint: joints[..., index] for joint, index in JOINT_SOURCES.items()}


def _size(size: int) -> int:
    if size not in (4, 7):
        raise ValueError(f"size must be 4 (a configuration) or 7 (a decoupled one); got "
                         f"{size!r}")
    return size


def configuration_limits(plant: MultibodyPlant, model_instance: ModelInstanceIndex,
                         size: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """The lower and upper limits (size,) of a configuration (size 4) or a decoupled one
    (size 7) for this hand, read from the plant's joints."""
    joints = [plant.GetJointByName(name, model_instance) for name in ACTUATED_JOINTS[:_size(size)]]
    return (np.array([j.position_lower_limits()[0] for j in joints]),
            np.array([j.position_upper_limits()[0] for j in joints]))


def _checked(plant: MultibodyPlant, model_instance: ModelInstanceIndex,
             q: ArrayLike) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.shape not in ((4,), (7,)):
        raise ValueError(f"q must have shape (4,), or (7,) for a decoupled configuration "
                         f"{DECOUPLED_JOINT_NAMES}; got {q.shape}")
    return check_within(q, *configuration_limits(plant, model_instance, len(q)))


def set_hand_positions(plant: MultibodyPlant, context: Context,
                       model_instance: ModelInstanceIndex, q: ArrayLike) -> None:
    """Set every joint of the hand from q = (spread, inner_1, inner_2, inner_3) (rad),
    or from a decoupled q = (spread, inner_1..3, outer_1..3).

    spread_2 = spread_1 = q[0] (mirrored by their axes); for a q of four entries,
    outer_k = inner_k / 3 (the TorqueSwitch holding).

    Raises
    ------
    ValueError
        For a q that is not finite, not of shape (4,) or (7,), or outside this hand's
        joint limits (read from the plant).
    """
    q = _checked(plant, model_instance, q)
    for joint, value in joint_positions(q).items():
        plant.GetJointByName(joint, model_instance).set_angle(context, float(value))


def get_hand_positions(plant: MultibodyPlant, context: Context,
                       model_instance: ModelInstanceIndex, size: int = 4) -> np.ndarray:
    """The configuration q (4,) of the hand, the angles of its spread and inner joints;
    with ``size=7`` the decoupled configuration, with the outer joints' angles too."""
    return np.array([plant.GetJointByName(joint, model_instance).get_angle(context)
                     for joint in ACTUATED_JOINTS[:_size(size)]])


def hand_desired_state(plant: MultibodyPlant, model_instance: ModelInstanceIndex,
                       q: ArrayLike, qdot: ArrayLike | None = None) -> np.ndarray:
    """The vector for ``plant.get_desired_state_input_port(model_instance)``, holding
    the hand at q without a TorqueSwitch (:class:`drake_grasp.systems.TorqueSwitch`
    drives it as the BH8 does).

    Parameters
    ----------
    q : (4,) or (7,) array_like
        Desired configuration (rad); of four entries, the outer joints at a third of
        their inner joints.
    qdot : array_like, optional
        Desired joint rates (rad/s), of the same size as q; zero by default.

    Returns
    -------
    (14,) array
        Desired positions, then rates, of the actuated joints in actuator order.
    """
    q = _checked(plant, model_instance, q)
    qdot = np.zeros(len(q)) if qdot is None else np.asarray(qdot, dtype=float)
    if qdot.shape != q.shape or not np.isfinite(qdot).all():
        raise ValueError(f"qdot must be a finite array of shape {q.shape}, like q; got {qdot}")
    order = actuator_order(plant, model_instance)
    return np.concatenate([_decoupled(q)[order], _decoupled(qdot)[order]])


def joint_indices(plant: MultibodyPlant, model_instance: ModelInstanceIndex,
                  names: tuple[str, ...] | list[str]) -> tuple[np.ndarray, np.ndarray]:
    """Where each named joint's angle and rate stand within the hand's own positions and
    velocities (``plant.GetPositionsFromArray(model_instance, ...)``, and its state port is
    the two in turn): (position indices, velocity indices)."""
    def local(size: int, start: int, of_instance) -> int:
        marker = np.zeros(size)
        marker[start] = 1.0
        return int(np.argmax(of_instance(model_instance, marker)))

    joints = [plant.GetJointByName(name, model_instance) for name in names]
    return (np.array([local(plant.num_positions(), j.position_start(),
                            plant.GetPositionsFromArray) for j in joints]),
            np.array([local(plant.num_velocities(), j.velocity_start(),
                            plant.GetVelocitiesFromArray) for j in joints]))


def actuator_order(plant: MultibodyPlant, model_instance: ModelInstanceIndex) -> list[int]:
    """For each of the hand's actuators in the plant's order, its joint's index in
    ACTUATED_JOINTS (the decoupled configuration)."""
    return [ACTUATED_JOINTS.index(plant.get_joint_actuator(index).joint().name())
            for index in plant.GetJointActuatorIndices(model_instance)]


def hand_frames(plant: MultibodyPlant, model_instance: ModelInstanceIndex
                ) -> tuple[Frame, list[Frame]]:
    """The palm frame H and the three fingertip frames, as (palm, [tip_1, tip_2, tip_3])."""
    palm = plant.GetFrameByName("palm", model_instance)
    tips = [plant.GetFrameByName(f"finger_{k}_tip", model_instance) for k in (1, 2, 3)]
    return palm, tips
