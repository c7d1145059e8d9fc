"""Speed of the CGA core against kingdon, pygafro (the C++ library gafro's bindings) and
clifford (if installed), in one run.

Measures, on the same data in the same process:
  1. latency of one dense geometric product (32 x 32 coefficients);
  2. latency of one motor applied to one point (Euclidean, ``transform_points``);
  3. throughput of one motor applied to 10^6 points (ns per point);
  4. the single calls the controllers and estimators make: a motor's log then exp, the
     product of two motors, and a motor's sandwich of one conformal point, beside
     gafro's (the same motions; their results compared).

Prints a table and writes benchmarks/results/cga.json. Run with `make bench`.
Targets (issue 2): (1) <= 5 us median, (2) <= 10 us median, (3) at least 10x faster
per point than kingdon's batched sandwich; (issue 20) (4) log then exp <= 20 us,
Motor x Motor <= 4 us, a motor on one conformal point <= 5 us (medians).
"""

import argparse
import sys
from importlib import metadata
from pathlib import Path

import numpy as np

from drake_grasp.cga import (Multivector, down, line, motor, motor_exp, motor_log, sandwich,
                             to_matrix, transform_points, up)
from drake_grasp.cga.kernels import BITMAPS, BLADES
from drake_grasp.cga.versors import COORDINATES, coordinates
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


def single_calls(M, N, x, repeats):
    """Ours and gafro's single calls on motors M, N and the point x: (ours, gafro's, the
    largest difference of their results)."""
    import pygafro

    X = up(x)
    ours = {
        "log_exp_us": 1e6 * median_seconds(lambda: motor_exp(motor_log(M)), repeats,
                                           calls=2000),
        "motor_product_us": 1e6 * median_seconds(lambda: M * N, repeats, calls=2000),
        "motor_on_conformal_point_us": 1e6 * median_seconds(lambda: sandwich(M, X), repeats,
                                                            calls=2000),
    }
    # gafro's motor blades are (1, e12, e13, e23, e1∞, e2∞, e3∞, e123∞): our coordinates;
    # its point (eo, e1, e2, e3, e∞) coefficients.
    GM, GN = pygafro.Motor(coordinates(M)), pygafro.Motor(coordinates(N))
    GX = pygafro.Point(*x)
    theirs = {
        "log_exp_us": 1e6 * median_seconds(
            lambda: pygafro.Motor.exp(GM.log().evaluate()).evaluate(), repeats, calls=2000),
        "motor_product_us": 1e6 * median_seconds(lambda: GM * GN, repeats, calls=2000),
        "motor_on_conformal_point_us": 1e6 * median_seconds(lambda: GM.apply(GX), repeats,
                                                            calls=2000),
    }
    moved = GM.apply(GX).vector()
    eo, infinity = moved[0], moved[4]
    ours_point = sandwich(M, X).values[1:6]
    deviation = {
        "log_exp": float(np.abs(np.asarray(pygafro.Motor.exp(GM.log().evaluate()).evaluate()
                                           .toTransformationMatrix())
                                - to_matrix(motor_exp(motor_log(M)))).max()),
        "motor_product": float(np.abs(np.asarray((GM * GN).vector())
                                      - coordinates(M * N)).max()),
        "motor_on_conformal_point": float(np.abs(
            np.r_[moved[1:4], infinity - 0.5 * eo, infinity + 0.5 * eo] - ours_point).max()),
    }
    return ours, theirs, deviation


def run(points, repeats):
    rng = np.random.default_rng(0)
    a_values, b_values = rng.standard_normal((2, 32))
    a, b = Multivector(a_values), Multivector(b_values)
    M = motor(line([0.1, -0.2, 0.3], [1.0, 2.0, 0.5]), 0.7)
    N = motor(line([-0.3, 0.1, 0.2], [0.2, -1.0, 1.5]), -1.9)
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
    single, gafro, deviation = single_calls(M, N, x, repeats)
    rows["drake_grasp"] = {"version": metadata.version("drake-grasp"), **ours, **single}
    rows["pygafro"] = {"version": metadata.version("pygafro"), **gafro,
                       "max_deviation_from_ours": deviation}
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
    ours, kingdon, gafro = rows["drake_grasp"], rows["kingdon"], rows["pygafro"]
    speedup = kingdon["motor_on_points_ns_per_point"] / ours["motor_on_points_ns_per_point"]

    def beside(metric):
        return f"{ours[metric]:.2f} us ({ours[metric] / gafro[metric]:.1f}x gafro's)"

    return [
        ("one geometric product", "<= 5 us", f"{ours['geometric_product_us']:.2f} us",
         ours["geometric_product_us"] <= 5.0),
        ("motor on one point", "<= 10 us", f"{ours['motor_on_point_us']:.2f} us",
         ours["motor_on_point_us"] <= 10.0),
        ("motor on 10^6 points vs kingdon", ">= 10x faster per point",
         f"{speedup:.1f}x", speedup >= 10.0),
        ("motor log then exp", "<= 20 us", beside("log_exp_us"), ours["log_exp_us"] <= 20.0),
        ("Motor x Motor", "<= 4 us", beside("motor_product_us"),
         ours["motor_product_us"] <= 4.0),
        ("motor on one conformal point", "<= 5 us", beside("motor_on_conformal_point_us"),
         ours["motor_on_conformal_point_us"] <= 5.0),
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
               "motor_on_points_ns_per_point", "log_exp_us", "motor_product_us",
               "motor_on_conformal_point_us"]
    print(f"\n{'library':<12}{'version':<10}" + "".join(f"{m:>30}" for m in metrics))
    for name, row in rows.items():
        cells = "".join(f"{row[m]:>30.3f}" if m in row else f"{'-':>30}" for m in metrics)
        print(f"{name:<12}{row['version']:<10}{cells}")
    table, speedup = verdicts(rows)
    print(f"\n{'target':<34}{'goal':<26}{'measured':<30}result")
    for what, goal, measured, ok in table:
        print(f"{what:<34}{goal:<26}{measured:<30}{'met' if ok else 'MISSED'}")

    return write_report(args.output, "cga", table, points=args.points, repeats=args.repeats,
                        results=rows, speedup_vs_kingdon_batched=speedup)


if __name__ == "__main__":
    sys.exit(main())
