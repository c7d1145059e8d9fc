"""Closed-loop grasps of every library object at seeded random places on the table.

For each object and each of --trials seeded random poses (a position within the rig's
view, a random yaw) the whole diagram runs (drake_grasp.run.run_grasp): success (held:
lifted at least 8 cm and moving less than 1 cm against the palm during the hold), the
chosen style, the pose-estimation error at the grasp, the time to grasp (simulated), the
wall time and the real-time factor.

Prints a table and writes benchmarks/results/grasp.json. Run with `make bench`.
Targets (issue 7): >= 90% success overall with label masks, >= 80% with colour masks;
real-time factor >= 0.5 with the cameras at 15 Hz.
"""

import argparse
import sys
from pathlib import Path

import numpy as np

from drake_grasp.config import ObjectConfig, Scenario
from drake_grasp.objects import GRASPABLE
from drake_grasp.perception import EstimatorConfig
from drake_grasp.run import run_grasp
from report import write_report

RESULTS = Path(__file__).parent / "results" / "grasp.json"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=10)
    parser.add_argument("--objects", nargs="+", default=list(GRASPABLE), choices=GRASPABLE)
    parser.add_argument("--segmentation", nargs="+", default=["label", "color"],
                        choices=["label", "color"])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--output", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    if args.trials < 1:
        parser.error("--trials must be positive")
    rows = []
    for segmentation in args.segmentation:
        rng = np.random.default_rng(args.seed)
        for kind in args.objects:
            for n in range(args.trials):
                scenario = Scenario(object=ObjectConfig(kind=kind), estimator=EstimatorConfig(
                    segmentation=segmentation)).placed_at_random(rng)
                try:
                    result = run_grasp(scenario=scenario, progress=None)
                    nan = float("nan")
                    row = {"held": result.held, "style": result.style or 0,
                           "pose_error_mm": (nan if result.pose_error_mm is None
                                             else result.pose_error_mm),
                           "pose_error_deg": (nan if result.pose_error_deg is None
                                              else result.pose_error_deg),
                           "sim_time_s": result.sim_time_s, "wall_time_s": result.wall_time_s,
                           "real_time_factor": result.real_time_factor,
                           "why": "" if result.held else f"{result.reason}: {result.why}"}
                except ValueError as error:     # no feasible target, out of view
                    row = {"held": False, "style": 0, "pose_error_mm": np.nan,
                           "pose_error_deg": np.nan, "sim_time_s": 0.0, "wall_time_s": 0.0,
                           "real_time_factor": np.nan, "why": str(error)[:80]}
                row.update(object=kind, trial=n, segmentation=segmentation,
                           position=scenario.object.position, yaw=scenario.object.yaw)
                rows.append(row)
                print(f"  {segmentation} {kind} {n + 1}/{args.trials}: "
                      f"{'held' if row['held'] else 'NOT held (' + row['why'] + ')'}",
                      flush=True)

    def rate(selected):
        return float(np.mean([r["held"] for r in selected])) if selected else float("nan")

    print(f"\n{'masks':<7}{'object':<10}{'held':>6}{'styles':>10}{'pose err mm/deg':>18}"
          f"{'sim s':>7}{'wall s':>8}{'RTF':>6}")
    summary = {}
    for segmentation in args.segmentation:
        for kind in args.objects + ["all"]:
            chosen = [r for r in rows if r["segmentation"] == segmentation
                      and (kind == "all" or r["object"] == kind)]
            ran = [r for r in chosen if r["wall_time_s"] > 0]
            styles = sorted({r["style"] for r in chosen if r["style"]})
            entry = {
                "success": rate(chosen), "styles": styles,
                "pose_error_mm": float(np.nanmedian([r["pose_error_mm"] for r in ran]))
                if ran else None,
                "pose_error_deg": float(np.nanmedian([r["pose_error_deg"] for r in ran]))
                if ran else None,
                "sim_time_s": float(np.median([r["sim_time_s"] for r in ran])) if ran else None,
                "wall_time_s": float(np.median([r["wall_time_s"] for r in ran])) if ran else None,
                "real_time_factor": float(np.median([r["real_time_factor"] for r in ran]))
                if ran else None,
            }
            summary[f"{segmentation}/{kind}"] = entry

            def show(value, fmt):
                return "-" if value is None or np.isnan(value) else format(value, fmt)

            print(f"{segmentation:<7}{kind:<10}{100 * entry['success']:>5.0f}%"
                  f"{','.join(map(str, styles)) or '-':>10}"
                  f"{show(entry['pose_error_mm'], '.2f'):>11}/{show(entry['pose_error_deg'], '.2f'):<6}"
                  f"{show(entry['sim_time_s'], '.1f'):>7}{show(entry['wall_time_s'], '.1f'):>8}"
                  f"{show(entry['real_time_factor'], '.2f'):>6}")
    targets = []
    for segmentation, goal in (("label", 0.9), ("color", 0.8)):
        if f"{segmentation}/all" in summary:
            measured = summary[f"{segmentation}/all"]["success"]
            targets.append((f"success, {segmentation} masks", f">= {100 * goal:.0f}%",
                            f"{100 * measured:.0f}%", measured >= goal))
    factors = [r["real_time_factor"] for r in rows if r["wall_time_s"] > 0]
    if factors:
        targets.append(("real-time factor (median), cameras at 15 Hz", ">= 0.5",
                        f"{np.median(factors):.2f}", np.median(factors) >= 0.5))
    print(f"\n{'target':<46}{'goal':<10}{'measured':<10}result")
    for what, goal, measured, ok in targets:
        print(f"{what:<46}{goal:<10}{measured:<10}{'met' if ok else 'MISSED'}")
    return write_report(args.output, "grasp", targets, trials=args.trials, seed=args.seed,
                        duration_s=Scenario().duration, summary=summary, rows=rows)


if __name__ == "__main__":
    sys.exit(main())
