"""CgaPoseEstimator: the stereo pair's images in, the object's pose out (sec. 6), at the
camera rate, warm-started from its last estimate; the fit is
:class:`~drake_grasp.perception.PoseEstimator`'s."""

from collections.abc import Sequence

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, Context, LeafSystem, State
from pydrake.systems.sensors import ImageLabel16I, ImageRgba8U

from ..objects import ParametricSurface
from ..objects.sdf import DEFAULT_COLOR
from ..perception import (EstimatorConfig, PoseEstimate, PoseEstimator, StereoRigParams,
                          segment_by_color, segment_by_label)
from ..perception.estimation.views import SIDES
from .callbacks import timed, weak


class CgaPoseEstimator(LeafSystem):
    """Estimates the object's pose from the stereo rig's images.

    Input ports
    -----------
    left_label_image, right_label_image : abstract ImageLabel16I
        With label segmentation, or when ``occluder_labels`` are given.
    left_color_image, right_color_image : abstract ImageRgba8U
        With colour segmentation.
    X_WR : abstract RigidTransform
        The rig's pose now, with ``moving_rig=True``; ``rig.T_WR`` otherwise.

    Output ports
    ------------
    X_WO : abstract RigidTransform
        The object's pose in the world from the last estimate that was found (identity
        before the first): an estimate that is not trusted never reaches this port.
    confidence : vector (1)
        Its confidence in [0, 1].
    found : vector (1)
        1 if the estimate is trusted, else 0.
    estimate : abstract PoseEstimate or None
        The whole last estimate (reason, residual, iterations), for logging.

    The estimate is made at initialisation and then every 1/``rate`` s by a periodic
    unrestricted update; the state holds the last estimate and the last one found, and
    the next fit starts from the last one found (tracking; it falls back to a search of
    the masks when that fails).

    Parameters
    ----------
    obj : ParametricSurface
    rig : StereoRigParams
    config : EstimatorConfig
        The segmentation and every tuning value of the fit.
    rate : float
        Camera rate (Hz).
    object_label : int, optional
        The object's value in the label images (the plant's body index); required for
        label segmentation.
    color : RGBA
        The object's colour, for colour segmentation.
    occluder_labels : sequence of int
        Label values of things that may pass in front of the object (the hand's
        bodies): their pixels are left out of the fit. In simulation the label image
        stands in for projecting the hand's own geometry.
    moving_rig : bool
        Whether the rig's pose comes in on the ``X_WR`` port.
    estimator : PoseEstimator, optional
        Built from ``obj``, ``rig`` and ``config`` by default.
    """

    def __init__(self, obj: ParametricSurface, rig: StereoRigParams,
                 config: EstimatorConfig | None = None, rate: float = 15.0,
                 object_label: int | None = None, color: tuple = DEFAULT_COLOR,
                 occluder_labels: Sequence[int] = (), moving_rig: bool = False,
                 estimator: PoseEstimator | None = None) -> None:
        super().__init__()
        if estimator is not None and config is not None:
            raise ValueError("give the estimator's config or an estimator, not both (an "
                             "estimator has its config)")
        self.estimator = estimator or PoseEstimator(obj, rig, config)
        config = self.estimator.config
        if config.segmentation == "label" and object_label is None:
            raise ValueError("label segmentation needs the object's label (its body index)")
        if not rate > 0:
            raise ValueError(f"rate must be > 0 Hz; got {rate!r}")
        self._object_label = object_label
        self._color = color
        self._occluder_labels = np.array(sorted(set(int(k) for k in occluder_labels)), dtype=int)
        self.period = 1.0 / rate
        self.label_inputs = {}
        if config.segmentation == "label" or len(self._occluder_labels):
            for side in SIDES:
                self.label_inputs[side] = self.DeclareAbstractInputPort(
                    name=f"{side}_label_image", model_value=AbstractValue.Make(ImageLabel16I()))
        self.color_inputs = {}
        if config.segmentation == "color":
            for side in SIDES:
                self.color_inputs[side] = self.DeclareAbstractInputPort(
                    name=f"{side}_color_image", model_value=AbstractValue.Make(ImageRgba8U()))
        self.X_WR_input = (self.DeclareAbstractInputPort(
            name="X_WR", model_value=AbstractValue.Make(RigidTransform())) if moving_rig
            else None)
        # State: (the last estimate, the last one found), None before the first.
        self._state = self.DeclareAbstractState(AbstractValue.Make((None, None)))
        self.DeclareInitializationUnrestrictedUpdateEvent(weak(self.Estimate))
        self.DeclarePeriodicUnrestrictedUpdateEvent(
            period_sec=self.period, offset_sec=self.period, update=weak(self.Estimate))
        ticket = {self.abstract_state_ticket(self._state)}
        self.X_WO_output = self.DeclareAbstractOutputPort(
            name="X_WO", alloc=lambda: AbstractValue.Make(RigidTransform()),
            calc=weak(self.CalcPose), prerequisites_of_calc=ticket)
        self.confidence_output = self.DeclareVectorOutputPort(
            name="confidence", size=1, calc=weak(self.CalcConfidence), prerequisites_of_calc=ticket)
        self.found_output = self.DeclareVectorOutputPort(
            name="found", size=1, calc=weak(self.CalcFound), prerequisites_of_calc=ticket)
        self.estimate_output = self.DeclareAbstractOutputPort(
            name="estimate", alloc=lambda: AbstractValue.Make(None), calc=weak(self.CalcEstimate),
            prerequisites_of_calc=ticket)

    def masks(self, context: Context) -> tuple[list, list]:
        """The (left, right) object masks and occluder masks (or Nones) of the inputs now."""
        color_segmentation = self.estimator.config.segmentation == "color"
        masks, occluders = [], []
        for side in SIDES:
            labels = None
            if side in self.label_inputs:
                with timed("render: label image"):
                    labels = self.label_inputs[side].Eval(context).data[..., 0]
            if not color_segmentation:          # the constructor made sure of both
                assert labels is not None and self._object_label is not None
                masks.append(segment_by_label(labels, self._object_label))
            else:        # an occluder may cut the object's mask in pieces: keep them
                with timed("render: colour image"):
                    color = self.color_inputs[side].Eval(context).data
                masks.append(segment_by_color(
                    color, self._color, min_area=(self.estimator.config.min_piece_area
                                                  if len(self._occluder_labels) else None)))
            occluders.append(np.isin(labels, self._occluder_labels)
                             if labels is not None and len(self._occluder_labels) else None)
        return masks, occluders

    def Estimate(self, context: Context, state: State) -> None:
        _, found = context.get_abstract_state(self._state).get_value()
        masks, occluders = self.masks(context)
        T_WR = (self.X_WR_input.Eval(context).GetAsMatrix4() if self.X_WR_input is not None
                else None)
        estimate = self.estimator.estimate(masks[0], masks[1], initial=found, T_WR=T_WR,
                                           occluders=tuple(occluders))
        state.get_mutable_abstract_state(self._state).set_value(
            (estimate, estimate if estimate.found else found))

    def last_estimate(self, context: Context) -> PoseEstimate | None:
        """The last estimate (None before the first)."""
        return context.get_abstract_state(self._state).get_value()[0]

    def CalcPose(self, context: Context, output: AbstractValue) -> None:
        found = context.get_abstract_state(self._state).get_value()[1]
        output.set_value(RigidTransform() if found is None else RigidTransform(found.T_WO))

    def CalcConfidence(self, context: Context, output: BasicVector) -> None:
        estimate = self.last_estimate(context)
        output.SetFromVector([0.0 if estimate is None else estimate.confidence])

    def CalcFound(self, context: Context, output: BasicVector) -> None:
        estimate = self.last_estimate(context)
        output.SetFromVector([1.0 if estimate is not None and estimate.found else 0.0])

    def CalcEstimate(self, context: Context, output: AbstractValue) -> None:
        output.set_value(self.last_estimate(context))
