"""Time plan_grasps and the target catalogue for every library object, after a warm-up call.

Prints a table per object and style (candidates found, best epsilon, time), then the
target catalogues (time, feasible targets, fingertip residuals) and writes
benchmarks/results/grasp_planning.json. Run with `make bench`. Targets: plan_grasps
<= 200 ms per object (issue 4); the full target catalogue <= 1 s per object (issue 5), both on
one core. For scale, GraspIt! advertises stable grasps in under a minute and Dex-Net plans
in 0.8 s (their published figures, not run here).
"""

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from drake_grasp.grasping import build_target_catalog, plan_grasps
from drake_grasp.objects import GRASPABLE, make_object
from report import write_report

RESULTS = Path(__file__).parent / "results" / "grasp_planning.json"
TARGET_SECONDS = 0.200
CATALOG_TARGET_SECONDS = 1.0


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

    print(f"\n{'object':<10}{'catalogue (s)':>14}{'targets':>9}{'median residual':>17}"
          f"{'max residual':>14}{'closed form max':>17}  (mm)")
    catalogues = []
    for kind in GRASPABLE:
        times = []
        for _ in range(max(1, args.repeats // 2)):
            start = time.perf_counter()
            catalog = build_target_catalog(make_object(kind), use_cache=False)
            times.append(time.perf_counter() - start)
        residuals = np.concatenate([t.residuals for t in catalog.targets]) if catalog.targets \
            else np.array([np.nan])
        closed = max((t.closed_form_residuals.max() for t in catalog.targets      # style 2
                      if t.wrap is None), default=np.nan)                         # has none
        median_time = statistics.median(times)
        catalogues.append({"object": kind, "median_seconds": median_time, "targets": len(
            catalog.targets), "styles": sorted({t.style for t in catalog.targets}),
            "residual_median_m": float(np.median(residuals)),
            "residual_max_m": float(np.max(residuals)), "closed_form_max_m": float(closed),
            "reasons": {str(k): v for k, v in catalog.reasons.items()}})
        print(f"{kind:<10}{median_time:>14.2f}{len(catalog.targets):>9}"
              f"{1000 * np.median(residuals):>17.4f}{1000 * np.max(residuals):>14.4f}"
              f"{1000 * closed:>17.1f}")
    slowest = max(row["median_seconds"] for row in catalogues)
    print(f"\ntarget: catalogue <= {CATALOG_TARGET_SECONDS:.0f} s per object; slowest "
          f"{slowest:.2f} s: {'met' if slowest <= CATALOG_TARGET_SECONDS else 'MISSED'}")
    return write_report(args.output, "grasp_planning", [
        ("plan_grasps, slowest object", f"<= {1000 * TARGET_SECONDS:.0f} ms",
         f"{1000 * worst:.1f} ms", met),
        ("target catalogue, slowest object", f"<= {CATALOG_TARGET_SECONDS:.0f} s",
         f"{slowest:.2f} s", slowest <= CATALOG_TARGET_SECONDS)],
        repeats=args.repeats, objects=rows, slowest_seconds=worst, catalogues=catalogues)


if __name__ == "__main__":
    sys.exit(main())
