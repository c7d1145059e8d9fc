"""The wrist: six PD-actuated joints from the world to the palm (x, y, z, then yaw, pitch,
roll), standing in for the arm the paper's hand was mounted on; and the joint positions
that put the palm at a pose."""

from dataclasses import dataclass

import numpy as np
from pydrake.math import RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (Frame, ModelInstanceIndex, PdControllerGains,
                                    PrismaticJoint, RevoluteJoint, SpatialInertia, UnitInertia)

from .fields import ConfigError, number, numbers

#: The wrist's joints, in order, with their kind and axis.
JOINTS = (("x", PrismaticJoint, (1, 0, 0)), ("y", PrismaticJoint, (0, 1, 0)),
          ("z", PrismaticJoint, (0, 0, 1)), ("yaw", RevoluteJoint, (0, 0, 1)),
          ("pitch", RevoluteJoint, (0, 1, 0)), ("roll", RevoluteJoint, (1, 0, 0)))


@dataclass
class WristConfig:
    """The wrist's start and its PD gains. Gravity is off for the wrist and the hand (an
    arm's controller would compensate their weight); the object has gravity."""

    #: The palm's start position (m, world frame) ...
    start_position: list[float] = numbers([0.0, 0.15, 0.45], size=3, low=-2.0, high=2.0,
                                          unit="m")
    #: ... and its roll, pitch and yaw (rad): palm down by default.
    start_rpy: list[float] = numbers([float(np.pi), 0.0, 0.0], size=3, low=-2 * np.pi,
                                     high=2 * np.pi, unit="rad")
    #: PD gains of the prismatic joints: N/m and N s/m.
    prismatic_gains: list[float] = numbers([4000.0, 200.0], size=2, low=0.0, low_open=True)
    #: PD gains of the revolute joints: N m/rad and N m s/rad.
    revolute_gains: list[float] = numbers([60.0, 3.0], size=2, low=0.0, low_open=True)
    #: Mass (kg) of each of the wrist's six bodies (solid spheres of 2 cm radius).
    link_mass: float = number(0.05, low=0.0, low_open=True, unit="kg")

    def check_more(self, path: str) -> None:
        if not self.start_position[2] > 0.0:
            raise ConfigError(f"{path}.start_position[2] must be above the table's top "
                              f"(z > 0 m); got {self.start_position[2]!r}")


def add_wrist(plant: MultibodyPlant,
              config: WristConfig) -> tuple[ModelInstanceIndex, Frame]:
    """Six PD-actuated joints from the world to a body the palm is welded to (model
    instance "wrist"). Returns (the instance, the last body's frame)."""
    instance = plant.AddModelInstance("wrist")
    inertia = SpatialInertia(config.link_mass, np.zeros(3), UnitInertia.SolidSphere(0.02))
    parent = plant.world_frame()
    for name, kind, axis in JOINTS:
        body = plant.AddRigidBody(f"wrist_{name}", instance, inertia)
        joint = plant.AddJoint(kind(f"wrist_{name}", parent, body.body_frame(), list(axis)))
        actuator = plant.AddJointActuator(f"wrist_{name}", joint)
        gains = config.prismatic_gains if kind is PrismaticJoint else config.revolute_gains
        actuator.set_controller_gains(PdControllerGains(p=gains[0], d=gains[1]))
        parent = body.body_frame()
    return instance, parent


def wrist_positions(T_WH: np.ndarray, previous: np.ndarray | None = None) -> np.ndarray:
    """The wrist joints (x, y, z, yaw, pitch, roll), (6,), that put the palm at T_WH
    (4x4): the palm is welded to the last wrist body, whose rotation is Rz(yaw) Ry(pitch)
    Rx(roll). Of the two angle triples of a rotation, (y, p, r) and
    (y + π, π − p, r + π), each unwrapped to within π of ``previous``, the one nearer
    ``previous`` is taken (no 2π jumps, no flips between the two). Near pitch ±π/2
    (gimbal lock) yaw and roll still trade large amounts; the grasps here stay away
    from it."""
    rpy = RollPitchYaw(RotationMatrix(T_WH[:3, :3]))
    first = np.array([rpy.yaw_angle(), rpy.pitch_angle(), rpy.roll_angle()])
    if previous is None:
        return np.r_[T_WH[:3, 3], first]
    second = np.array([first[0] + np.pi, np.pi - first[1], first[2] + np.pi])
    candidates = [previous[3:] + (angles - previous[3:] + np.pi) % (2 * np.pi) - np.pi
                  for angles in (first, second)]
    best = min(candidates, key=lambda angles: np.abs(angles - previous[3:]).max())
    return np.r_[T_WH[:3, 3], best]


__all__ = ["WristConfig", "add_wrist", "wrist_positions", "JOINTS"]
