"""Closed-loop grasps of every library object at seeded random places on the table, run
as a sweep (benchmarks/sweeps/closed_loop.yaml, through drake_grasp.sweep: one process
per core by default).

Each trial runs the whole diagram: success (held: lifted at least 8 cm and moving less
than 1 cm against the palm during the hold), the chosen style, the pose-estimation error
at the grasp, the simulated time and the real-time factor. The trials and their summary
go to benchmarks/results/grasp/ (trials.jsonl, summary.md, summary.json, plots); the
targets to benchmarks/results/grasp.json. Run with `make bench`.
Targets (issue 7): >= 90% held with label masks, >= 80% with colour masks; real-time
factor >= 0.5 with the cameras at 15 Hz.
"""

import argparse
import shutil
import sys
from pathlib import Path

from drake_grasp.config import ConfigError
from drake_grasp.sweep import load_sweep, make_executor, run_sweep
from drake_grasp.sweep.definition import check_trials, parse_seeds
from report import write_report

HERE = Path(__file__).parent
SWEEP = HERE / "sweeps" / "closed_loop.yaml"
RESULTS = HERE / "results" / "grasp.json"


def by_segmentation(summary, segmentation):
    """The summary's group of one segmentation's trials."""
    return summary["variables"]["estimator.segmentation"][segmentation]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweep", type=Path, default=SWEEP)
    parser.add_argument("--executor", choices=("process", "dask"), default="process")
    parser.add_argument("--workers", type=int, default=None,
                        help="processes at a time (default: one per core)")
    parser.add_argument("--seeds", default=None,
                        help="the places' seeds instead of the sweep file's, as in a sweep "
                             "file (\"10-19\"); docs/results.md reports 0-9 and 10-19")
    parser.add_argument("--resume", action="store_true",
                        help="keep the trials already in the results folder")
    parser.add_argument("--output", type=Path, default=RESULTS,
                        help="the report (.json); the sweep's folder is beside it, "
                             "without the suffix")
    args = parser.parse_args(argv)
    if args.output.suffix != ".json":
        parser.error(f"--output must end in .json; got {args.output}")
    folder = args.output.with_suffix("")
    if folder.exists() and not args.resume:
        shutil.rmtree(folder)
    sweep = load_sweep(args.sweep)
    if args.seeds is not None:
        try:
            sweep.seeds = parse_seeds(args.seeds)
        except ConfigError as error:
            parser.error(f"--seeds: {error}")
        check_trials(sweep)
    executor = make_executor(args.executor, args.workers)
    summary = run_sweep(sweep, folder, executor, title="Closed-loop benchmark")
    print((folder / "summary.md").read_text())
    workers = getattr(executor, "workers", None)
    targets = []
    ran = [s for s in ("label", "color")
           if s in summary["variables"].get("estimator.segmentation", {})]
    for segmentation, goal in (("label", 0.9), ("color", 0.8)):
        if segmentation not in ran:         # a sweep of one segmentation
            continue
        group = by_segmentation(summary, segmentation)
        targets.append((f"held, {segmentation} masks", f">= {100 * goal:.0f}%",
                        f"{group['held']}/{group['trials']}",
                        group["held"] >= goal * group["trials"]))
    for segmentation in ran:
        factor = by_segmentation(summary, segmentation)["real_time_factor"]
        targets.append((f"real-time factor, {segmentation} masks (median; {workers} trials "
                        "at once)", ">= 0.5", "-" if factor is None else f"{factor:.2f}",
                        factor is not None and factor >= 0.5))
    print(f"\n{'target':<60}{'goal':<10}{'measured':<10}result")
    for what, goal, measured, met in targets:
        print(f"{what:<60}{goal:<10}{measured:<10}{'met' if met else 'MISSED'}")
    return write_report(args.output, "grasp", targets, sweep=str(args.sweep.name),
                        seeds=args.seeds or "as in the sweep file",
                        executor=args.executor, workers=workers, summary=summary)


if __name__ == "__main__":
    sys.exit(main())
