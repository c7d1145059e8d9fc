"""The closed loop of sec. 9: scenarios, the sequencer alone, whole grasps, the CLI."""

import subprocess
import sys

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.analysis import Simulator

from drake_grasp.grasping import build_target_table
from drake_grasp.run import HELD_LIFT, run_grasp
from drake_grasp.scenario import SCENARIOS, Scenario, load_scenario
from drake_grasp.systems.grasp_sequencer import PHASES, GraspSequencer


def test_scenarios_load_and_bad_ones_are_refused_with_the_bad_value():
    for path in sorted(SCENARIOS.glob("*.yaml")):
        assert load_scenario(path).make_object() is not None
    scenario = load_scenario(text="object: {kind: box, size: [0.05, 0.05, 0.1]}\n"
                                  "disturbances: [{time: 2.0, offset: [0.02, 0.0, 0.3]}]")
    assert scenario.make_object().dimensions["size"] == (0.05, 0.05, 0.1)
    assert scenario.disturbances[0].offset == [0.02, 0.0, 0.3]
    with pytest.raises(ValueError, match="unknown object kind 'teapot'"):
        load_scenario(text="object: {kind: teapot}")
    with pytest.raises(ValueError, match=r"\['objects'\] were unknown"):
        load_scenario(text="objects: {kind: box}")
    with pytest.raises(ValueError, match="camera_rate must be > 0; got 0.0"):
        load_scenario(text="camera_rate: 0")
    with pytest.raises(ValueError, match="no scenario file"):
        load_scenario("no/such/file.yaml")
    with pytest.raises(ValueError, match=r"hand_rpy must be 3 finite numbers; got \[1.0, 2.0\]"):
        load_scenario(text="hand_rpy: [1, 2]")
    with pytest.raises(ValueError, match="a disturbance needs"):
        load_scenario(text="disturbances: [{time: 1.0, offset: [0.1]}]")
    with pytest.raises(ValueError, match="rig_eye and rig_target must differ"):
        load_scenario(text="rig_eye: [0, 0, 1]\nrig_target: [0, 0, 1]")
    placed = load_scenario().placed_at_random(3)
    assert placed.seed == 3 and placed.object.position != load_scenario().object.position
    assert placed.object.position == load_scenario().placed_at_random(3).object.position


def test_the_sequencer_walks_through_the_phases_within_its_speed_limits():
    scenario = Scenario(close_time=0.3, hold_time=0.3)
    start = RigidTransform(RollPitchYaw(np.pi, 0, 0), [0.0, 0.15, 0.45]).GetAsMatrix4()
    target = RigidTransform(RollPitchYaw(np.pi, 0, 0.5), [0.02, 0.15, 0.22])
    pregrasp = RigidTransform(RollPitchYaw(np.pi, 0, 0.5), [0.02, 0.15, 0.30])
    sequencer = GraspSequencer(scenario, start)
    context = sequencer.CreateDefaultContext()
    sequencer.GetInputPort("X_WH_pregrasp").FixValue(context, pregrasp)
    sequencer.GetInputPort("X_WH_target").FixValue(context, target)
    sequencer.GetInputPort("error").FixValue(context, [0.7])
    sequencer.GetInputPort("found").FixValue(context, [1.0])
    simulator = Simulator(sequencer, context)
    phases, rates = [], []
    for t in np.arange(0.0, 8.0, 0.05):
        simulator.AdvanceTo(t)
        phases.append(sequencer.phase(context))
        rates.append(sequencer.GetOutputPort("wrist_desired_state").Eval(context)[6:])
        latched = sequencer.GetOutputPort("latched").Eval(context)[0]
        if sequencer.phase(context) in ("close", "lift", "hold", "done"):
            assert sequencer.GetOutputPort("grip_error").Eval(context)[0] == 0.0
            assert latched == 1.0
        else:
            assert sequencer.GetOutputPort("grip_error").Eval(context)[0] == 0.7
            assert latched == 0.0
    # "wait" ends at the first tick: the object is found from the start.
    assert [p for k, p in enumerate(phases) if k == 0 or p != phases[k - 1]] == list(PHASES[1:])
    rates = np.abs(np.array(rates))
    assert rates[:, :3].max(axis=1).max() <= scenario.approach_speed + 1e-9
    assert rates[:, 3:].max() <= scenario.turn_speed * 1.01    # per joint, within the screw


@pytest.fixture(scope="module")
def default_result():
    return run_grasp(load_scenario(SCENARIOS / "default.yaml"), progress=None)


def test_the_default_scenario_grasps_lifts_and_holds(default_result):
    result = default_result
    assert result.held, result
    assert result.lift_m >= HELD_LIFT and result.slip_m < 0.01
    assert result.style in (1, 3) and result.contact_force_n > 1.0
    assert result.pose_error_mm < 3.0 and result.pose_error_deg < 1.0
    assert result.logs["error"].shape[1] == 2 and len(result.logs["pose_error"]) > 10
    positions, forces = result.logs["object_position"], result.logs["contact_force"]
    assert positions.shape[1] == 7 and forces.shape == (len(positions), 2)
    lifted = positions[:, 3] > positions[0, 3] + 0.05
    assert forces[lifted, 1].min() > 1.0          # it is held by contact while up


def test_a_stale_estimate_misses_the_object_and_is_reported_as_a_failure():
    """One camera frame at the start, then the object is moved 6 cm: the hand closes
    where it was, and the success criterion says so."""
    scenario = load_scenario(text="camera_rate: 0.05\nduration: 20.0\n"
                                  "disturbances: [{time: 1.0, offset: [0.06, 0.0, 0.0]}]")
    result = run_grasp(scenario, progress=None)
    # It did grasp, on a stale estimate: 29 mm off when measured (the fingers closing on
    # the object's old place push it part of the way back), against < 2 mm when tracked.
    assert result.phase == "done" and result.pose_error_mm > 20.0, result
    assert not result.held and result.lift_m < HELD_LIFT, result


def test_the_object_moved_during_the_approach_is_tracked_and_still_held():
    """Fig. 17: the estimator follows the object, the lookup re-chooses the target."""
    scenario = load_scenario(text="disturbances: [{time: 1.5, offset: [0.03, 0.02, 0.5]}]")
    result = run_grasp(scenario, progress=None)
    assert result.held, result
    # The estimate at the grasp is of where the object went, not where it stood.
    assert result.pose_error_mm < 3.0, result


def test_a_users_own_solid_of_revolution_is_held():
    """scenarios/vase.yaml: a profile, not a library kind; its sides all slope, so the
    grasp is a frictional ring (style 1)."""
    scenario = load_scenario(SCENARIOS / "vase.yaml")
    (target,) = build_target_table(scenario.make_object()).targets
    assert target.grasp.net_force > 0.1          # friction carries 12% of the normal force
    assert np.ptp(target.grasp.contacts[:, 2]) < 1e-9                   # one cross-section
    result = run_grasp(scenario, progress=None)
    assert result.held and result.style == 1, result


def test_simulate_reports_bad_scenarios_in_one_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    for text, message in (("object: {kind: teapot}", "unknown object kind 'teapot'"),
                          ("object: {position: [0.9, 0.9]}", "out of the cameras' view"),
                          ("object: [", "bad scenario")):
        bad.write_text(text)
        result = subprocess.run([sys.executable, "-m", "drake_grasp.cli", "simulate",
                                 "--scenario", str(bad)], capture_output=True, text=True,
                                timeout=300)
        assert result.returncode == 2, result.stderr
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and message in lines[0], result.stderr
