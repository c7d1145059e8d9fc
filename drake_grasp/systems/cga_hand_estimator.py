"""CgaHandEstimator: the hand's pose from the stereo rig's label images, and the
object's pose relative to it, placed on the hand's measured pose (the ``hand_pose:
estimated`` loop); the fit is :class:`~drake_grasp.perception.HandPoseEstimator`'s."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, Context, LeafSystem, State
from pydrake.systems.sensors import ImageLabel16I

from ..perception import EstimatorConfig, PoseEstimate, StereoRigParams
from ..perception.estimation.hand import HandPoseEstimator
from ..perception.estimation.views import SIDES
from .callbacks import timed, weak


class CgaHandEstimator(LeafSystem):
    """Estimates the palm's pose from the hand's pixels in both views.

    Input ports
    -----------
    left_label_image, right_label_image : abstract ImageLabel16I
        The hand's pixels are its bodies' labels; the object's are its occluders.
    X_WH_measured : abstract RigidTransform
        The palm's pose by the wrist's kinematics (exact in simulation).
    joints : vector (7)
        The hand's measured joint angles (spread, inner 1-3, outer 1-3).
    X_WO : abstract RigidTransform
        The object's estimated pose (CgaPoseEstimator's).

    Output ports
    ------------
    X_WH : abstract RigidTransform
        The palm's pose as the cameras see it: the last estimate found, carried along by
        the wrist's motion since (the measured pose before the first).
    found : vector (1)
        1 if the last estimate is trusted.

    X_WO_relative : abstract RigidTransform
        The object's pose relative to the seen hand, placed on the measured hand:
        X_WH_measured X_WH⁻¹ X_WO. A rig calibration error moves the seen hand and the
        seen object alike and drops out of it, so the wrist, servoed in its own
        kinematics, reaches the object where the cameras see it against the hand; ε
        between the measured hand and a target on this pose is ε between the seen hand
        and the seen object.

    The state is (the last estimate, the correction C = X_WH X_WH_measured⁻¹ at the
    last estimate found; the identity before it, when ``X_WO_relative`` is the estimate
    as it is: the rig's calibration trusted), updated at initialisation and then every
    ``frames_per_fit`` camera frames (the frames fall at k/``frame_rate`` s, the object
    estimator's instants, so a fit reads the images that estimator reads); each fit
    starts from C X_WH_measured.

    Parameters
    ----------
    rig : StereoRigParams
        The rig as calibrated.
    config : EstimatorConfig
    frame_rate : float
        The cameras' frame rate (Hz; the scenario's ``rig.rate``).
    frames_per_fit : int
        The camera frames from one fit to the next (the scenario's
        ``frames_per_hand_fit``).
    hand_labels : sequence of int
        The label values of the hand's bodies.
    object_label : int
        The object's label value.
    """

    def __init__(self, rig: StereoRigParams, config: EstimatorConfig, frame_rate: float,
                 frames_per_fit: int, hand_labels: list[int], object_label: int) -> None:
        super().__init__()
        if not frame_rate > 0:
            raise ValueError(f"frame_rate must be > 0 Hz; got {frame_rate!r}")
        if not (isinstance(frames_per_fit, (int, np.integer))
                and not isinstance(frames_per_fit, bool) and frames_per_fit >= 1):
            raise ValueError(f"frames_per_fit must be a whole number of frames, at least 1; "
                             f"got {frames_per_fit!r}")
        self._frame_rate, self._frames_per_fit = float(frame_rate), int(frames_per_fit)
        self.estimator = HandPoseEstimator(rig, config)
        self._hand_labels = np.array(sorted({int(k) for k in hand_labels}), dtype=int)
        self._object_label = int(object_label)
        self.label_inputs = {side: self.DeclareAbstractInputPort(
            name=f"{side}_label_image", model_value=AbstractValue.Make(ImageLabel16I()))
            for side in SIDES}
        self.X_WH_measured_input = self.DeclareAbstractInputPort(
            name="X_WH_measured", model_value=AbstractValue.Make(RigidTransform()))
        self.joints_input = self.DeclareVectorInputPort(name="joints", size=7)
        self.X_WO_input = self.DeclareAbstractInputPort(
            name="X_WO", model_value=AbstractValue.Make(RigidTransform()))
        self._state = self.DeclareAbstractState(AbstractValue.Make((None, np.eye(4))))
        self.DeclareInitializationUnrestrictedUpdateEvent(weak(self.Estimate))
        period = 1.0 / frame_rate
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_sec=period, offset_sec=period,
                                                    update=weak(self.OnFrame))
        state = {self.abstract_state_ticket(self._state)}
        measured = {self.input_port_ticket(self.X_WH_measured_input.get_index())}
        self.X_WH_output = self.DeclareAbstractOutputPort(
            name="X_WH", alloc=lambda: AbstractValue.Make(RigidTransform()),
            calc=weak(self.CalcPose), prerequisites_of_calc=state | measured)
        self.found_output = self.DeclareVectorOutputPort(
            name="found", size=1, calc=weak(self.CalcFound), prerequisites_of_calc=state)
        self.X_WO_relative_output = self.DeclareAbstractOutputPort(
            name="X_WO_relative", alloc=lambda: AbstractValue.Make(RigidTransform()),
            calc=weak(self.CalcRelative), prerequisites_of_calc=state | {
                self.input_port_ticket(self.X_WO_input.get_index())})

    def OnFrame(self, context: Context, state: State) -> None:
        """A camera frame: the hand is fitted on every ``frames_per_fit``-th one."""
        if round(context.get_time() * self._frame_rate) % self._frames_per_fit == 0:
            self.Estimate(context, state)

    def Estimate(self, context: Context, state: State) -> None:
        _, correction = context.get_abstract_state(self._state).get_value()
        masks, occluders = [], []
        for side in SIDES:
            with timed("render: label image"):
                labels = self.label_inputs[side].Eval(context).data[..., 0]
            masks.append(np.isin(labels, self._hand_labels))
            occluders.append(labels == self._object_label)
        measured = self.X_WH_measured_input.Eval(context).GetAsMatrix4()
        estimate = self.estimator.estimate(masks[0], masks[1], self.joints_input.Eval(context),
                                           correction @ measured, occluders=tuple(occluders))
        if estimate.found:
            correction = estimate.T_WO @ np.linalg.inv(measured)
        state.get_mutable_abstract_state(self._state).set_value((estimate, correction))

    def last_estimate(self, context: Context) -> PoseEstimate | None:
        """The last estimate (None before the first); its ``T_WO`` is the palm's T_WH."""
        return context.get_abstract_state(self._state).get_value()[0]

    def correction(self, context: Context) -> np.ndarray:
        """C (4x4): the seen palm's pose times the measured one's inverse, at the last
        estimate found."""
        return context.get_abstract_state(self._state).get_value()[1]

    def CalcPose(self, context: Context, output: AbstractValue) -> None:
        measured = self.X_WH_measured_input.Eval(context).GetAsMatrix4()
        output.set_value(RigidTransform(self.correction(context) @ measured))

    def CalcFound(self, context: Context, output: BasicVector) -> None:
        estimate = self.last_estimate(context)
        output.SetFromVector([1.0 if estimate is not None and estimate.found else 0.0])

    def CalcRelative(self, context: Context, output: AbstractValue) -> None:
        T_WO = self.X_WO_input.Eval(context).GetAsMatrix4()
        output.set_value(RigidTransform(np.linalg.solve(self.correction(context), T_WO)))
