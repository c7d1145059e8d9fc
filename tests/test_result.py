"""A grasp's verdict and its reason, and the result's strict, self-describing JSON."""

import json
import math

import pytest

from drake_grasp.config import load_scenario
from drake_grasp.policy import Phase
from drake_grasp.result import LOG_COLUMNS, REASONS, judge
from drake_grasp.run import run_grasp

HELD = dict(phase=Phase.DONE, completed=True, ever_found=True, lift=0.1, slip=0.001,
            fallen=0.0, tilt=0.0)


@pytest.mark.parametrize("change, reason", [
    ({}, ""),
    ({"completed": False}, "failed"),
    ({"fallen": 0.3, "phase": Phase.APPROACH}, "fell off the table"),
    ({"ever_found": False, "phase": Phase.WAIT, "slip": None}, "never found"),
    ({"tilt": math.radians(80), "phase": Phase.REACH, "slip": None}, "knocked over"),
    ({"phase": Phase.REACH, "slip": None}, "not reached"),
    ({"phase": Phase.LIFT, "slip": None}, "not done"),
    ({"lift": 0.02}, "dropped"),
    ({"slip": 0.02}, "slipped"),
    ({"completed": False, "timed_out": True}, "timed out"),
    # Held is 80 % of the commanded lift: 8 cm of 10 cm, 4 cm of 5 cm.
    ({"lift": 0.079}, "dropped"),
    ({"lift": 0.041, "lift_height": 0.05}, ""),
    ({"lift": 0.039, "lift_height": 0.05}, "dropped"),
    # What happened before the grasp does not undo a held one.
    ({"tilt": math.radians(80)}, ""),
])
def test_each_reason_of_a_grasp_not_held(change, reason):
    held, found, why = judge(**(HELD | change))
    assert held == (reason == "") and found == reason
    assert why == "held" if held else why
    assert reason == "" or reason in REASONS


@pytest.mark.slow
def test_a_run_that_never_finds_its_object_says_so_in_strict_json(tmp_path):
    """An estimator that trusts nothing (an RMS limit no fit meets): the hand waits."""
    result = run_grasp(scenario=load_scenario(
        text="{estimator: {max_rms_px: 0.01}, duration: 1.0}"), progress=None)
    assert (result.held, result.reason, result.phase) == (False, "never found", "wait")
    assert result.style is None and result.pose_error_mm is None and result.slip_m is None
    assert result.notes == {"style": "the estimator never trusted a pose, so no target was chosen",
                            "pose_error_mm": "the close phase was never reached",
                            "slip_m": "the hold phase was never reached"}
    assert result.obj == {"name": "cylinder", "dimensions": {"radius": 0.03, "height": 0.12},
                          "symmetry": "axial"}
    result.to_json(tmp_path / "r.json", scenario_name="trusts nothing")
    text = (tmp_path / "r.json").read_text()
    assert "NaN" not in text and "Infinity" not in text
    data = json.loads(text, parse_constant=lambda name: pytest.fail(f"{name} in the JSON"))
    assert data["style"] is None and data["slip_m"] is None and data["completed"] is True
    assert set(data["versions"]) == {"drake_grasp", "drake"}
    assert data["scenario_name"] == "trusts nothing" and data["notes"] == result.notes
    assert data["scenario"]["estimator"]["max_rms_px"] == 0.01
    for name, log in data["logs"].items():
        assert log["columns"] == LOG_COLUMNS[name]
        assert all(len(row) == len(log["columns"]) for row in log["data"]), name
    assert {row[1] for row in data["logs"]["phase"]["data"]} == {"wait"}
    estimated = [row[4:] for row in data["logs"]["object_position"]["data"]]
    assert estimated and all(value is None for row in estimated for value in row)
