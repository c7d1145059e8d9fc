"""What estimating the hand costs: the default scenario (label masks) with the hand's pose
measured and estimated, run in turn in one process (the same machine state for both),
``--repeats`` times each. Prints the real-time factors, the hand estimator's share and
the ratio of the medians; writes benchmarks/results/hand_pose.json.
"""

import argparse
import statistics
import sys
from pathlib import Path

from drake_grasp.config import load_scenario
from drake_grasp.run import run_grasp
from report import write_report

RESULTS = Path(__file__).parent / "results" / "hand_pose.json"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    runs: dict[str, list[dict]] = {"measured": [], "estimated": []}
    for k in range(args.repeats):
        for mode in runs:
            result = run_grasp(scenario=load_scenario(text=f"hand_pose: {mode}"),
                               progress=None)
            runs[mode].append({"held": result.held, "sim_time_s": result.sim_time_s,
                               "wall_time_s": result.wall_time_s,
                               "real_time_factor": result.real_time_factor})
            print(f"{k + 1}/{args.repeats} {mode:<10} held {result.held}  "
                  f"{result.sim_time_s:.1f} s in {result.wall_time_s:.1f} s "
                  f"(real-time factor {result.real_time_factor:.2f})")
    medians = {mode: statistics.median(r["real_time_factor"] for r in rows)
               for mode, rows in runs.items()}
    ratio = medians["estimated"] / medians["measured"]
    print(f"\nmedian real-time factor: measured {medians['measured']:.2f}, estimated "
          f"{medians['estimated']:.2f} ({ratio:.2f}×)")
    return write_report(RESULTS, "hand_pose", [], runs=runs, median_real_time_factor=medians,
                        ratio=ratio, repeats=args.repeats)


if __name__ == "__main__":
    sys.exit(main())
