"""BodyPose: the pose of one body of a MultibodyPlant, as a RigidTransform port."""

from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.tree import Body
from pydrake.systems.framework import Context, LeafSystem

from .callbacks import weak


class BodyPose(LeafSystem):
    """The pose of one body of a plant, from its body-poses port.

    Input port ``body_poses`` (abstract list of RigidTransform); output port ``name``
    (abstract RigidTransform)."""

    def __init__(self, body: Body, name: str) -> None:
        super().__init__()
        self._index = int(body.index())
        self.body_poses_input = self.DeclareAbstractInputPort(
            name="body_poses", model_value=AbstractValue.Make([RigidTransform()]))
        self.pose_output = self.DeclareAbstractOutputPort(
            name=name, alloc=lambda: AbstractValue.Make(RigidTransform()),
            calc=weak(self.CalcPose))

    def CalcPose(self, context: Context, output: AbstractValue) -> None:
        output.set_value(self.body_poses_input.Eval(context)[self._index])
