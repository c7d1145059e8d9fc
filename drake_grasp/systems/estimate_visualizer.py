"""EstimateVisualizer: the estimated object pose drawn in Meshcat as a translucent copy
of the object, beside the true one that MeshcatVisualizer draws."""

from pydrake.common.value import AbstractValue
from pydrake.geometry import Mesh, Rgba
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

from ..objects import object_sdf

#: Meshcat path of the estimate's copy.
ESTIMATE_PATH = "/drake_grasp/estimate"


class EstimateVisualizer(LeafSystem):
    """Moves a translucent copy of the object to the estimated pose.

    Input ports
    -----------
    X_WO : abstract RigidTransform
        The estimate (CgaPoseEstimator's ``X_WO``).
    found : vector (1)
        The copy is hidden while this is 0.

    It publishes every ``period`` s; while Meshcat records (MeshcatVisualizer's
    StartRecording), the poses go into the recording too.

    Parameters
    ----------
    meshcat : Meshcat
    obj : ParametricSurface
    period : float
        Seconds between publishes.
    color : Rgba
        Colour of the copy (translucent blue by default).
    """

    def __init__(self, meshcat, obj, period=1.0 / 30.0, color=Rgba(0.2, 0.55, 1.0, 0.45)):
        super().__init__()
        if not period > 0:
            raise ValueError(f"period must be > 0 s; got {period!r}")
        self._meshcat = meshcat
        visual = object_sdf(obj).parent / "visual.obj"
        meshcat.SetObject(ESTIMATE_PATH, Mesh(str(visual)), color)
        meshcat.SetProperty(ESTIMATE_PATH, "visible", False)
        self.DeclareAbstractInputPort("X_WO", AbstractValue.Make(RigidTransform()))
        self.DeclareVectorInputPort("found", 1)
        self.DeclarePeriodicPublishEvent(period, 0.0, self._publish)

    def _publish(self, context):
        found = self.get_input_port(1).Eval(context)[0] > 0.5
        time = context.get_time()
        self._meshcat.SetProperty(ESTIMATE_PATH, "visible", bool(found), time)
        if found:
            self._meshcat.SetTransform(ESTIMATE_PATH, self.get_input_port(0).Eval(context), time)
