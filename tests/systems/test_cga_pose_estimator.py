"""CgaPoseEstimator alone, with fixed images on its input ports."""

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator
from pydrake.systems.sensors import ImageLabel16I, ImageRgba8U

from drake_grasp.objects import make_object
from drake_grasp.perception import EstimatorConfig, StereoRigParams
from drake_grasp.perception.render import StereoRenderer
from drake_grasp.systems import CgaPoseEstimator

from ..perception.scenes import cylinder_behind_a_bar

RIG = StereoRigParams()
OBJ = make_object("cylinder")


@pytest.fixture(scope="module")
def images():
    T_WO = np.eye(4)
    T_WO[:3, 3] = [0.01, 0.15, 0.02]
    return T_WO, StereoRenderer(OBJ, RIG).render(T_WO)


def fix_images(system, context, images, kind):
    for side in ("left", "right"):
        data = getattr(images, f"{kind}_{side}")
        image = ImageLabel16I(RIG.width, RIG.height) if kind == "label" else \
            ImageRgba8U(RIG.width, RIG.height)
        image.mutable_data[:] = data[..., None] if kind == "label" else data
        system.GetInputPort(f"{side}_{kind}_image").FixValue(context, image)


@pytest.mark.parametrize("segmentation", ["label", "color"])
def test_the_estimate_appears_on_the_outputs_and_is_tracked(images, segmentation):
    T_WO, rendered = images
    system = CgaPoseEstimator(OBJ, RIG, EstimatorConfig(segmentation=segmentation),
                              object_label=rendered.object_label)
    context = system.CreateDefaultContext()
    fix_images(system, context, rendered, segmentation)
    assert system.GetOutputPort("found").Eval(context)[0] == 0.0    # nothing yet
    system.ExecuteInitializationEvents(context)
    first = system.GetOutputPort("estimate").Eval(context)
    assert system.GetOutputPort("found").Eval(context)[0] == 1.0
    assert system.GetOutputPort("confidence").Eval(context)[0] > 0.9
    X = system.GetOutputPort("X_WO").Eval(context)
    assert isinstance(X, RigidTransform)
    rotation, translation = OBJ.symmetry.difference(X.GetAsMatrix4(), T_WO)
    assert np.degrees(rotation) < 0.5 and translation < 0.002
    # The next camera frame (15 Hz) starts from the last estimate: a few iterations.
    simulator = Simulator(system, context)
    simulator.AdvanceTo(1.5 / 15)
    second = system.GetOutputPort("estimate").Eval(context)
    assert second is not first
    assert second.found and second.iterations < first.iterations / 3


def test_a_moving_rig_pose_is_read_from_its_port(images):
    T_WO, _ = images
    T_WR = RIG.T_WR.copy()
    T_WR[:3, 3] += [0.05, 0.02, 0.0]
    rendered = StereoRenderer(OBJ, RIG).render(T_WO, T_WR, color=False)
    system = CgaPoseEstimator(OBJ, RIG, object_label=rendered.object_label, moving_rig=True)
    context = system.CreateDefaultContext()
    fix_images(system, context, rendered, "label")
    system.GetInputPort("X_WR").FixValue(context, RigidTransform(T_WR))
    system.ExecuteInitializationEvents(context)
    estimate = system.GetOutputPort("estimate").Eval(context)
    assert estimate.found
    assert OBJ.symmetry.difference(estimate.T_WO, T_WO)[1] < 0.002


def test_occluder_labels_add_label_inputs_to_a_colour_estimator(images):
    _, rendered = images
    system = CgaPoseEstimator(OBJ, RIG, EstimatorConfig(segmentation="color"),
                              occluder_labels=[7, 9])
    names = {system.get_input_port(k).get_name() for k in range(system.num_input_ports())}
    assert names == {"left_label_image", "right_label_image", "left_color_image",
                     "right_color_image"}


def test_bad_options_are_refused():
    with pytest.raises(ValueError, match="needs the object's label"):
        CgaPoseEstimator(OBJ, RIG)
    with pytest.raises(ValueError, match="estimator.segmentation must be one of"):
        CgaPoseEstimator(OBJ, RIG, EstimatorConfig(segmentation="depth"), object_label=1)
    with pytest.raises(ValueError, match="rate must be > 0"):
        CgaPoseEstimator(OBJ, RIG, object_label=1, rate=0.0)


def test_a_colour_estimator_leaves_out_the_fingers_it_is_told_of():
    """Colour masks, with the hand's labels as occluders: a bar across the cylinder cuts
    its mask in two, and the pieces and the hidden pixels both reach the fit."""
    _, T_WO, renderer, rendered, _ = cylinder_behind_a_bar(RIG, (0.04, 0.2, 0.026),
                                                           across=True)
    system = CgaPoseEstimator(OBJ, RIG, EstimatorConfig(segmentation="color"),
                              occluder_labels=renderer.occluder_labels)
    context = system.CreateDefaultContext()
    fix_images(system, context, rendered, "color")
    fix_images(system, context, rendered, "label")
    system.ExecuteInitializationEvents(context)
    estimate = system.GetOutputPort("estimate").Eval(context)
    assert estimate.found and estimate.occluded_fraction > 0.1, estimate.reason
    rotation, translation = OBJ.symmetry.difference(estimate.T_WO, T_WO)
    assert np.degrees(rotation) < 1.0 and translation < 0.003


def test_the_pose_output_keeps_the_last_found_estimate(images):
    T_WO, rendered = images
    system = CgaPoseEstimator(OBJ, RIG, object_label=rendered.object_label)
    context = system.CreateDefaultContext()
    fix_images(system, context, rendered, "label")
    simulator = Simulator(system, context)
    simulator.AdvanceTo(0.5 / 15)                         # initialised: found
    found_pose = system.GetOutputPort("X_WO").Eval(context).GetAsMatrix4()
    empty = ImageLabel16I(RIG.width, RIG.height)          # the object leaves the view
    for side in ("left", "right"):
        system.GetInputPort(f"{side}_label_image").FixValue(context, empty)
    simulator.AdvanceTo(1.5 / 15)
    assert system.GetOutputPort("found").Eval(context)[0] == 0.0
    assert "no object" in system.GetOutputPort("estimate").Eval(context).reason
    np.testing.assert_array_equal(system.GetOutputPort("X_WO").Eval(context).GetAsMatrix4(),
                                  found_pose)
