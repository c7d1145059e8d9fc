"""Throughput of a sweep: the same trials in one process one after another (the loop
bench_grasp used to be), through the process executor with 1 and 2 workers, and on a
Dask LocalCluster of 2 workers; trials per hour, the ratios to the one-process loop and
to one worker, and the Dask path's overhead per trial against the process pool's.

One trial runs first, untimed, so that the loop's process has its libraries loaded and
the target catalogues are cached, as every executor's workers find them. Prints a table
and writes benchmarks/results/sweep.json. The ideal ratio of 2 workers to 1 on this
2-core machine is 2 (the trials share nothing but the cores); the sweep's own process,
the uneven lengths of the last trials and the machine's other work take from it.
"""

import argparse
import sys
import tempfile
import time
from pathlib import Path

from drake_grasp.sweep import (DaskExecutor, ProcessExecutor, TrialStore, run_sweep, run_trial,
                               sweep_from_data)
from report import write_report

RESULTS = Path(__file__).parent / "results" / "sweep.json"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", default="cylinder,box,sphere,disk")
    parser.add_argument("--seeds", default="0-3")
    parser.add_argument("--output", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    sweep = sweep_from_data({"objects": args.objects.split(","), "seeds": args.seeds})
    trials = sweep.trials()
    rows = []

    def measure(name, run):
        start = time.perf_counter()
        records = run()
        seconds = time.perf_counter() - start
        held = sum(r["outcome"] == "held" for r in records)
        rows.append({"executor": name, "trials": len(records), "held": held,
                     "seconds": seconds, "trials_per_hour": 3600 * len(records) / seconds})
        print(f"  {name:<28} {len(records)} trials ({held} held) in {seconds:6.1f} s", flush=True)

    def loop():
        return [run_trial(config) for config in trials]

    def through(executor):
        def run():
            with tempfile.TemporaryDirectory() as folder:
                run_sweep(sweep, folder, executor, progress=False)
                return TrialStore(folder).records()
        return run

    run_trial(trials[0])                     # untimed: loads the libraries and caches
    measure("one process, one by one", loop)
    measure("process executor, 1 worker", through(ProcessExecutor(1)))
    measure("process executor, 2 workers", through(ProcessExecutor(2)))
    measure("Dask LocalCluster, 2 workers", through(DaskExecutor(workers=2)))
    base, one = rows[0]["trials_per_hour"], rows[1]["trials_per_hour"]
    print(f"\n{'executor':<30}{'trials/hour':>12}{'to the loop':>13}{'to 1 worker':>13}")
    for row in rows:
        row["ratio"] = row["trials_per_hour"] / base
        row["ratio_to_one_worker"] = row["trials_per_hour"] / one
        print(f"{row['executor']:<30}{row['trials_per_hour']:>12.0f}{row['ratio']:>13.2f}"
              f"{row['ratio_to_one_worker']:>13.2f}")
    overhead = (rows[3]["seconds"] - rows[2]["seconds"]) / len(trials)
    print(f"\nDask overhead per trial against the process pool (2 workers each): "
          f"{overhead:+.2f} s")
    two = rows[2]["ratio_to_one_worker"]
    return write_report(args.output, "sweep", [
        ("2 process workers against 1", ">= 1.7x", f"{two:.2f}x", two >= 1.7)],
        trials=len(trials), objects=args.objects, seeds=args.seeds, rows=rows,
        dask_overhead_per_trial_s=overhead)


if __name__ == "__main__":
    sys.exit(main())
