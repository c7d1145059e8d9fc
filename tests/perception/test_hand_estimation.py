"""The hand seen by the cameras: its visual geometry against the plant's, its silhouette
as a union of pieces, and its pose fitted to rendered label images, alone and in the
closed loop with a rig calibration error (the error drops out of the object's pose
relative to the hand)."""

import numpy as np
import pytest
from pydrake.geometry import Role
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_grasp.closed_loop import build_closed_loop, set_initial_state
from drake_grasp.config import load_scenario
from drake_grasp.hand import add_barrett_hand
from drake_grasp.hand.model import get_hand_positions, set_hand_positions
from drake_grasp.perception import HandPoseEstimator, StereoRigParams
from drake_grasp.perception.hand_model import _box, hand_geometry
from drake_grasp.perception.silhouette import SilhouetteModel
from drake_grasp.systems import CgaHandEstimator
from drake_grasp.wrist import JOINTS, wrist_positions

from .scenes import seen_from_the_left_camera

JOINTS_7 = np.array([0.3, 0.8, 0.6, 0.7, 0.27, 0.2, 0.23])
#: The palm above the object, tilted, as it is on its approach.
X_WH = RigidTransform(RollPitchYaw(np.pi, 0.2, 0.3), [0.02, 0.15, 0.25])


def test_the_hands_links_stand_where_the_plants_do_at_a_decoupled_configuration():
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.001), builder)
    hand = add_barrett_hand(plant)
    plant.Finalize()
    context = plant.CreateDefaultContext()
    set_hand_positions(plant, context, hand, JOINTS_7)
    geometry = hand_geometry()
    palm = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName("palm", hand))
    poses = geometry.link_poses(JOINTS_7)
    assert len(poses) == plant.num_bodies() - 1              # every body but the world
    for name, T_HL in poses.items():
        X = palm.inverse() @ plant.EvalBodyPoseInWorld(context, plant.GetBodyByName(name, hand))
        np.testing.assert_allclose(X.GetAsMatrix4(), T_HL, atol=1e-12, err_msg=name)
    inspector = scene_graph.model_inspector()          # the shapes that render
    rendered = [inspector.GetShape(g) for b in plant.GetBodyIndices(hand)
                for g in inspector.GetGeometries(plant.GetBodyFrameIdOrThrow(b), Role.kPerception)]
    assert sorted(type(shape).__name__.lower() for shape in rendered) == sorted(
        shape.kind for shape in geometry.shapes)
    with pytest.raises(ValueError, match="7 angles"):
        geometry.link_poses(np.zeros(4))


def test_a_union_of_boxes_keeps_only_the_contour_samples_on_its_outline():
    rig = StereoRigParams()
    camera = rig.camera("left")
    vertices, triangles = _box((0.04, 0.04, 0.04))
    shifted = vertices + [0.02, 0.0, 0.0]                  # half inside the first box
    model = SilhouetteModel.from_pieces(np.concatenate([vertices, shifted]),
                                        np.concatenate([triangles, triangles + 8]),
                                        [np.arange(8), np.arange(8, 16)])
    T_WO = np.eye(4)                                       # face-on, 0.5 m ahead
    T_WO[:3, :3] = camera.T_WC[:3, :3]
    T_WO[:3, 3] = camera.T_WC[:3, :3] @ [0.0, 0.0, 0.5] + camera.T_WC[:3, 3]
    _, camera_O, project = seen_from_the_left_camera(rig, T_WO)
    samples, front = model.contour(camera_O)
    keep = model.outline(samples, front, project(model.points[samples]), project,
                         (rig.height, rig.width))
    # Seen face-on, the contour is each box's front square: the side of each that lies
    # within the other's (x = 0 and x = 0.02) is dropped, the union's outline kept.
    x = model.points[samples, 0]
    inside = (np.abs(x) < 1e-9) | (np.abs(x - 0.02) < 1e-9)
    assert inside.sum() == 40 and not keep[inside].any() and keep[~inside].all()


@pytest.fixture(scope="module")
def hand_scene():
    """The default scenario's loop, with a 5 mm / 1° rig calibration error and the hand
    estimated, its palm at X_WH and its fingers half closed; initialised (each
    estimator has fitted the first frames)."""
    scenario = load_scenario(text="{hand_pose: estimated, rig: {calibration_error: "
                             "{translation: [0.002887, 0.002887, 0.002887], "
                             "rpy: [0.01, 0.01, 0.01]}}}")
    loop = build_closed_loop(scenario)
    context = loop.diagram.CreateDefaultContext()
    set_initial_state(loop, context, scenario)
    plant = loop.parts.plant
    plant_context = plant.GetMyContextFromRoot(context)
    for (name, _, _), value in zip(JOINTS, wrist_positions(X_WH.GetAsMatrix4())):
        joint = plant.GetJointByName(f"wrist_{name}")
        (joint.set_translation if name in "xyz" else joint.set_angle)(plant_context, value)
    set_hand_positions(plant, plant_context, loop.parts.hand, JOINTS_7)
    simulator = Simulator(loop.diagram, context)
    simulator.Initialize()
    return scenario, loop, context


def _error(T_a, T_b):
    cosine = (np.trace(T_a[:3, :3].T @ T_b[:3, :3]) - 1.0) / 2.0
    return (1e3 * np.linalg.norm(T_a[:3, 3] - T_b[:3, 3]),
            np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0))))


