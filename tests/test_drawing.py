"""The picture of a diagram: its layout rules, and the closed loop's named connections."""

import subprocess
import sys

from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, Integrator

from drake_grasp.closed_loop import build_closed_loop
from drake_grasp.config import load_scenario
from drake_grasp.drawing import columns, connections, draw_diagram


def test_columns_follow_the_longest_path_and_mark_feedback():
    names = ["plant", "a", "b", "c"]
    edges = [("plant", "y", "a", "u"), ("a", "y", "b", "u"), ("plant", "y", "b", "v"),
             ("b", "y", "c", "u"), ("c", "y", "plant", "u")]
    column, feedback = columns(names, edges, "plant")
    assert column == {"plant": 0, "a": 1, "b": 2, "c": 3}
    assert feedback == {4}                                   # c → plant closes the loop


def test_a_small_loop_is_drawn(tmp_path):
    builder = DiagramBuilder()
    adder = builder.AddNamedSystem("adder", Adder(2, 1))
    integrator = builder.AddNamedSystem("integrator", Integrator(1))
    builder.Connect(adder.get_output_port(), integrator.get_input_port())
    builder.Connect(integrator.get_output_port(), adder.get_input_port(0))
    builder.ExportInput(adder.get_input_port(1))
    diagram = builder.Build()
    edges, hidden = connections(diagram)
    assert edges == [("adder", "sum", "integrator", "u0"), ("integrator", "y0", "adder", "u0")]
    assert hidden == 0
    path = draw_diagram(diagram, tmp_path / "loop.svg", root="adder")
    assert path.read_text().startswith("<?xml")


def test_every_system_and_connection_of_the_closed_loop_is_named():
    loop = build_closed_loop(load_scenario("default"))
    names = [system.get_name() for system in loop.diagram.GetSystems()]
    assert all("@" not in name for name in names), names   # no default "Type@address"
    assert len(set(names)) == len(names)
    edges, hidden = connections(loop.diagram)
    assert hidden == len(loop.loggers)
    wanted = {("pose_estimator", "X_WO", "hand_estimator", "X_WO"),
              ("hand_estimator", "X_WO_relative", "object_motion", "X_WO"),
              ("object_motion", "X_WO", "target_lookup", "X_WO"),
              ("object_motion", "X_WO", "sequencer", "X_WO"),
              ("object_motion", "velocity", "sequencer", "object_velocity"),
              ("palm_pose", "X_WH", "hand_estimator", "X_WH_measured"),
              ("hand_joints", "y0", "hand_estimator", "joints"),
              ("motor_angles", "y0", "finger_controller", "q_actual"),
              ("target_lookup", "q_target", "finger_controller", "q_target"),
              ("target_lookup", "q_preshape", "finger_controller", "q_preshape"),
              ("target_lookup", "epsilon", "finger_controller", "epsilon"),
              ("sequencer", "latched", "finger_controller", "latched"),
              ("sequencer", "wrist_desired_state", "plant", "wrist_desired_state")}
    assert wanted <= set(edges)
    # One signal, one name: every connection between two of our systems joins ports of
    # the same name (the plant's and the sensors' own names aside).
    ours = {"pose_estimator", "target_lookup", "sequencer", "finger_controller", "palm_pose"}
    assert all(out == into for source, out, destination, into in edges
               if source in ours and destination in ours), edges


def test_the_diagram_command_refuses_a_bad_suffix(tmp_path):
    result = subprocess.run([sys.executable, "-m", "drake_grasp.cli", "diagram", "--output",
                             str(tmp_path / "d.pdf")], capture_output=True, text=True,
                            timeout=300)
    assert result.returncode == 2
    assert result.stderr.strip() == (f"drake-grasp diagram: error: --output must end in .svg "
                                     f"or .png; got '{tmp_path / 'd.pdf'}'")


def test_the_committed_diagram_is_the_closed_loop_as_built():
    """docs/diagram.dot (and the picture beside it, drawn by the same command) names the
    systems and ports the closed loop has now: rerun `drake-grasp diagram` when they
    change."""
    import re
    from pathlib import Path

    def names(text):
        return (set(re.findall(r"name=(\w+)", text)),
                set(re.findall(r'PORT="\w+" BORDER="1" >(?:<FONT COLOR="grey">)?(\w+)', text)))

    committed = (Path(__file__).parents[1] / "docs" / "diagram.dot").read_text()
    fresh = build_closed_loop(load_scenario("default")).diagram.GetGraphvizString()
    assert names(committed) == names(fresh)
    svg = (Path(__file__).parents[1] / "docs" / "diagram.svg").read_text()
    assert "build_closed_loop (default)" in svg


def test_with_the_hand_measured_the_object_estimate_goes_to_the_motion_filter_as_it_is():
    loop = build_closed_loop(load_scenario(text="hand_pose: measured"))
    edges, _ = connections(loop.diagram)
    assert ("pose_estimator", "X_WO", "object_motion", "X_WO") in edges
    assert "hand_estimator" not in {system.get_name() for system in loop.diagram.GetSystems()}
