"""The receding-horizon servo and the motion filter in whole grasps (issue 18): the
object moved during the approach (the paper's fig. 17), carried on a conveyor, and
pushed; the plant's contact results say what touched it before the grasp."""

import numpy as np
import pytest

from drake_grasp.config import load_scenario
from drake_grasp.policy import Phase
from drake_grasp.run import run_grasp

pytestmark = pytest.mark.slow

#: Label masks and the palm measured: the quickest loop.
QUICK = "hand_pose: measured, estimator: {segmentation: label}"
#: The fig. 17 move the straight screw runs a link into (with the nearest target).
MOVE = "lookup: {palm_first: false}, disturbances: [{time: 1.0, offset: [0.04, 0.02, 0.5]}]"


@pytest.mark.parametrize("planner, duration", [("horizon", 30.0), ("straight", 6.0)])
def test_after_a_move_only_the_horizon_keeps_the_links_off_the_object(planner, duration):
    # The straight screw's strike comes in its approach and reach: 6 s of it show it.
    result = run_grasp(scenario=load_scenario(
        text=f"{{{QUICK}, {MOVE}, servo: {{planner: {planner}}}, duration: {duration}}}"),
        progress=None)
    if planner == "horizon":
        assert result.held, result.why
        assert result.contacts_before_grasp == []
        assert result.servo["solves"] > 100 and result.servo["failed"] == 0
        solved = result.logs["servo"]
        assert np.isfinite(solved[:, 1]).any() and np.nanmax(solved[:, 1]) > 0.0
        # The horizon planned the fingers until the latch, and they went where it said.
        planned, phase = result.logs["finger_goal"], result.logs["phase"]
        before = phase[:, 1] < Phase.CLOSE
        assert np.isfinite(planned[before, 1:]).all(axis=1).mean() > 0.9
        # (The latching tick's own solve, in the reach before it latched, is the last.)
        assert not np.isfinite(planned[~before, 1:][1:]).any()
        q_actual = result.logs["q_actual"]
        np.testing.assert_allclose(q_actual[before][-1, 1:], planned[before][-2, 1:], atol=0.05)
    else:
        touched = {contact["body"] for contact in result.contacts_before_grasp}
        assert touched and not any(name.endswith("tip") for name in touched)
        assert all(c["phase"] in ("approach", "reach") for c in result.contacts_before_grasp)
        assert result.servo is None


def test_a_conveyor_carries_the_object_and_the_filter_finds_its_speed():
    result = run_grasp(scenario=load_scenario(
        text=f"{{{QUICK}, conveyor: {{start: 0.5, velocity: [0.03, 0.0]}}}}"), progress=None)
    assert result.held, result.why
    assert result.contacts_before_grasp == []
    motion, phase = result.logs["motion"], result.logs["phase"]
    latched = phase[phase[:, 1] >= Phase.CLOSE, 0].min()
    before = (motion[:, 0] > 1.5) & (motion[:, 0] < latched)
    assert abs(np.median(motion[before, 7]) - 0.03) < 0.005      # vx, m/s
    assert abs(np.median(motion[before, 8])) < 0.005              # vy
    positions = result.logs["object_position"]
    at_grasp = positions[positions[:, 0] <= latched][-1]
    assert at_grasp[1] - positions[0, 1] > 0.03 * (latched - 0.5) * 0.8   # it rode the belt
    assert result.logs["motion_variance"].shape[1] == 13


def test_a_push_during_the_approach_slides_the_object_and_it_is_still_grasped():
    result = run_grasp(scenario=load_scenario(
        text=f"{{{QUICK}, object: {{friction: 0.3}}, "
             "pushes: [{time: 1.2, duration: 0.2, force: [0.9, 0.0, 0.0]}]}"), progress=None)
    assert result.held, result.why
    positions = result.logs["object_position"]
    assert positions[-1, 1] - positions[0, 1] > 0.02                # slid 2 cm or more
    assert result.contacts_before_grasp == []
