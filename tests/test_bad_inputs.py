"""The command line refuses what it cannot run, before it runs anything: one line on
stderr that names the field (or option) and what it may be, exit status 2, and no file
written. Then what happens when a run itself fails."""

import json

import pytest

from drake_grasp import cli
from drake_grasp.config import load_scenario
from drake_grasp.policy import phases
from drake_grasp.run import run_grasp

#: (what the case is, the scenario file's text or None, extra arguments, the message).
CASES = [
    ("object off the table", None, ["--scenario-text", "object: {position: [0.44, 0.15]}"],
     "object.position: the cylinder at (0.440, 0.150) m overhangs the table"),
    ("object out of the cameras' view", None,
     ["--scenario-text", "{object: {position: [0.3, -0.35]}}"], "out of the cameras' view"),
    ("an object too heavy for the hand", None, ["--scenario-text", "object: {mass: 50}"],
     r"object.mass must be in [0.005, 6] kg; got 50"),
    ("an object of 1e-9 kg", None, ["--scenario-text", "object: {mass: 1e-9}"],
     "object.mass must be in [0.005, 6] kg; got 1e-09"),
    ("the hand starting inside the object", None,
     ["--scenario-text", "wrist: {start_position: [0, 0.15, 0.15]}"],
     "wrist.start_position: the open hand would start inside the cylinder"),
    ("the hand starting under the table", None,
     ["--scenario-text", "wrist: {start_position: [0, 0.15, 0.1]}"],
     "wrist.start_position: the open hand would start 36 mm below the table's top"),
    ("a NaN yaw", None, ["--scenario-text", "object: {yaw: .nan}"],
     "object.yaw must be in [-6.28319, 6.28319] rad; got nan"),
    ("an infinite yaw", None, ["--scenario-text", "object: {yaw: .inf}"],
     "object.yaw must be in [-6.28319, 6.28319] rad; got inf"),
    ("a NaN in a disturbance", None,
     ["--scenario-text", "disturbances: [{time: 1.0, offset: [.nan, 0, 0]}]"],
     "disturbances[0].offset[0] must be in [-1, 1]; got nan"),
    ("a disturbance that is a mapping", None,
     ["--scenario-text", "disturbances: {time: 1.0, offset: [0, 0, 0]}"],
     "disturbances must be a list; got a mapping"),
    ("a position that is a word", None, ["--scenario-text", "object: {position: here}"],
     "object.position must be a list; got 'here'"),
    ("a null object", None, ["--scenario-text", "object: null"],
     "object must be a mapping of its fields; got null"),
    ("a fractional image size", None, ["--scenario-text", "rig: {image_size: [640.5, 480]}"],
     "rig.image_size[0] must be an integer; got 640.5"),
    ("a huge image", None, ["--scenario-text", "rig: {image_size: [64000, 48000]}"],
     "rig.image_size[0] must be an integer in [16, 4096] px; got 64000"),
    ("a box with a profile", None,
     ["--scenario-text", "object: {kind: box, profile: [[0, 0], [0.03, 0], [0.03, 0.1]]}"],
     "object.kind and object.profile are both set"),
    ("a key given twice", "x:\n  object: {kind: box, kind: sphere}\n", [],
     "duplicate key 'kind' (line 2)"),
    ("a comment-only file", "# nothing here\n", [], "holds no scenarios"),
    ("an empty file", "", [], "holds no scenarios"),
    ("a negative seed", None, ["--seed", "-1"],
     "argument --seed: must be an integer in [0, 4294967295]; got -1"),
    ("a zero camera rate", None, ["--scenario-text", "rig: {rate: 0}"],
     "rig.rate must be in (0, 240] Hz; got 0"),
    ("a plant without SAP", None,
     ["--scenario-text", "plant: {discrete_contact_approximation: tamsi}"],
     "the hand's couplers need SAP"),
    ("a negative duration", None, ["--duration", "-3"],
     "argument --duration: must be seconds in (0, 3600]; got -3"),
    ("an unknown shipped scenario", None, ["--scenario", "teapot"],
     "no shipped scenario 'teapot'"),
    ("a duration under 0.1 s", None, ["--duration", "0.05"],
     "duration must be in [0.1, 3600] s; got 0.05"),
    ("a disturbance after the end of the run", None,
     ["--scenario-text", "disturbances: [{time: 40, offset: [0.01, 0, 0]}]"],
     "disturbances[0].time: 40 s is after the end of the run (duration = 30 s)"),
    ("disturbances that push the object out of view in turn", None,
     ["--scenario-text", "disturbances: [{time: 2, offset: [0.2, 0, 0]}, "
                         "{time: 1, offset: [0.2, 0, 0]}]"],
     "disturbances[0].offset: after it, the cylinder at (0.400, 0.150) m is out of the "
     "cameras' view"),
    ("the JSON where a plot goes", None, ["--json", "{out}/joints.png"],
     "--plots (joints.png): "),
    ("cameras under the table", None, ["--scenario-text", "rig: {eye: [0, -0.45, -0.2]}"],
     "rig.eye must be above the table's top (z > 0 m); got z = -0.2 m"),
    ("an object beyond the rendered depth", None,
     ["--scenario-text", "rig: {depth_range: [0.1, 0.5]}"],
     "outside the depth they render (0.1-0.5 m, rig.depth_range)"),
    ("an empty output path", None, ["--json", ""], "--json: the path is empty"),
    ("a style twice", None, ["--styles", "3", "3"],
     "lookup.styles must list distinct styles from 1, 2, 3; got [3, 3]"),
    ("a style that does not exist", None, ["--styles", "4"],
     "argument --styles: invalid choice: 4 (choose from 1, 2, 3)"),
]


