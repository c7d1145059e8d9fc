"""Memory of many closed-loop runs in one process: the resident set size (RSS) after each
run of the default scenario, and how much it grows after the first.

The first run loads the libraries and the renderer; a run that leaks keeps what it built
(a diagram of Python systems is never freed without closed_loop.release: 15 MiB a run).
Prints a table and writes benchmarks/results/memory.json. Target (issue 13): at most
20 MiB of growth over 20 runs, measured from the end of the first.
"""

import argparse
import gc
import sys
import time
from pathlib import Path

from drake_grasp.config import load_scenario
from drake_grasp.run import run_grasp
from report import write_report

RESULTS = Path(__file__).parent / "results" / "memory.json"
TARGET_MIB = 20.0


def resident_mib() -> float:
    """This process's resident set size (MiB), from /proc (Linux)."""
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    raise RuntimeError("no VmRSS in /proc/self/status")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--duration", type=float, default=None,
                        help="simulated seconds per run (default: the scenario's, until done)")
    parser.add_argument("--output", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    if args.runs < 2:
        parser.error("--runs must be at least 2")
    text = f"duration: {args.duration}" if args.duration else ""
    scenario = load_scenario("default", text=text)
    before = resident_mib()
    sizes, held = [], []
    start = time.perf_counter()
    for run in range(args.runs):
        result = run_grasp(scenario=scenario, progress=None)
        gc.collect()
        sizes.append(resident_mib())
        held.append(result.held)
        print(f"  run {run + 1:2d}/{args.runs}: RSS {sizes[-1]:7.1f} MiB"
              f"{'  held' if result.held else ''}", flush=True)
    growth = sizes[-1] - sizes[0]
    print(f"\nRSS before the first run {before:.1f} MiB, after it {sizes[0]:.1f} MiB, after "
          f"{args.runs} runs {sizes[-1]:.1f} MiB: growth {growth:.1f} MiB "
          f"({growth / (args.runs - 1):.2f} MiB per run) in {time.perf_counter() - start:.0f} s")
    met = growth <= TARGET_MIB
    print(f"target: growth <= {TARGET_MIB:.0f} MiB over the runs after the first: "
          f"{'met' if met else 'MISSED'}")
    return write_report(args.output, "memory", [
        (f"RSS growth over {args.runs} runs after the first", f"<= {TARGET_MIB:.0f} MiB",
         f"{growth:.1f} MiB", met)],
        runs=args.runs, duration_s=scenario.duration, rss_before_mib=before, rss_mib=sizes,
        growth_mib=growth, held=held)


if __name__ == "__main__":
    sys.exit(main())
