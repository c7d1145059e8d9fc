"""The outcome of one grasp (:class:`GraspResult`), how it is judged, and its JSON.

A grasp is held when the hold phase has completed, the object's origin stands at least
``HELD_LIFT`` of the sequencer's ``lift_height`` above where it stood (8 cm of the default
10), and its centre (of its bounding box) moved less than ``HELD_SLIP`` relative to the
palm at every sample (0.1 s) of the hold. A grasp that is
not held says why (:data:`REASONS`). The JSON is strict (no NaN or Infinity: a value that
does not exist is null, and a field says why), records the resolved scenario and the
versions, and names the columns of every log with their units.
"""

import json
import math
from dataclasses import asdict, dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .config import Scenario
from .policy import Phase

#: The fraction of the commanded lift, and the largest slip (m) against the palm, of a
#: held object.
HELD_LIFT = 0.8
HELD_SLIP = 0.01
#: The object fell off the table when its centre went this far (m) below the table's top
#: (an object on the table, standing or lying, has its centre above it); it was knocked
#: over when its axis z turned this far (rad) before the grasp latched.
FALLEN = 0.01
KNOCKED_OVER = math.radians(30.0)
#: A contact force (N) of the hand on the object above this counts as a touch.
CONTACT_FORCE = 0.1

#: Why a grasp was not held, in the order they are tested.
REASONS = {
    "timed out": "the run took longer than its wall-time limit",
    "failed": "the simulation stopped on an error",
    "fell off the table": "the object fell off the table",
    "never found": "the estimator never trusted a pose of the object",
    "knocked over": "the object was knocked over before the grasp",
    "not reached": "the hand did not reach its target within the duration",
    "not done": "the lift or the hold did not end within the duration",
    "dropped": "the object was not lifted with the hand",
    "slipped": "the object moved against the palm during the hold",
    "failed the hold test": "the object moved or turned too far against the palm under "
                            "the hold test's forces",
}

#: The columns of each log, with their units.
LOG_COLUMNS = {
    "epsilon": ["time (s)", "hand pose error ε (eq. 59)"],
    "q_actual": ["time (s)", "spread (rad)", "inner 1 (rad)", "inner 2 (rad)",
                 "inner 3 (rad)"],
    "q_blend": ["time (s)", "α_d spread (rad)", "α_d inner 1 (rad)", "α_d inner 2 (rad)",
                "α_d inner 3 (rad)"],
    "q_target": ["time (s)", "α_t spread (rad)", "α_t inner 1 (rad)", "α_t inner 2 (rad)",
                 "α_t inner 3 (rad)"],
    "phase": ["time (s)", "phase"],
    "found": ["time (s)", "estimate found (0 or 1)"],
    "hand_found": ["time (s)", "hand estimate found (0 or 1)"],
    "broken": ["time (s)", "finger 1 broken away (0 or 1)", "finger 2 broken away (0 or 1)",
               "finger 3 broken away (0 or 1)"],
    "pose_error": ["time (s)", "position error (mm)", "orientation error (deg)"],
    "object_position": ["time (s)", "true centre x (m)", "true centre y (m)",
                        "true centre z (m)", "estimated centre x (m)", "estimated centre y (m)",
                        "estimated centre z (m)"],
    "contact_force": ["time (s)", "contact force on the object (N)",
                      "of which from the hand (N)"],
    "servo": ["time (s)", "horizon solve time (s)", "solver succeeded (0 or 1)",
              "largest keep-out slack (m)"],
    "finger_goal": ["time (s)", "horizon's spread (rad)", "horizon's inner 1 (rad)",
                    "horizon's inner 2 (rad)", "horizon's inner 3 (rad)"],
    "motion": ["time (s)"] + [f"filter {name}" for name in (
        "x (m)", "y (m)", "z (m)", "θx (rad)", "θy (rad)", "θz (rad)", "vx (m/s)", "vy (m/s)",
        "vz (m/s)", "ωx (rad/s)", "ωy (rad/s)", "ωz (rad/s)")],
    "motion_variance": ["time (s)"] + [f"variance of filter state {k}" for k in range(12)],
}


