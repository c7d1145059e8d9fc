"""Where a closed-loop grasp's wall time goes: one run of a scenario for each
segmentation, every system's callbacks and every camera render timed
(:class:`drake_grasp.systems.callbacks.CallbackTimes`), the rest of the simulator's time
(Drake's C++: the plant, its contact, the framework) beside them.

Prints a table (wall seconds per simulated second, and the share of the run) and writes
benchmarks/results/loop_profile.json. Issue 20's profile; its targets (a real-time
factor of at least 1.0 with label masks and 0.7 with colour masks) are the closed-loop
benchmark's medians, not this single run's.
"""

import argparse
import sys
from pathlib import Path

from report import write_report

from drake_grasp.config import load_scenario
from drake_grasp.run import ADVANCE, run_grasp
from drake_grasp.systems.callbacks import CallbackTimes

RESULTS = Path(__file__).parent / "results" / "loop_profile.json"

#: Rows of the table: a name's first match, in this order, takes its time.
ROWS = (
    ("rendering: colour images", ("render: colour",)),
    ("rendering: label images", ("render: label",)),
    ("object estimator (segmentation, fit)", ("CgaPoseEstimator.",)),
    ("hand estimator", ("CgaHandEstimator.",)),
    ("sequencer and horizon servo", ("GraspSequencer.",)),
    ("target lookup (ε, the choice)", ("GraspTargetLookup.",)),
    ("finger controller (eq. 59, eq. 40)", ("ExponentialBlendController.",)),
    ("motion filter", ("ObjectMotion.",)),
    ("contact record", ("ObjectContacts.",)),
    ("other Python systems", ("",)),
)


def profile(scenario_name, segmentation, text, estimator=""):
    """One run: {row: wall seconds}, the simulated and the wall time, and the result."""
    scenario = load_scenario(scenario_name, text=f"{{estimator: {{segmentation: {segmentation}"
                                                 + (f", {estimator}" if estimator else "")
                                                 + "}" + (f", {text}" if text else "") + "}")
    with CallbackTimes() as times:
        result = run_grasp(scenario=scenario, progress=None)
    rows = {name: 0.0 for name, _ in ROWS}
    for name, seconds in times.seconds.items():
        if name == ADVANCE:
            continue
        row = next(row for row, prefixes in ROWS if any(name.startswith(p) for p in prefixes))
        rows[row] += seconds
    rows["Drake's C++ (plant, contact, framework)"] = times.seconds[ADVANCE]
    wall = result.wall_time_s
    rows["run_grasp's checks and logs"] = wall - sum(rows.values())
    return rows, result


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="default")
    parser.add_argument("--segmentations", nargs="+", default=["label", "color"],
                        choices=["label", "color"])
    parser.add_argument("--scenario-text", default="",
                        help="more overrides, e.g. 'rig: {rate: 10}'")
    parser.add_argument("--estimator", default="",
                        help="more estimator fields, e.g. 'tracker: outline'")
    parser.add_argument("--output", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    runs = {}
    for segmentation in args.segmentations:
        print(f"bench_loop_profile: {args.scenario}, {segmentation} masks ...", flush=True)
        rows, result = profile(args.scenario, segmentation, args.scenario_text, args.estimator)
        runs[segmentation] = {
            "simulated_s": result.sim_time_s, "wall_s": result.wall_time_s,
            "real_time_factor": result.real_time_factor, "held": result.held,
            "wall_s_per_simulated_s": {row: seconds / result.sim_time_s
                                       for row, seconds in rows.items()},
        }
    names = list(next(iter(runs.values()))["wall_s_per_simulated_s"])
    print(f"\n{'wall s per simulated s':<44}" + "".join(f"{s + ' masks':>22}" for s in runs))
    for name in names:
        cells = []
        for run in runs.values():
            value = run["wall_s_per_simulated_s"][name]
            cells.append(f"{value:8.3f} ({100 * value * run['real_time_factor']:4.1f}%)")
        print(f"{name:<44}" + "".join(f"{c:>22}" for c in cells))
    print(f"{'total (1 / real-time factor)':<44}"
          + "".join(f"{1 / run['real_time_factor']:>22.3f}" for run in runs.values()))
    return write_report(args.output, "loop_profile", [], scenario=args.scenario,
                        scenario_text=args.scenario_text, estimator=args.estimator, runs=runs)


if __name__ == "__main__":
    sys.exit(main())
