"""Speed of the CGA core against kingdon (and clifford if installed), in one run.

Measures, on the same data in the same process:
  1. latency of one dense geometric product (32 x 32 coefficients);
  2. latency of one motor applied to one point;
  3. throughput of one motor applied to 10^6 points (ns per point).

Prints a table and writes benchmarks/results/cga.json. Run with `make bench`.
Targets (issue 2): (1) <= 5 us median, (2) <= 10 us median, (3) at least 10x faster
per point than kingdon's batched sandwich.
"""

import argparse
import sys
from importlib import metadata
from pathlib import Path

import numpy as np

from drake_grasp.cga import Multivector, down, line, motor, sandwich, transform_points, up
from drake_grasp.cga.kernels import BITMAPS, BLADES
from drake_grasp.cga.versors import COORDINATES
from report import median_seconds, write_report

# Dense positions of a motor: its coordinates and their e_i5 / e1235 partners.
MOTOR_INDEX = sorted(np.r_[COORDINATES, COORDINATES[4:] + 1].tolist())

RESULTS = Path(__file__).parent / "results" / "cga.json"


def kingdon_peer():
    from kingdon import Algebra

    algebra = Algebra(4, 1)
    keys = tuple(int(b) for b in BITMAPS)

    def dense(values):
        return algebra.multivector(values=list(values), keys=keys)

    def vectors(values):
        # One contiguous array per blade: kingdon's layout for batches.
        return algebra.multivector(values=[np.ascontiguousarray(v) for v in values[1:6]],
                                   keys=keys[1:6])

    def motors(values):
        return algebra.multivector(values=[values[i] for i in MOTOR_INDEX],
                                   keys=tuple(keys[i] for i in MOTOR_INDEX))

    return "kingdon", metadata.version("kingdon"), dense, vectors, motors


def clifford_peer():
    try:
        import clifford
    except ImportError:
        return None
    layout, _ = clifford.Cl(4, 1)
    if tuple("1" if n == "" else n for n in layout.names) != BLADES:
        raise RuntimeError("clifford's blade order differs from ours; convert first")
    return ("clifford", metadata.version("clifford"), layout.MultiVector, layout.MultiVector,
            layout.MultiVector)


def run(points, repeats):
    rng = np.random.default_rng(0)
    a_values, b_values = rng.standard_normal((2, 32))
    a, b = Multivector(a_values), Multivector(b_values)
    M = motor(line([0.1, -0.2, 0.3], [1.0, 2.0, 0.5]), 0.7)
    x = rng.uniform(-1, 1, 3)
    cloud = rng.uniform(-1, 1, (points, 3))
    cloud_up = up(cloud).values

    rows = {}
    ours = {
        "geometric_product_us": 1e6 * median_seconds(lambda: a * b, repeats, calls=2000),
        "motor_on_point_us": 1e6 * median_seconds(lambda: transform_points(M, x), repeats,
                                                  calls=2000),
        "motor_sandwich_on_point_us": 1e6 * median_seconds(
            lambda: sandwich(M, up(x)), repeats, calls=500),
        "motor_on_points_ns_per_point": 1e9 * median_seconds(
            lambda: transform_points(M, cloud), max(3, repeats // 4)) / points,
    }
    rows["drake_grasp"] = {"version": metadata.version("drake-grasp"), **ours}
    reference = transform_points(M, cloud)

    for peer in (kingdon_peer(), clifford_peer()):
        if peer is None:
            continue
        name, version, dense, vectors, motors = peer
        pa, pb, pM = dense(a_values), dense(b_values), motors(M.values)
        pX = vectors(up(x).values)
        result = {"version": version}
        result["geometric_product_us"] = 1e6 * median_seconds(lambda: pa * pb, repeats,
                                                              calls=2000)
        result["motor_on_point_us"] = 1e6 * median_seconds(lambda: pM * pX * ~pM, repeats,
                                                           calls=2000)
        if name == "kingdon":
            batch = vectors(cloud_up.T)
            result["motor_on_points_ns_per_point"] = 1e9 * median_seconds(
                lambda: pM >> batch, max(3, repeats // 4)) / points
            moved = pM >> batch
            moved_values = np.zeros((points, 32))
            for key, value in zip(moved.keys(), moved.values()):
                moved_values[:, list(BITMAPS).index(key)] = value
            result["max_deviation_from_ours_m"] = float(
                np.abs(down(Multivector(moved_values)) - reference).max())
        rows[name] = result
    return rows


def verdicts(rows):
    ours, kingdon = rows["drake_grasp"], rows["kingdon"]
    speedup = kingdon["motor_on_points_ns_per_point"] / ours["motor_on_points_ns_per_point"]
    return [
        ("one geometric product", "<= 5 us", f"{ours['geometric_product_us']:.2f} us",
         ours["geometric_product_us"] <= 5.0),
        ("motor on one point", "<= 10 us", f"{ours['motor_on_point_us']:.2f} us",
         ours["motor_on_point_us"] <= 10.0),
        ("motor on 10^6 points vs kingdon", ">= 10x faster per point",
         f"{speedup:.1f}x", speedup >= 10.0),
    ], speedup


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=1_000_000)
    parser.add_argument("--repeats", type=int, default=21)
    parser.add_argument("--output", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    if args.points < 1 or args.repeats < 1:
        parser.error("--points and --repeats must be positive")

    print(f"bench_cga: {args.points} points, {args.repeats} repeats (medians) ...", flush=True)
    rows = run(args.points, args.repeats)
    metrics = ["geometric_product_us", "motor_on_point_us", "motor_sandwich_on_point_us",
               "motor_on_points_ns_per_point"]
    print(f"\n{'library':<12}{'version':<10}" + "".join(f"{m:>30}" for m in metrics))
    for name, row in rows.items():
        cells = "".join(f"{row[m]:>30.3f}" if m in row else f"{'-':>30}" for m in metrics)
        print(f"{name:<12}{row['version']:<10}{cells}")
    table, speedup = verdicts(rows)
    print(f"\n{'target':<34}{'goal':<26}{'measured':<12}result")
    for what, goal, measured, ok in table:
        print(f"{what:<34}{goal:<26}{measured:<12}{'met' if ok else 'MISSED'}")

    return write_report(args.output, "cga", table, points=args.points, repeats=args.repeats,
                        results=rows, speedup_vs_kingdon_batched=speedup)


if __name__ == "__main__":
    sys.exit(main())