@dataclass
class GraspResult:
    """The outcome of one grasp.

    Attributes
    ----------
    held : bool
    reason : str
        Why it was not held (a key of :data:`REASONS`); "" when held.
    why : str
        The reason in a sentence, with its figures.
    completed : bool
        False if the simulation stopped on an error (``failure``).
    failure : str
        The error, with the phase and the simulated time it stopped at; "" if none.
    style : int or None
        The style of the chosen target; None if the object was never found.
    pose_error_mm, pose_error_deg : float or None
        The error of the object's pose the controllers used at the grasp (the last
        estimate found before the close: with ``hand_pose: estimated``, the estimate
        relative to the seen hand, placed on the measured one), against the true pose;
        None if there is none (``notes`` says why).
    lift_m : float
        How far the object's origin ended above where it stood (with a hold test: at
        the end of the hold, before the test).
    slip_m : float or None
        The largest movement of the object's centre against the palm during the hold;
        None if the hold never started.
    notes : dict of field → str
        Why a field is None (``style``, ``pose_error_mm``, ``slip_m``).
    contact_force_n : float
        The total contact force on the object at the end.
    sim_time_s, wall_time_s, real_time_factor : float
    phase : str
        The last phase (:class:`~drake_grasp.policy.Phase`'s label).
    scenario : Scenario
        The resolved scenario the run simulated.
    obj : dict
        The object it simulated: its name, dimensions and symmetry kind.
    grasp_time_s : float or None
        When the grasp latched (the close phase began); None if it never did.
    peak_hand_force_n : float
        The largest contact force of the hand on the object at any sample (0.1 s).
    hand_force_before_grasp_n : float
        The largest contact force of the hand on the object before the grasp latched:
        what the hand pushed the object with on its way (0 if it never touched it).
    first_touch_s : float or None
        When the hand first touched the object before the grasp (a force above
        :data:`CONTACT_FORCE`); None if it did not.
    contacts_before_grasp : list of dict
        Every contact of the object before the grasp latched with anything but the
        table and a fingertip (:class:`~drake_grasp.systems.ObjectContacts`, every control
        period): its geometry and body, when it began (``first_s``), its peak force
        (``peak_n``) and the phase then; empty when there was none.
    servo : dict or None
        The receding-horizon servo's solves: how many, their wall time's median, p95
        and maximum (ms), how many failed, and the largest keep-out slack (mm); None
        when the scenario's servo is the straight screw or nothing was solved.
    hold_test : dict or None
        The hold test's outcome (:meth:`~drake_grasp.hold_test.HoldTestRecord.summary`:
        passed, worst_slip_m, worst_turn_rad, complete, per_direction); None when the
        scenario has no hold test or it was never reached (``notes`` says which).
    logs : dict of name → (n, k) arrays
        Time series, time first; their columns are :data:`LOG_COLUMNS` (the object's
        positions are those of its symmetry centre, which every equivalent pose
        shares). ``phase`` holds :class:`~drake_grasp.policy.Phase` values (names in the
        JSON); NaN where a value does not exist (the estimate while none is found; null
        in the JSON, as :data:`LOG_NULLS` says).
    """

    held: bool
    reason: str
    why: str
    completed: bool
    failure: str
    style: int | None
    pose_error_mm: float | None
    pose_error_deg: float | None
    lift_m: float
    slip_m: float | None
    notes: dict[str, str]
    contact_force_n: float
    sim_time_s: float
    wall_time_s: float
    real_time_factor: float
    phase: str
    scenario: Scenario | None = field(default=None, repr=False)
    obj: dict[str, Any] = field(default_factory=dict)
    logs: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    hold_test: dict[str, Any] | None = None
    grasp_time_s: float | None = None
    peak_hand_force_n: float = 0.0
    hand_force_before_grasp_n: float = 0.0
    first_touch_s: float | None = None
    contacts_before_grasp: list[dict[str, Any]] = field(default_factory=list)
    servo: dict[str, Any] | None = None

    def to_dict(self, scenario_name: str | None = None) -> dict[str, Any]:
        """The result as strict JSON data: its fields, the scenario (and its name, if
        given), the versions, and the logs (``{"columns": [...], "data": [[...], ...]}``
        each, with :data:`LOG_NULLS`)."""
        data = {k: v for k, v in asdict(self).items() if k not in ("logs", "scenario")}
        data["versions"] = {"drake_grasp": metadata.version("drake-grasp"),
                            "drake": metadata.version("drake")}
        data["scenario_name"] = scenario_name
        data["scenario"] = (None if self.scenario is None
                            else yaml.safe_load(self.scenario.to_yaml()))
        logs = {}
        for name, values in self.logs.items():
            rows = np.asarray(values).tolist()
            if name == "phase":
                rows = [[t, Phase(int(p)).label] for t, p in rows]
            logs[name] = {"columns": LOG_COLUMNS.get(name, []), "data": rows}
        data["logs"] = logs
        data["log_nulls"] = LOG_NULLS
        return strict(data)

    def to_json(self, path: str | Path, scenario_name: str | None = None) -> None:
        """Write :meth:`to_dict` as strict JSON (no NaN, no Infinity) to ``path``."""
        text = json.dumps(self.to_dict(scenario_name), indent=1, allow_nan=False,
                          ensure_ascii=False)
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(text + "\n")


