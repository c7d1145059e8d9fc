"""HorizonVisualizer: the servo's planned horizon drawn in Meshcat beside the hand: where
each fingertip's centre goes over the horizon, a green tube from its next commanded
position to its last planned one, with a bead at the end."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Cylinder, Meshcat, Rgba, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import Context, LeafSystem

from ..hand import BarrettKinematics
from .callbacks import weak

#: Meshcat's path of the drawing.
PATH = "/drake_grasp/horizon"
#: The tubes' and the beads' radii (m): WebGL draws lines one pixel wide.
TUBE, BEAD = 0.0015, 0.003


class HorizonVisualizer(LeafSystem):
    """Draws the planned horizon every ``period`` s (hidden while there is no plan).

    Input ports
    -----------
    horizon : abstract (N, 4, 4) array
        GraspSequencer's planned palm poses.
    hand_configuration : vector (4)
        The hand's joint angles, which place the fingertips on the palm.

    Parameters
    ----------
    meshcat : Meshcat
    period : float
        Seconds between drawings.
    kinematics : BarrettKinematics, optional
    """

    def __init__(self, meshcat: Meshcat, period: float = 0.05,
                 kinematics: BarrettKinematics | None = None) -> None:
        super().__init__()
        self._meshcat = meshcat
        self._kinematics = kinematics or BarrettKinematics()
        green = Rgba(0.1, 0.8, 0.2, 1.0)
        for k in range(3):
            meshcat.SetObject(f"{PATH}/tube_{k}", Cylinder(TUBE, 1.0), green)
            meshcat.SetObject(f"{PATH}/bead_{k}", Sphere(BEAD), green)
        meshcat.SetProperty(PATH, "visible", False)
        self.horizon_input = self.DeclareAbstractInputPort(
            name="horizon", model_value=AbstractValue.Make(np.zeros((0, 4, 4))))
        self.hand_configuration_input = self.DeclareVectorInputPort(
            name="hand_configuration", size=4)
        self.DeclarePeriodicPublishEvent(period_sec=period, offset_sec=0.0,
                                         publish=weak(self.Draw))

    def Draw(self, context: Context) -> None:
        poses = self.horizon_input.Eval(context)
        if len(poses) < 2:
            self._meshcat.SetProperty(PATH, "visible", False)
            return
        tips = self._kinematics.fingertip_positions(self.hand_configuration_input.Eval(context))
        first, last = (tips @ T[:3, :3].T + T[:3, 3] for T in (poses[0], poses[-1]))
        for k in range(3):
            length = float(np.linalg.norm(last[k] - first[k]))
            direction = (last[k] - first[k]) / max(length, 1e-12)
            along = (RotationMatrix.MakeFromOneVector(direction, 2) if length > 1e-9
                     else RotationMatrix())
            self._meshcat.SetTransform(f"{PATH}/tube_{k}",
                                       RigidTransform(along, 0.5 * (first[k] + last[k])))
            self._meshcat.SetProperty(f"{PATH}/tube_{k}", "scale", [1.0, 1.0, max(length, 1e-6)])
            self._meshcat.SetTransform(f"{PATH}/bead_{k}", RigidTransform(last[k]))
        self._meshcat.SetProperty(PATH, "visible", True)
