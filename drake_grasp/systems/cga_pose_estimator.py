"""CgaPoseEstimator: the stereo pair's images in, the object's pose out (sec. 6), at the
camera rate, warm-started from its last estimate."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem
from pydrake.systems.sensors import ImageLabel16I, ImageRgba8U

from ..objects.sdf import DEFAULT_COLOR
from ..perception.estimator import PoseEstimator
from ..perception.segmentation import segment_by_color, segment_by_label

#: The default camera rate (Hz).
CAMERA_RATE = 15.0
#: Smallest piece (px) of a colour mask kept when occluders may cut it.
PIECE_AREA = 30


class CgaPoseEstimator(LeafSystem):
    """Estimates the object's pose from the stereo rig's images.

    Input ports
    -----------
    left_label_image, right_label_image : abstract ImageLabel16I
        With ``segmentation="label"``, or when ``occluder_labels`` are given.
    left_color_image, right_color_image : abstract ImageRgba8U
        With ``segmentation="color"``.
    X_WR : abstract RigidTransform
        The rig's pose now, with ``moving_rig=True``; ``rig.X_WR`` otherwise.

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
    object_label : int, optional
        The object's value in the label images (the plant's body index); required for
        label segmentation.
    segmentation : {"label", "color"}
    color : RGBA
        The object's colour, for colour segmentation.
    occluder_labels : sequence of int
        Label values of things that may pass in front of the object (the hand's
        bodies): their pixels are left out of the fit. In simulation the label image
        stands in for projecting the hand's own geometry.
    rate : float
        Camera rate (Hz).
    moving_rig : bool
        Whether the rig's pose comes in on the ``X_WR`` port.
    estimator : PoseEstimator, optional
        Built from ``obj`` and ``rig`` by default.
    """

    def __init__(self, obj, rig, object_label=None, segmentation="label", color=DEFAULT_COLOR,
                 occluder_labels=(), rate=CAMERA_RATE, moving_rig=False, estimator=None):
        super().__init__()
        if segmentation not in ("label", "color"):
            raise ValueError(f"segmentation must be 'label' or 'color'; got {segmentation!r}")
        if segmentation == "label" and object_label is None:
            raise ValueError("label segmentation needs the object's label (its body index)")
        if not rate > 0:
            raise ValueError(f"rate must be > 0 Hz; got {rate!r}")
        self._estimator = estimator or PoseEstimator(obj, rig)
        self._rig = rig
        self._segmentation = segmentation
        self._object_label = object_label
        self._color = color
        self._occluder_labels = np.array(sorted(set(int(k) for k in occluder_labels)), dtype=int)
        self.period = 1.0 / rate
        self._labels = {}
        if segmentation == "label" or len(self._occluder_labels):
            for side in ("left", "right"):
                self._labels[side] = self.DeclareAbstractInputPort(
                    f"{side}_label_image", AbstractValue.Make(ImageLabel16I()))
        self._colors = {}
        if segmentation == "color":
            for side in ("left", "right"):
                self._colors[side] = self.DeclareAbstractInputPort(
                    f"{side}_color_image", AbstractValue.Make(ImageRgba8U()))
        self._rig_pose = (self.DeclareAbstractInputPort(
            "X_WR", AbstractValue.Make(RigidTransform())) if moving_rig else None)
        # State: (the last estimate, the last one found), None before the first.
        self._state = self.DeclareAbstractState(AbstractValue.Make((None, None)))
        self.DeclareInitializationUnrestrictedUpdateEvent(self._update)
        self.DeclarePeriodicUnrestrictedUpdateEvent(self.period, self.period, self._update)
        ticket = {self.abstract_state_ticket(self._state)}
        self.DeclareAbstractOutputPort("X_WO", lambda: AbstractValue.Make(RigidTransform()),
                                       self._output_pose, prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort("confidence", 1, self._output_confidence,
                                     prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort("found", 1, self._output_found,
                                     prerequisites_of_calc=ticket)
        self.DeclareAbstractOutputPort("estimate", lambda: AbstractValue.Make(None),
                                       self._output_estimate, prerequisites_of_calc=ticket)

    @property
    def estimator(self):
        return self._estimator

    def masks(self, context):
        """The (left, right) object masks and occluder masks (or Nones) of the inputs now."""
        masks, occluders = [], []
        for side in ("left", "right"):
            labels = (self._labels[side].Eval(context).data[..., 0] if side in self._labels
                      else None)
            if self._segmentation == "label":
                masks.append(segment_by_label(labels, self._object_label))
            else:        # an occluder may cut the object's mask in pieces: keep them
                masks.append(segment_by_color(
                    self._colors[side].Eval(context).data, self._color,
                    min_area=PIECE_AREA if len(self._occluder_labels) else None))
            occluders.append(np.isin(labels, self._occluder_labels)
                             if len(self._occluder_labels) else None)
        return masks, occluders

    def _update(self, context, state):
        _, found = context.get_abstract_state(self._state).get_value()
        masks, occluders = self.masks(context)
        X_WR = (self._rig_pose.Eval(context).GetAsMatrix4() if self._rig_pose is not None
                else None)
        estimate = self._estimator.estimate(*masks, initial=found, X_WR=X_WR,
                                            occluders=tuple(occluders))
        state.get_mutable_abstract_state(self._state).set_value(
            (estimate, estimate if estimate.found else found))

    def _last(self, context):
        return context.get_abstract_state(self._state).get_value()[0]

    def _output_pose(self, context, output):
        found = context.get_abstract_state(self._state).get_value()[1]
        output.set_value(RigidTransform() if found is None else RigidTransform(found.X_WO))

    def _output_confidence(self, context, output):
        estimate = self._last(context)
        output.SetFromVector([0.0 if estimate is None else estimate.confidence])

    def _output_found(self, context, output):
        estimate = self._last(context)
        output.SetFromVector([1.0 if estimate is not None and estimate.found else 0.0])

    def _output_estimate(self, context, output):
        output.set_value(self._last(context))
