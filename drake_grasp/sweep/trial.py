"""One trial of a sweep: plain data in, plain data out, whatever happens inside.

``run_trial(config)`` builds the trial's scenario and its diagram in the process it runs
in, simulates it with a wall-time limit, and returns a record (strict JSON data). A
scenario it cannot run, an error, or a time-out become a record with an ``outcome`` and a
``reason``; nothing is raised into the sweep. The same config gives the same record, but
for the wall times.
"""

import copy
import time
import traceback
from dataclasses import replace
from typing import Any

import yaml
from pydrake.common.yaml import yaml_load_typed

from ..config import ConfigError, ObjectConfig, Scenario, load_scenario
from ..strict_yaml import check_types
from .definition import OBJECT_FIELDS

#: What a trial's ``outcome`` can be.
OUTCOMES = ("held", "not held", "refused", "error")


def _nested(overrides: dict[str, Any]) -> dict[str, Any]:
    """{"object.friction": 0.5} → {"object": {"friction": 0.5}}."""
    nested: dict[str, Any] = {}
    for path, value in overrides.items():
        *parents, name = path.split(".")
        node = nested
        for parent in parents:
            node = node.setdefault(parent, {})
            if not isinstance(node, dict):
                raise ConfigError(f"sweep: {path} sets a field inside a value")
        node[name] = value
    return nested


def _object(entry: Any) -> ObjectConfig:
    """The object config of a sweep's object entry: a library kind, or a mapping of
    ``object:`` fields (a shape that replaces the base scenario's whole)."""
    if isinstance(entry, str):
        entry = {"kind": entry}
    entry = {k: v for k, v in entry.items() if k != "name"}     # a label, not a field
    scenario = load_scenario(text=yaml.safe_dump({"object": entry}))
    return scenario.object


def trial_scenario(config: dict[str, Any]) -> Scenario:
    """The scenario of a trial config: the base, the object's shape, the overrides, the
    object's random place.

    Raises
    ------
    ConfigError
        Naming the field.
    """
    scenario = load_scenario(config.get("scenario"), filename=config.get("scenario_file"),
                             text=config.get("scenario_text") or "")
    if config.get("object") is not None:              # the shape whole, the rest the base's
        shape = _object(config["object"])
        scenario.object = replace(scenario.object, **{
            name: getattr(shape, name) for name in OBJECT_FIELDS if name != "name"})
    overrides = _nested(config.get("overrides") or {})
    if overrides:
        check_types(overrides, Scenario, "")
        scenario = yaml_load_typed(schema=Scenario, data=yaml.safe_dump(overrides),
                                   defaults=copy.deepcopy(scenario))
    if config.get("seed") is not None:
        scenario = scenario.placed_at_random(int(config["seed"]))
    return scenario.check()


def run_trial(config: dict[str, Any]) -> dict[str, Any]:
    """Run one trial; returns its record: the config, the ``outcome`` (one of
    :data:`OUTCOMES`), the ``reason`` when not held, the grasp's figures, and timings.

    A scenario the checks refuse (a :class:`ConfigError`: a bad value, an object out of
    view, no feasible target) is "refused"; anything else raised, pydrake's assertions
    (SystemExit) included, is an "error" with its traceback. Only Ctrl-C passes through.
    """
    from ..run import run_grasp

    start = time.perf_counter()
    record: dict[str, Any] = {"key": config.get("key"), "name": config.get("name"),
                              "object": config.get("label"), "config": config}
    try:
        scenario = trial_scenario(config)
        result = run_grasp(scenario=scenario, progress=None,
                           max_wall_time=config.get("timeout"))
        record.update(
            outcome="held" if result.held else "not held", reason=result.reason,
            why=result.why, completed=result.completed, failure=result.failure,
            style=result.style, notes=result.notes,
            position=scenario.object.position, yaw=scenario.object.yaw,
            pose_error_mm=result.pose_error_mm, pose_error_deg=result.pose_error_deg,
            lift_m=result.lift_m, slip_m=result.slip_m, sim_time_s=result.sim_time_s,
            run_wall_time_s=result.wall_time_s, real_time_factor=result.real_time_factor,
            phase=result.phase, hold_test=result.hold_test, grasp_time_s=result.grasp_time_s,
            peak_hand_force_n=result.peak_hand_force_n,
            hand_force_before_grasp_n=result.hand_force_before_grasp_n,
            first_touch_s=result.first_touch_s,
            contacts_before_grasp=result.contacts_before_grasp, servo=result.servo)
    except ConfigError as error:                  # no feasible target, out of view, ...
        record.update(outcome="refused", reason="refused", why=str(error).splitlines()[0])
    except KeyboardInterrupt:
        raise
    except BaseException as error:                # a bug, or a Drake assertion
        record.update(outcome="error", reason="error",
                      why=f"{type(error).__name__}: {error}".splitlines()[0],
                      traceback=traceback.format_exc())
    record["wall_time_s"] = time.perf_counter() - start
    return record


__all__ = ["run_trial", "trial_scenario", "OUTCOMES"]
