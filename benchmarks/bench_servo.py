"""The receding-horizon servo of issue 18, as four sweeps (benchmarks/sweeps/):
``servo_moves`` (the default scenario with the object moved once during the approach,
ten moves, the horizon against the straight screw), ``servo_moves_nearest`` (the same
with the nearest target of any style, a fingertip grasp), ``servo_conveyor`` (the cylinder at
ten places on a conveyor at 3 cm/s, with the motion filter's prediction and without) and
``servo_standard`` (the easy protocol, every library object at ten places, the horizon
against the straight screw in the same run).

Each sweep's trials and summary go to benchmarks/results/servo/<sweep>/; the targets and
the comparisons, of every sweep with results there (``--sweeps`` picks which run), to
benchmarks/results/servo.json.
Targets: the moves (each set) held 10/10 with nothing but the fingertips touching the object before
the grasp (the plant's contact results, every control period); the conveyor held at
least 9/10 with prediction (the figure without beside it); a solve's wall time at most
3 ms median and 10 ms p95; on the easy protocol the horizon's held count and median
real-time factor no worse than the straight screw's.
"""

import sys
from pathlib import Path

import numpy as np
from report import by, run_sweeps, sweep_arguments, write_report

from drake_grasp.sweep import make_executor
from drake_grasp.sweep.store import TrialStore

HERE = Path(__file__).parent
SWEEPS = ("servo_moves", "servo_moves_nearest", "servo_conveyor", "servo_standard")
RESULTS = HERE / "results" / "servo.json"


def group(rows: list[dict]) -> dict:
    """Held, the trials touched before the grasp (by anything but a fingertip), the
    reasons of the rest, the medians of the real-time factor, the time to the grasp (and
    its maximum), the pose error at the grasp and the solves, and the hand's largest
    push before the grasp."""
    ran = [r for r in rows if r["outcome"] in ("held", "not held")]
    solves = [r["servo"] for r in ran if r.get("servo")]

    def median(values):
        return float(np.median(values)) if len(values) else None

    return {
        "trials": len(rows), "held": sum(r["outcome"] == "held" for r in rows),
        "touched_before_grasp": sum(bool(r.get("contacts_before_grasp")) for r in ran),
        "contacts_before_grasp": {r["name"]: r["contacts_before_grasp"] for r in ran
                                  if r.get("contacts_before_grasp")},
        "reasons": {reason: sum(r.get("reason") == reason for r in rows)
                    for reason in sorted({r.get("reason") for r in rows
                                          if r["outcome"] != "held"})},
        "real_time_factor_median": median([r["real_time_factor"] for r in ran]),
        "grasp_time_s_median": median([r["grasp_time_s"] for r in ran
                                       if r.get("grasp_time_s") is not None]),
        "grasp_time_s_max": max((r["grasp_time_s"] for r in ran
                                 if r.get("grasp_time_s") is not None), default=None),
        "pose_error_mm_median": median([r["pose_error_mm"] for r in ran
                                        if r.get("pose_error_mm") is not None]),
        "hand_force_before_grasp_n_max": max((r["hand_force_before_grasp_n"] for r in ran),
                                             default=None),
        "solve_ms_median_of_medians": median([s["median_ms"] for s in solves]),
        "solve_ms_median_of_p95": median([s["p95_ms"] for s in solves]),
        "solve_ms_max_p95": max((s["p95_ms"] for s in solves), default=None),
        "solves": sum(s["solves"] for s in solves),
        "failed_solves": sum(s["failed"] for s in solves),
    }


def main(argv=None):
    args = sweep_arguments(__doc__.splitlines()[0], SWEEPS, argv)
    executor = make_executor("process", args.workers)
    run_sweeps(args.sweeps, HERE / "sweeps", RESULTS.with_suffix(""), executor,
               "Servo", args.resume)
    groups, targets = {}, []
    for name in SWEEPS:
        folder = RESULTS.with_suffix("") / name
        if not (folder / "summary.json").is_file():
            continue
        rows = list(TrialStore(folder).latest().values())
        path = "prediction.predict" if name == "servo_conveyor" else "servo.planner"
        groups[name] = {k: group(v) for k, v in by(rows, path).items()}
    for name, what in (("servo_moves", "moves"), ("servo_moves_nearest", "moves, nearest")):
        moves = groups.get(name, {}).get("horizon")
        if moves:
            clean = moves["trials"] - moves["touched_before_grasp"]
            targets.append((f"{what}: held", "10/10", f"{moves['held']}/{moves['trials']}",
                            moves["held"] == moves["trials"] == 10))
            targets.append((f"{what}: only fingertips touch before the grasp", "10/10",
                            f"{clean}/{moves['trials']}", clean == moves["trials"] == 10))
    conveyor = groups.get("servo_conveyor", {}).get("True")
    if conveyor:
        targets.append(("conveyor 3 cm/s: held, with prediction", ">= 9/10",
                        f"{conveyor['held']}/{conveyor['trials']}", conveyor["held"] >= 9))
    pooled = [g for sweep in groups.values() for key, g in sweep.items()
              if key in ("horizon", "True", "False") and g["solve_ms_median_of_medians"]]
    if pooled:
        median = float(np.median([g["solve_ms_median_of_medians"] for g in pooled]))
        worst = max(g["solve_ms_max_p95"] for g in pooled)
        typical = float(np.median([g["solve_ms_median_of_p95"] for g in pooled]))
        targets.append(("solve: median (ms)", "<= 3", f"{median:.2f}", median <= 3.0))
        targets.append(("solve: p95 (ms, the trials' median; worst trial beside)", "<= 10",
                        f"{typical:.2f} ({worst:.2f})", typical <= 10.0))
    standard = groups.get("servo_standard", {})
    if "horizon" in standard and "straight" in standard:
        h, s = standard["horizon"], standard["straight"]
        targets.append(("easy protocol: held, horizon vs straight", ">= straight's",
                        f"{h['held']}/{h['trials']} vs {s['held']}/{s['trials']}",
                        h["held"] >= s["held"]))
        ratio = h["real_time_factor_median"] / s["real_time_factor_median"]
        targets.append(("easy protocol: real-time factor, horizon / straight (medians)",
                        ">= 1", f"{ratio:.2f}", ratio >= 1.0))
    print(f"\n{'sweep':<16}{'group':<10}{'held':<8}{'touched':<9}{'rtf':<7}{'grasp s':<9}"
          f"{'solve ms':<10}reasons")
    for name, sweep in groups.items():
        for key, g in sweep.items():
            solve = g["solve_ms_median_of_medians"]
            rtf, grasp = g["real_time_factor_median"], g["grasp_time_s_median"]
            print(f"{name:<16}{key:<10}{g['held']}/{g['trials']:<5}"
                  f"{g['touched_before_grasp']:<9}{'-' if rtf is None else f'{rtf:.2f}':<7}"
                  f"{'-' if grasp is None else f'{grasp:.2f}':<9}"
                  f"{'-' if solve is None else f'{solve:.2f}':<10}{g['reasons']}")
    print(f"\n{'target':<62}{'goal':<15}{'measured':<18}result")
    for what, goal, measured, met in targets:
        print(f"{what:<62}{goal:<15}{measured:<18}{'met' if met else 'MISSED'}")
    return write_report(RESULTS, "servo", targets, groups=groups,
                        workers=getattr(executor, "workers", None))


if __name__ == "__main__":
    sys.exit(main())
