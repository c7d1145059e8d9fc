"""Speed of the hand's CGA forward kinematics against Drake's MultibodyPlant, in one run.

Measures, on the same configurations in the same process:
  1. CGA fingertips for one configuration (`fingertip_positions`, and the dense-product
     `forward` that also returns joint points and axes);
  2. CGA fingertips for 10^4 configurations in one batched call;
  3. MultibodyPlant: SetPositions + CalcPointsPositions for the three tips, looped over
     the same 10^4 configurations.

Prints a table and writes benchmarks/results/hand.json. Run with `make bench`.
Targets (issue 3): batched CGA at least 20x faster per configuration than the plant
loop; one-configuration CGA FK <= 200 us.
"""

import argparse
import sys
from pathlib import Path

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from drake_grasp.hand import BarrettKinematics, add_barrett_hand, decoupled, hand_frames
from drake_grasp.hand.model import JOINT_SOURCES
from report import median_seconds, write_report

RESULTS = Path(__file__).parent / "results" / "hand.json"


def plant_loop(configurations):
    """A function that runs the plant's FK over all configurations, and its result."""
    plant = MultibodyPlant(time_step=0.001)
    hand = add_barrett_hand(plant, plant.world_frame())
    plant.Finalize()
    context = plant.CreateDefaultContext()
    palm, tips = hand_frames(plant, hand)
    full = np.zeros((len(configurations), plant.num_positions()))
    joints = decoupled(configurations)               # the outer joints at a third
    for name, index in JOINT_SOURCES.items():
        full[:, plant.GetJointByName(name, hand).position_start()] = joints[:, index]
    origin = np.zeros(3)
    out = np.empty((len(configurations), 3, 3))

    def run():
        for n, positions in enumerate(full):
            plant.SetPositions(context, positions)
            for k, tip in enumerate(tips):
                out[n, k] = plant.CalcPointsPositions(context, tip, origin, palm)[:, 0]
        return out

    return run


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configurations", type=int, default=10_000)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--output", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    if args.configurations < 1 or args.repeats < 1:
        parser.error("--configurations and --repeats must be positive")

    kinematics = BarrettKinematics()
    rng = np.random.default_rng(0)
    Q = rng.uniform(kinematics.params.lower_limits, kinematics.params.upper_limits,
                    (args.configurations, 4))
    q = Q[0]
    n = args.configurations
    print(f"bench_hand: {n} configurations, {args.repeats} repeats (medians) ...", flush=True)

    def per_call(function, calls=200):
        return median_seconds(function, args.repeats, calls=calls)

    plant_run = plant_loop(Q)
    rows = {
        "cga_fingertips_one_us": 1e6 * per_call(lambda: kinematics.fingertip_positions(q)),
        "cga_forward_one_us": 1e6 * per_call(lambda: kinematics.forward(q), calls=50),
        "cga_fingertips_batched_us_per_config": 1e6 * median_seconds(
            lambda: kinematics.fingertip_positions(Q), args.repeats) / n,
        "cga_forward_batched_us_per_config": 1e6 * median_seconds(
            lambda: kinematics.forward(Q), max(1, args.repeats // 3)) / n,
        "plant_loop_us_per_config": 1e6 * median_seconds(plant_run, max(1, args.repeats // 3))
        / n,
    }
    deviation = float(np.abs(plant_run() - kinematics.fingertip_positions(Q)).max())
    ratio = rows["plant_loop_us_per_config"] / rows["cga_fingertips_batched_us_per_config"]
    ratio_dense = rows["plant_loop_us_per_config"] / rows["cga_forward_batched_us_per_config"]
    targets = [
        ("batched CGA FK vs plant loop", ">= 20x faster per configuration", f"{ratio:.0f}x",
         ratio >= 20),
        ("CGA FK, one configuration", "<= 200 us", f"{rows['cga_fingertips_one_us']:.1f} us",
         rows["cga_fingertips_one_us"] <= 200),
        ("CGA forward (eqs. 35-39), one", "<= 200 us",
         f"{rows['cga_forward_one_us']:.1f} us", rows["cga_forward_one_us"] <= 200),
    ]

    print(f"\n{'measurement':<42}{'value':>12}")
    for name, value in rows.items():
        print(f"{name:<42}{value:>12.3f}")
    print(f"{'dense forward, batched, vs plant loop':<42}{ratio_dense:>11.1f}x")
    print(f"{'max |CGA - plant| fingertip (m)':<42}{deviation:>12.1e}")
    print(f"\n{'target':<34}{'goal':<34}{'measured':<12}result")
    for what, goal, measured, ok in targets:
        print(f"{what:<34}{goal:<34}{measured:<12}{'met' if ok else 'MISSED'}")

    return write_report(args.output, "hand", targets, configurations=n, repeats=args.repeats,
                        results=rows, speedup_batched_vs_plant=ratio,
                        speedup_dense_forward_batched_vs_plant=ratio_dense,
                        max_deviation_m=deviation)


if __name__ == "__main__":
    sys.exit(main())
