"""Time plan_grasps for every library object (all three styles), after a warm-up call.

Prints a table per object and style (candidates found, best epsilon, time) and writes
benchmarks/results/grasp_planning.json. Run with `make bench`. Target (issue 4):
<= 200 ms per object on one core; for scale, GraspIt! advertises stable grasps in under
a minute and Dex-Net plans in 0.8 s (their published figures, not run here).
"""

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from drake_grasp.grasping import plan_grasps
from drake_grasp.objects import GRASPABLE, make_object
from report import write_report

RESULTS = Path(__file__).parent / "results" / "grasp_planning.json"
TARGET_SECONDS = 0.200


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--output", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error("--repeats must be positive")
    rows = []
    print(f"bench_grasp_planning: {len(GRASPABLE)} objects, median of {args.repeats} "
          f"(threads: OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')})", flush=True)
    print(f"\n{'object':<10}{'time (ms)':>11}  {'style':>5}{'found':>7}{'best epsilon':>14}"
          f"  reason")
    for kind in GRASPABLE:
        obj = make_object(kind)
        plan_grasps(obj)                                   # warm-up
        times = []
        for _ in range(args.repeats):
            start = time.perf_counter()
            plan = plan_grasps(obj)
            times.append(time.perf_counter() - start)
        median = statistics.median(times)
        styles = {}
        for style in (1, 2, 3):
            found = [c for c in plan if c.style == style]
            best = max((c.quality.epsilon for c in found), default=None)
            styles[style] = {"found": len(found), "best_epsilon": best,
                             "reason": plan.reasons.get(style, "")}
            label = f"{1000 * median:>11.1f}" if style == 1 else " " * 11
            name = kind if style == 1 else ""
            eps = f"{best:.4f}" if best is not None else "-"
            print(f"{name:<10}{label}  {style:>5}{len(found):>7}{eps:>14}  "
                  f"{styles[style]['reason'][:60]}")
        rows.append({"object": kind, "median_seconds": median, "times": times,
                     "styles": styles, "met": median <= TARGET_SECONDS})
    worst = max(row["median_seconds"] for row in rows)
    met = worst <= TARGET_SECONDS
    print(f"\ntarget: <= {1000 * TARGET_SECONDS:.0f} ms per object; slowest "
          f"{1000 * worst:.1f} ms: {'met' if met else 'MISSED'}")
    return write_report(args.output, "grasp_planning",
                        [("plan_grasps, slowest object", f"<= {1000 * TARGET_SECONDS:.0f} ms",
                          f"{1000 * worst:.1f} ms", met)],
                        repeats=args.repeats, objects=rows, slowest_seconds=worst)


if __name__ == "__main__":
    sys.exit(main())