@pytest.mark.parametrize("what, file_text, arguments, message", CASES,
                         ids=[case[0] for case in CASES])
def test_simulate_refuses_in_one_line_naming_the_field(tmp_path, capsys, what, file_text,
                                                       arguments, message):
    out = tmp_path / "out"
    arguments = [a.replace("{out}", str(out)) for a in arguments]
    argv = ["simulate", "--json", str(out / "r.json"), "--record", str(out / "r.html"),
            "--plots", str(out), *arguments]
    if file_text is not None:
        (tmp_path / "bad.yaml").write_text(file_text)
        argv += ["--scenario-file", str(tmp_path / "bad.yaml")]
    assert status_of(argv) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert message in lines[-1], lines
    assert len(lines) == 1 or lines[0].startswith("usage:"), lines      # argparse's usage
    assert not out.exists()


def status_of(argv):
    """The exit status of the command line ``argv`` (argparse exits; main returns)."""
    try:
        return cli.main(argv)
    except SystemExit as exit:
        return exit.code


def test_an_output_that_cannot_be_written_is_refused_before_the_run(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    for option, path in (("--json", blocker / "r.json"), ("--plots", blocker),
                         ("--record", tmp_path)):
        status = status_of(["simulate", option, str(path), "--record" if option != "--record"
                            else "--json", str(tmp_path / "other" / "x.out")])
        assert status == 2
        line = capsys.readouterr().err.strip()
        assert line.startswith(f"drake-grasp simulate: error: {option}: "), line
    assert not (tmp_path / "other").exists()


def test_plan_refuses_a_style_given_twice_in_one_line(capsys):
    assert status_of(["plan", "--object", "box", "--style", "3", "3"]) == 2
    assert capsys.readouterr().err.strip().endswith(
        "styles must be distinct styles from 1, 2, 3; got (3, 3)")


def test_plan_refuses_a_nan_friction_in_one_line(capsys):
    assert status_of(["plan", "--object", "box", "--friction", "nan"]) == 2
    assert capsys.readouterr().err.strip().endswith(
        "argument --friction: must be a number in [0, 2]; got nan")


@pytest.fixture
def failing_step(monkeypatch):
    """The phase machine raises at t > 0.5 s, as a Drake error or assertion would."""
    step = phases.GraspPhases.step

    def failing(self, state, time, *args):
        if time > 0.5:
            raise failing.error
        return step(self, state, time, *args)
    monkeypatch.setattr(phases.GraspPhases, "step", failing)
    return failing


@pytest.mark.parametrize("error", [RuntimeError("solver diverged"),
                                   SystemExit("Failure at x.cc:1 in f(): condition failed.")])
def test_a_run_that_drake_stops_keeps_its_log_and_says_where(failing_step, error):
    failing_step.error = error
    result = run_grasp(scenario=load_scenario(text="duration: 2.0"), progress=None)
    assert not result.completed and not result.held and result.reason == "failed"
    assert result.failure.startswith("Drake stopped the run in the approach phase at t = 0.5")
    assert str(error) in result.failure
    assert 0.5 <= result.sim_time_s < 0.6
    assert result.logs["epsilon"][-1, 0] <= 0.52 and len(result.logs["epsilon"]) > 40
    data = json.loads(json.dumps(result.to_dict(), allow_nan=False))
    assert data["completed"] is False and data["reason"] == "failed"


def test_the_command_line_writes_the_partial_result_and_exits_1(failing_step, tmp_path,
                                                                  capsys):
    failing_step.error = RuntimeError("solver diverged")
    status = cli.main(["simulate", "--duration", "2", "--json", str(tmp_path / "r.json")])
    assert status == 1
    assert capsys.readouterr().err.strip().splitlines() == [
        "drake-grasp simulate: error: Drake stopped the run in the approach phase at t = "
        "0.510 s: solver diverged"]
    data = json.loads((tmp_path / "r.json").read_text())
    assert data["completed"] is False and data["failure"].endswith("solver diverged")


def test_simulate_styles_restrict_the_lookup(tmp_path, capsys):
    """--styles sets lookup.styles (the catalogue is built with them); the printed
    scenario loads back with them."""
    assert cli.main(["simulate", "--styles", "3", "1", "--print-scenario"]) == 0
    printed = tmp_path / "printed.yaml"
    printed.write_text(capsys.readouterr().out)
    assert load_scenario(filename=printed).lookup.styles == [3, 1]