#: What a null in a log means.
LOG_NULLS = {"object_position": "the estimate: no trusted estimate at that time",
             "servo": "no horizon was solved in that tick (waiting, or latched)",
             "finger_goal": "the horizon did not plan the fingers in that tick (no solve, "
                            "or the fingers not its unknowns)",
             "epsilon": "ε is not finite (the hand infinitely far from the target)"}


def strict(value: Any) -> Any:
    """``value`` with every NaN and infinity, however deep in lists and dicts, as None:
    data that strict JSON takes."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: strict(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [strict(v) for v in value]
    return value


def judge(*, phase: Phase, completed: bool, ever_found: bool, lift: float,
          slip: float | None, fallen: float, tilt: float, lift_height: float = 0.1,
          timed_out: bool = False,
          hold_test: dict[str, Any] | None = None) -> tuple[bool, str, str]:
    """(held, reason, why) of a grasp: held as the module says (whatever happened before
    the grasp) and, when the scenario has one, the hold test passed; else the first of
    :data:`REASONS` that applies.

    Parameters
    ----------
    phase : Phase
        The last phase.
    completed : bool
        Whether the simulation ran to its end.
    timed_out : bool
        Whether it was stopped for taking longer than its wall-time limit.
    ever_found : bool
        Whether the estimator ever trusted a pose.
    lift : float
        The object's origin at the end above where it stood (m).
    lift_height : float
        The lift the sequencer commanded (m): a held object rose ``HELD_LIFT`` of it.
    slip : float or None
        The largest slip (m) during the hold; None if it never started.
    fallen : float
        The deepest the object's centre went below the table's top (m; 0 if never).
    tilt : float
        The largest turn (rad) of the object's z axis before the grasp latched.
    hold_test : dict, optional
        The hold test's summary (``passed``, ``worst_slip_m``, ``worst_turn_rad``), for a
        scenario that has one.
    """
    required = HELD_LIFT * lift_height
    passed_test = hold_test is None or hold_test["passed"]
    if (completed and phase == Phase.DONE and lift >= required and slip is not None
            and slip < HELD_SLIP and passed_test):
        return True, "", "held"
    if timed_out:
        return False, "timed out", REASONS["timed out"]
    if not completed:
        return False, "failed", REASONS["failed"]
    if fallen > FALLEN:
        return False, "fell off the table", (f"the object fell off the table: its centre "
                                             f"went {fallen:.2f} m below the table's top")
    if not ever_found:
        return False, "never found", REASONS["never found"]
    if tilt > KNOCKED_OVER:
        return False, "knocked over", (f"the object turned {math.degrees(tilt):.0f}° from "
                                       "upright before the grasp")
    if phase < Phase.CLOSE:
        return False, "not reached", (f"{REASONS['not reached']} (it stopped in the "
                                      f"{phase.label} phase)")
    if phase < Phase.DONE:
        return False, "not done", f"{REASONS['not done']} (the {phase.label} phase)"
    if lift < required:
        return False, "dropped", (f"the object ended {100 * lift + 0.0:.1f} cm above where "
                                  f"it stood (held: at least {100 * required:.1f} cm)")
    if slip is None or slip >= HELD_SLIP:
        return False, "slipped", (f"the object moved {1000 * (slip or 0.0):.1f} mm against "
                                  f"the palm during the hold (held: less than "
                                  f"{1000 * HELD_SLIP:.0f} mm)")
    assert hold_test is not None                  # the only test left that fails
    if not hold_test.get("complete", True):
        return False, "failed the hold test", ("the hold test did not run through its six "
                                               "directions")
    return False, "failed the hold test", (
        f"under the hold test's forces the object moved up to "
        f"{1000 * hold_test['worst_slip_m']:.1f} mm and turned up to "
        f"{math.degrees(hold_test['worst_turn_rad']):.1f}° against the palm")


__all__ = ["GraspResult", "judge", "strict", "REASONS", "LOG_COLUMNS", "LOG_NULLS",
           "HELD_LIFT", "HELD_SLIP",
           "FALLEN", "KNOCKED_OVER", "CONTACT_FORCE"]
