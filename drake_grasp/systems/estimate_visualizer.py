"""EstimateVisualizer: the estimated object pose drawn in Meshcat as a translucent copy
of the object, beside the true one that MeshcatVisualizer draws."""

from pydrake.common.value import AbstractValue
from pydrake.geometry import Mesh, Meshcat, Rgba
from pydrake.math import RigidTransform
from pydrake.systems.framework import Context, LeafSystem

from ..objects import ParametricSurface, object_sdf
from .callbacks import weak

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

    def __init__(self, meshcat: Meshcat, obj: ParametricSurface, period: float = 1.0 / 30.0,
                 color: Rgba = Rgba(0.2, 0.55, 1.0, 0.45)) -> None:
        super().__init__()
        if not period > 0:
            raise ValueError(f"period must be > 0 s; got {period!r}")
        self._meshcat = meshcat
        visual = object_sdf(obj).parent / "visual.obj"
        meshcat.SetObject(ESTIMATE_PATH, Mesh(str(visual)), color)
        meshcat.SetProperty(ESTIMATE_PATH, "visible", False)
        self.X_WO_input = self.DeclareAbstractInputPort(
            name="X_WO", model_value=AbstractValue.Make(RigidTransform()))
        self.found_input = self.DeclareVectorInputPort(name="found", size=1)
        self.DeclarePeriodicPublishEvent(period_sec=period, offset_sec=0.0,
                                         publish=weak(self.Publish))

    def Publish(self, context: Context) -> None:
        found = self.found_input.Eval(context)[0] > 0.5
        time = context.get_time()
        self._meshcat.SetProperty(ESTIMATE_PATH, "visible", bool(found), time)
        if found:
            self._meshcat.SetTransform(ESTIMATE_PATH, self.X_WO_input.Eval(context), time)