def test_the_hands_pose_is_fitted_to_its_pixels_from_a_prior_a_centimetre_off(hand_scene):
    scenario, loop, context = hand_scene
    plant = loop.parts.plant
    plant_context = plant.GetMyContextFromRoot(context)
    true = plant.EvalBodyPoseInWorld(plant_context, loop.parts.palm).GetAsMatrix4()
    hand_labels = [int(i) for i in plant.GetBodyIndices(loop.parts.hand)]
    masks, occluders = [], []
    for sensor in loop.perception.sensors:
        labels = sensor.label_image_output_port().Eval(
            sensor.GetMyContextFromRoot(context)).data[..., 0]
        masks.append(np.isin(labels, hand_labels))
        occluders.append(labels == int(loop.parts.object_body.index()))
    estimator = HandPoseEstimator(scenario.rig.params(), scenario.estimator)   # true rig
    joints = get_hand_positions(plant, plant_context, loop.parts.hand, size=7)
    prior = true.copy()
    prior[:3, 3] += [0.006, -0.006, 0.006]
    prior[:3, :3] = RollPitchYaw(0.02, -0.02, 0.0).ToRotationMatrix().matrix() @ prior[:3, :3]
    estimate = estimator.estimate(masks[0], masks[1], joints, prior, occluders=tuple(occluders))
    assert estimate.found, estimate.reason
    millimetres, degrees = _error(estimate.T_WO, true)
    assert millimetres < 1.0 and degrees < 0.2
    empty = np.zeros_like(masks[0])
    missing = estimator.estimate(empty, masks[1], joints, prior)
    assert not missing.found and "no hand in the left mask" in missing.reason


def test_a_rig_calibration_error_drops_out_of_the_object_seen_against_the_hand(hand_scene):
    _, loop, context = hand_scene
    plant, hand = loop.parts.plant, loop.perception.hand
    plant_context = plant.GetMyContextFromRoot(context)
    hand_context = hand.GetMyContextFromRoot(context)
    assert hand.found_output.Eval(hand_context)[0] == 1.0
    true = plant.EvalBodyPoseInWorld(plant_context, loop.parts.object_body).GetAsMatrix4()
    seen = loop.perception.estimator.X_WO_output.Eval(
        loop.perception.estimator.GetMyContextFromRoot(context)).GetAsMatrix4()
    relative = hand.X_WO_relative_output.Eval(hand_context).GetAsMatrix4()
    symmetry = loop.obj.symmetry                 # the cylinder's turns are all one pose
    # The object as seen in the miscalibrated rig's world is off by the calibration ...
    assert symmetry.difference(seen, true)[1] > 0.004
    # ... and relative to the hand seen in the same images it is not.
    angle, distance = symmetry.difference(relative, true)
    assert distance < 0.0015 and np.degrees(angle) < 0.3
    # The controllers are given the relative pose.
    lookup = loop.control.lookup
    np.testing.assert_allclose(lookup.X_WO_input.Eval(lookup.GetMyContextFromRoot(context))
                               .GetAsMatrix4(), relative)
    # The seen palm is where the miscalibrated rig sees it: off by the calibration too.
    palm = plant.EvalBodyPoseInWorld(plant_context, loop.parts.palm).GetAsMatrix4()
    seen_palm = hand.X_WH_output.Eval(hand_context).GetAsMatrix4()
    assert _error(seen_palm, palm)[0] > 4.0
    np.testing.assert_allclose(np.linalg.solve(seen_palm, seen), np.linalg.solve(palm, relative),
                               atol=1e-9)


def test_the_hand_is_fitted_every_third_frame_at_the_object_estimators_instants():
    """At 5 Hz under 15 Hz cameras the hand's fits fall on the object's fit instants
    (the same times to the bit, so both read one rendering of each frame), every third
    frame; a rate that does not divide the cameras' is fitted at least as often as asked."""
    scenario = load_scenario(text="{hand_pose: estimated}")
    assert scenario.frames_per_hand_fit == 3
    for rate, rig_rate, frames in ((4.0, 15.0, 3), (6.0, 15.0, 2), (10.0, 15.0, 1),
                                   (15.0, 15.0, 1), (5.0, 30.0, 6), (0.3, 15.0, 50)):
        assert load_scenario(text=f"{{hand_rate: {rate}, rig: {{rate: {rig_rate}}}}}"
                             ).frames_per_hand_fit == frames, (rate, rig_rate)
    for bad in (0, 1.5, True):
        with pytest.raises(ValueError, match="frames_per_fit must be a whole number"):
            CgaHandEstimator(scenario.rig.params(), scenario.estimator, 15.0, bad, [1], 2)
    loop = build_closed_loop(scenario)
    context = loop.diagram.CreateDefaultContext()
    set_initial_state(loop, context, scenario)
    simulator = Simulator(loop.diagram, context)
    fits: dict[str, list[float]] = {"object": [], "hand": []}
    for name, estimator in (("object", loop.perception.estimator.estimator),
                            ("hand", loop.perception.hand.estimator)):
        def recorded(*args, _fit=estimator.estimate, _times=fits[name], **kwargs):
            _times.append(simulator.get_context().get_time())
            return _fit(*args, **kwargs)
        estimator.estimate = recorded
    simulator.AdvanceTo(0.65)
    frames = np.arange(10) / 15.0
    np.testing.assert_allclose(fits["object"], frames, atol=1e-12)
    assert fits["hand"] == [fits["object"][k] for k in (0, 3, 6, 9)]
