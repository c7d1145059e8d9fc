"""The closed loop of sec. 9: whole grasps, and the command line that runs them."""

import subprocess
import sys

import numpy as np
import pytest

from drake_grasp.closed_loop import build_closed_loop
from drake_grasp.grasping import build_target_catalog
from drake_grasp.config import load_scenario
from drake_grasp.policy import Phase
from drake_grasp.result import HELD_LIFT
from drake_grasp.run import run_grasp

from .test_readme import readme_file

#: A held object's least lift in the default scenario.
LIFTED = HELD_LIFT * load_scenario("default").sequencer.lift_height

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def default_result():
    return run_grasp(scenario=load_scenario("default"), progress=None)


def test_the_default_scenario_grasps_lifts_and_holds(default_result):
    result = default_result
    assert result.held and result.reason == "" and result.completed, result
    assert result.lift_m >= LIFTED and result.slip_m is not None and result.slip_m < 0.01
    # The cylinder has targets of every style; the palm's come first (lookup.palm_first).
    assert result.style == 2 and result.contact_force_n > 1.0
    assert result.pose_error_mm < 3.0 and result.pose_error_deg < 1.0
    assert result.logs["epsilon"].shape[1] == 2 and len(result.logs["pose_error"]) > 10
    positions, forces = result.logs["object_position"], result.logs["contact_force"]
    assert positions.shape[1] == 7 and forces.shape == (len(positions), 3)
    lifted = positions[:, 3] > positions[0, 3] + 0.05
    assert forces[lifted, 1].min() > 1.0          # it is held by contact while up


def test_the_result_records_its_scenario(default_result, tmp_path):
    import json

    default_result.to_json(tmp_path / "result.json")
    data = json.loads((tmp_path / "result.json").read_text())
    assert data["held"] is True and data["phase"] == "done" and data["reason"] == ""
    assert data["scenario"]["object"]["mass"] == 0.2
    assert data["scenario"]["plant"]["time_step"] == 0.002
    phases = [row[1] for row in data["logs"]["phase"]["data"]]
    assert phases[0] == "wait" and phases[-1] == "done" and "close" in phases


def test_a_stale_estimate_misses_the_object_and_is_reported_as_a_failure():
    """One camera frame at the start, then the object is moved 10 cm: the hand closes
    where it was, on nothing, and the success criterion says so. (Moved 6 cm, the
    fingers wrapping through the TorqueSwitch still catch it, and it is held.)"""
    scenario = load_scenario(text="rig: {rate: 0.05}\nduration: 20.0\n"
                                  "disturbances: [{time: 1.0, offset: [0.10, 0.0, 0.0]}]")
    result = run_grasp(scenario=scenario, progress=None)
    # It closed and lifted on a stale estimate, 100 mm off, against < 2 mm when tracked.
    assert result.phase == "done" and result.pose_error_mm > 20.0, result
    assert not result.held and result.lift_m < LIFTED, result
    assert result.reason == "dropped" and "above where it stood" in result.why


def test_the_object_moved_during_the_approach_is_tracked_and_still_held():
    """Fig. 17: the estimator follows the object, the lookup re-chooses the target."""
    scenario = load_scenario(text="disturbances: [{time: 0.5, offset: [0.03, 0.02, 0.5]}]")
    result = run_grasp(scenario=scenario, progress=None)
    phase = result.logs["phase"]
    assert phase[np.searchsorted(phase[:, 0], 0.5), 1] == Phase.APPROACH   # as it was moved
    assert result.held, result
    # The estimate at the grasp is of where the object went (0.1 mm off when measured),
    # not where it stood (36 mm away).
    assert result.pose_error_mm < 10.0, result


def test_a_users_own_solid_of_revolution_is_held():
    """The shipped vase: a profile, not a library kind; its sides all slope, so its
    grasps are style 1, one of them a frictional ring."""
    scenario = load_scenario("vase")
    targets = build_target_catalog(scenario.make_object()).targets
    assert {target.grasp.style for target in targets} == {1}
    ring = next(t for t in targets if np.ptp(t.grasp.contacts[:, 2]) < 1e-9)   # one section
    assert ring.grasp.net_force > 0.1          # friction carries 12% of the normal force
    result = run_grasp(scenario=scenario, progress=None)
    assert result.held and result.style == 1, result


def test_a_users_own_function_surface_is_simulated_from_a_scenario_file(tmp_path):
    """The README's example, end to end: a scenario names the user's callable and
    declares its symmetry; the command line imports it from the folder it runs in, plans
    and grasps it."""
    (tmp_path / "shapes.py").write_text(readme_file("shapes.py"))
    (tmp_path / "pebble.yaml").write_text(readme_file("pebble.yaml"))
    result = subprocess.run([sys.executable, "-m", "drake_grasp.cli", "simulate",
                             "--scenario-file", "pebble.yaml", "--json", "pebble.json"],
                            capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert result.returncode == 0, result.stderr
    assert "ParametricSurface(pebble" in result.stdout
    assert "simulate: HELD: style 1" in result.stdout, result.stdout[-800:]


def test_the_diagram_is_assembled_from_named_steps():
    loop = build_closed_loop(load_scenario("default"))
    names = {system.get_name() for system in loop.diagram.GetSystems()}
    assert {"pose_estimator", "target_lookup", "sequencer", "finger_controller", "palm_pose",
            "hand_configuration", "torque_switch", "log_epsilon", "log_broken"} <= names
    connected = {(source.get_name(), destination.get_name())
                 for (destination, _), (source, _) in loop.diagram.connection_map().items()}
    assert ("target_lookup", "finger_controller") in connected
    assert ("sequencer", "finger_controller") in connected        # latched


def test_simulate_reports_bad_scenarios_in_one_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    for text, message in (("x: {object: {kind: teapot}}", "object.kind must be one of"),
                          ("x: {object: {position: [0.9, 0.9]}}", "overhangs the table"),
                          ("x: {object: {position: [0.3, -0.35]}}", "out of the cameras' view"),
                          ("x: {object: [", "not YAML")):
        bad.write_text(text)
        result = subprocess.run([sys.executable, "-m", "drake_grasp.cli", "simulate",
                                 "--scenario-file", str(bad)], capture_output=True, text=True,
                                timeout=300)
        assert result.returncode == 2, result.stderr
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and message in lines[0], result.stderr
    result = subprocess.run([sys.executable, "-m", "drake_grasp.cli", "simulate", "--scenario",
                             "teapot"], capture_output=True, text=True, timeout=300)
    assert result.returncode == 2 and "no shipped scenario 'teapot'" in result.stderr


def test_a_style_2_grasp_with_the_palm_facing_sideways_is_held():
    """The cylinder standing on the table, restricted to style 2: its palm sites face
    sideways (their normals lie in π_b, across the upright axis), so the palm's contact
    and the wrapped fingers carry the object's weight by friction."""
    scenario = load_scenario("cylinder")
    scenario.lookup.styles = [2]
    targets = build_target_catalog(scenario.make_object(), styles=(2,)).targets
    assert targets and all(abs(t.T_OH[2, 2]) < 0.05 for t in targets)   # z_H horizontal
    result = run_grasp(scenario=scenario, progress=None)
    assert result.held and result.style == 2, result
