"""The robust protocol of issue 17, as four sweeps (benchmarks/sweeps/): ``robust``
(every library object at 20 places, random physics and calibration, colour masks on
noisy images, the hand estimated, the hold test), ``robust_nearest`` (the same protocol
at other places, the nearest target of any style taken rather than the palm first),
``rig_error`` (a 5 mm / 1° calibration error, the estimated hand against the measured
one) and ``finger_law`` (eq. 59 as the paper writes it against the pre-shape law).

Each sweep's trials and summary go to benchmarks/results/robust/<sweep>/; the targets and
the comparisons, of every sweep with results there (run now or before, ``--sweeps`` picks
which run), to benchmarks/results/robust.json.
Targets: held with the hold test passed in >= 95% of the robust sweep; >= 90% with the
rig error and the estimated hand (the measured hand's figure beside it); both finger laws
measured (held, time to grasp, peak contact force, contacts before the grasp).
"""

import json
import sys
from pathlib import Path

import numpy as np
from report import by, run_sweeps, sweep_arguments, write_report

from drake_grasp.sweep import make_executor
from drake_grasp.sweep.store import TrialStore

HERE = Path(__file__).parent
SWEEPS = ("robust", "robust_nearest", "rig_error", "finger_law")
RESULTS = HERE / "results" / "robust.json"


def records(folder: Path) -> list[dict]:
    """The last record of each trial of a sweep's folder."""
    return list(TrialStore(folder).latest().values())


def group(rows: list[dict]) -> dict:
    """Held rate and the figures of a group of trial records; medians and maxima over the
    trials that ran."""
    ran = [r for r in rows if r["outcome"] in ("held", "not held")]

    def stats(name):
        values = [r[name] for r in ran if r.get(name) is not None]
        return ({"median": float(np.median(values)), "max": float(np.max(values))}
                if values else None)

    touched = [r for r in ran if r.get("first_touch_s") is not None]
    return {"trials": len(rows), "held": sum(r["outcome"] == "held" for r in rows),
            "grasp_time_s": stats("grasp_time_s"),
            "peak_hand_force_n": stats("peak_hand_force_n"),
            "hand_force_before_grasp_n": stats("hand_force_before_grasp_n"),
            "touched_before_grasp": len(touched),
            "reasons": {reason: sum(r.get("reason") == reason for r in rows)
                        for reason in sorted({r.get("reason") for r in rows
                                              if r["outcome"] != "held"})}}


def main(argv=None):
    args = sweep_arguments(__doc__.splitlines()[0], SWEEPS, argv)
    executor = make_executor("process", args.workers)
    run_sweeps(args.sweeps, HERE / "sweeps", RESULTS.with_suffix(""), executor,
               "Robust protocol", args.resume)
    summaries, groups, targets = {}, {}, []
    for name in SWEEPS:
        folder = RESULTS.with_suffix("") / name
        if not (folder / "summary.json").is_file():
            continue
        summaries[name] = json.loads((folder / "summary.json").read_text())
        rows = records(folder)
        if name in ("robust", "robust_nearest"):
            groups[name] = {"all": group(rows), "objects": {
                obj: group([r for r in rows if r["object"] == obj])
                for obj in dict.fromkeys(r["object"] for r in rows)}}
            g = groups[name]["all"]
            if name == "robust":
                targets.append(("held with the hold test, robust sweep", ">= 95%",
                                f"{g['held']}/{g['trials']}", g["held"] >= 0.95 * g["trials"]))
        elif name == "rig_error":
            groups[name] = {k: group(v) for k, v in by(rows, "hand_pose").items()}
            for hand, goal in (("estimated", 0.9), ("measured", None)):
                g = groups[name].get(hand)
                if g is None:
                    continue
                targets.append((f"held, rig error 5 mm / 1°, {hand} hand",
                                "-" if goal is None else f">= {100 * goal:.0f}%",
                                f"{g['held']}/{g['trials']}",
                                None if goal is None else g["held"] >= goal * g["trials"]))
        else:
            groups[name] = {k: group(v) for k, v in by(rows, "fingers.law").items()}
    if "robust" not in summaries:
        print("no results of the robust sweep: its target (>= 95% held) is not reported")
    print(f"\n{'target':<50}{'goal':<10}{'measured':<10}result")
    for what, goal, measured, met in targets:
        print(f"{what:<50}{goal:<10}{measured:<10}"
              f"{'-' if met is None else 'met' if met else 'MISSED'}")
    if "finger_law" in groups:
        def show(stats, name, fmt):
            return "-" if stats[name] is None else format(stats[name]["median"], fmt)

        print(f"\n{'law':<10}{'held':<8}{'grasp s':<10}{'peak N':<10}{'touched before':<16}"
              "push before N (median)")
        for law, g in groups["finger_law"].items():
            print(f"{law:<10}{g['held']}/{g['trials']:<5}{show(g, 'grasp_time_s', '.2f'):<10}"
                  f"{show(g, 'peak_hand_force_n', '.1f'):<10}{g['touched_before_grasp']:<16}"
                  f"{show(g, 'hand_force_before_grasp_n', '.2f')}")
    kept = [t for t in targets if t[3] is not None]
    return write_report(RESULTS, "robust", kept, groups=groups,
                        measured_hand=[t for t in targets if t[3] is None],
                        summaries=summaries, workers=getattr(executor, "workers", None))


if __name__ == "__main__":
    sys.exit(main())
