"""The robust protocol's options in whole grasps (issue 17): the hold test, the physics
off the model, the rig's calibration error and the hand seen by the cameras, noisy colour
images, and eq. 59 as the paper writes it."""

import json

import pytest

from drake_grasp.config import load_scenario
from drake_grasp.run import run_grasp

pytestmark = pytest.mark.slow

#: 5 mm and 1° of calibration error.
RIG_ERROR = ("rig: {calibration_error: {translation: [0.002887, 0.002887, 0.002887], "
             "rpy: [0.01, 0.01, 0.01]}}")


def test_a_miscalibrated_rig_with_the_hand_seen_holds_an_uneven_object_through_the_test(
        tmp_path):
    scenario = load_scenario(text=f"{{hand_pose: estimated, hold_test: {{enabled: true}}, "
                             f"object: {{com_offset: [0.005, -0.004, 0.006]}}, {RIG_ERROR}}}")
    result = run_grasp(scenario=scenario, progress=None)
    assert result.held, result.why
    test = result.hold_test
    assert test["passed"] and test["complete"] and len(test["per_direction"]) == 6
    assert test["worst_slip_m"] < 0.01 and result.phase == "done"
    # The pose the controllers used, relative to the seen hand, is near the truth although
    # the rig is 5 mm and 1° off.
    assert result.pose_error_mm < 2.0 and result.pose_error_deg < 0.5
    assert result.logs["hand_found"][:, 1].mean() > 0.5
    result.to_json(tmp_path / "result.json")
    data = json.loads((tmp_path / "result.json").read_text())
    assert data["hold_test"]["per_direction"][5]["direction"] == "-z"
    assert data["scenario"]["hand_pose"] == "estimated"


def test_a_push_of_fifteen_times_the_weight_fails_the_hold_test_not_the_hold():
    scenario = load_scenario(text="{hand_pose: measured, hold_test: {enabled: true, "
                             "force: 15.0, duration: 0.5}}")
    result = run_grasp(scenario=scenario, progress=None)
    assert not result.held and result.reason == "failed the hold test", result.why
    assert result.lift_m > 0.08 and result.slip_m < 0.01     # it was held until the test
    assert not result.hold_test["passed"] and result.hold_test["worst_slip_m"] > 0.01


def test_the_paper_law_grasps_from_noisy_colour_images():
    scenario = load_scenario(text="{hand_pose: measured, fingers: {law: paper}, "
                             "estimator: {segmentation: color}, rig: {noise: 4.0}}")
    result = run_grasp(scenario=scenario, progress=None)
    assert result.held, result.why
    assert result.grasp_time_s is not None and result.grasp_time_s < result.sim_time_s
    assert result.peak_hand_force_n > 1.0
    forces = result.logs["contact_force"]
    assert result.peak_hand_force_n == forces[:, 2].max()
    assert result.hand_force_before_grasp_n <= result.peak_hand_force_n
