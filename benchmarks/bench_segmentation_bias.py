"""The stereo pose estimator on masks that are a little wrong (issue 20's part 2): the
label masks of seeded random poses (bench_pose's), grown or shrunk by 1 and 2 px (OpenCV,
an elliptical element, whose reach is 2.0-2.23 px at 2 by the edge's angle; and by 2 px
in every direction alike, "round": the pixels within 2 px of the mask by Euclidean
distance), or the right one shifted by 1 px, each tracked from the truth
perturbed by 1 cm and 5° and cold-started, by the estimator with each of the masks' bias
models (``estimator.mask_bias``: none, offset, shift, offset or shift) on the same masks.

Prints a table per model (found, the errors of the found estimates: median and max, the
median error of every estimate, found or not, and the time of each estimate, its
fallbacks included) and writes
benchmarks/results/segmentation_bias_models.json. Targets (issue 20): every biased mask
still gives a found estimate within 2 mm and 0.5°.
"""

import argparse
import sys
import time
from pathlib import Path

import cv2
import numpy as np
from report import write_report

from drake_grasp.objects import make_object
from drake_grasp.perception import (EstimatorConfig, PoseEstimator, StereoRigParams,
                                    segment_by_label)
from drake_grasp.perception.poses import perturb, random_pose_in_view
from drake_grasp.perception.render import StereoRenderer

RESULTS = Path(__file__).parent / "results" / "segmentation_bias_models.json"
OBJECTS = ("cylinder", "bottle", "box", "disk", "cup")
#: The biases: (name, what it does to the (left, right) masks).
BIASES = ("exact", "grown 1 px", "grown 2 px", "shrunk 1 px", "shrunk 2 px",
          "right shifted 1 px", "grown 2 px, round", "shrunk 2 px, round")
TARGET = (2.0, 0.5)                  # mm, degrees
MODELS = ("none", "offset", "shift", "offset or shift")


def biased(masks, bias):
    """The (left, right) masks with ``bias`` (one of :data:`BIASES`) applied."""
    left, right = (m.astype(np.uint8) for m in masks)
    if bias == "exact":
        out = (left, right)
    elif bias.endswith("round"):                        # Euclidean: every direction alike
        n = int(bias.split()[1])
        if bias.startswith("grown"):
            out = tuple(m | (cv2.distanceTransform(1 - m, cv2.DIST_L2, 5) <= n)
                        for m in (left, right))
        else:
            out = tuple(m & (cv2.distanceTransform(m, cv2.DIST_L2, 5) > n) for m in (left, right))
    elif bias.startswith(("grown", "shrunk")):
        n = int(bias.split()[1])
        element = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * n + 1, 2 * n + 1))
        change = cv2.dilate if bias.startswith("grown") else cv2.erode
        out = (change(left, element), change(right, element))
    else:                                               # the right mask 1 px to the right
        shifted = np.zeros_like(right)
        shifted[:, 1:] = right[:, :-1]
        out = (left, shifted)
    return tuple(m.astype(bool) for m in out)


def summary(values):
    """The row of one (model, bias, fit): found, within the target, the errors' median
    and max over the found estimates, every estimate's median, why the rest were not
    found, and the time (ms) median and p95."""
    found = [v for v in values if v[0]]
    mm, deg = [v[1] for v in found], [v[2] for v in found]
    reasons: dict[str, int] = {}
    for v in values:
        if not v[0]:
            reason = v[3].split(" (")[0]
            reasons[reason] = reasons.get(reason, 0) + 1
    return {
        "estimates": len(values), "found": len(found),
        "within_target": sum(v[0] and v[1] <= TARGET[0] and v[2] <= TARGET[1] for v in values),
        # Found but outside the target: wrongly trusted.
        "found_outside_target": sum(v[0] and (v[1] > TARGET[0] or v[2] > TARGET[1])
                                    for v in values),
        "mm_median": float(np.median(mm)) if mm else None, "mm_max": max(mm, default=None),
        "deg_median": float(np.median(deg)) if deg else None,
        "deg_max": max(deg, default=None), "not_found_reasons": reasons,
        # Every estimate's error, found or not: whether a refused fit was right.
        "all_mm_median": float(np.median([v[1] for v in values])),
        "all_deg_median": float(np.median([v[2] for v in values])),
        "ms_median": float(np.median([v[4] for v in values])),
        "ms_p95": float(np.percentile([v[4] for v in values], 95))}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=6)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--models", nargs="+", choices=MODELS, default=list(MODELS))
    parser.add_argument("--output", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    if args.poses < 1:
        parser.error("--poses must be positive")
    rig = StereoRigParams()
    rng = np.random.default_rng(args.seed)
    rows = {(model, bias, fit): [] for model in args.models for bias in BIASES
            for fit in ("track", "cold")}
    for kind in OBJECTS:
        obj = make_object(kind)
        renderer = StereoRenderer(obj, rig)
        estimators = {model: PoseEstimator(obj, rig, EstimatorConfig(mask_bias=model))
                      for model in args.models}
        for n in range(args.poses):
            T_WO = random_pose_in_view(rng, estimators[args.models[0]].model, rig)
            images = renderer.render(T_WO, color=False)
            masks = (segment_by_label(images.label_left, images.object_label),
                     segment_by_label(images.label_right, images.object_label))
            start = perturb(rng, T_WO)
            for bias in BIASES:
                left, right = biased(masks, bias)
                for model, estimator in estimators.items():
                    for fit, initial in (("track", start), ("cold", None)):
                        began = time.perf_counter()
                        estimate = estimator.estimate(left, right, initial=initial)
                        ms = 1e3 * (time.perf_counter() - began)
                        angle, distance = obj.symmetry.difference(estimate.T_WO, T_WO)
                        rows[model, bias, fit].append(
                            (estimate.found, 1e3 * distance, float(np.degrees(angle)),
                             estimate.reason, ms))
            print(f"  {kind} {n + 1}/{args.poses}", end="\r", flush=True)
    results, targets = {}, []
    cell = (lambda a, b: "-" if a is None else f"{a:.2f} / {b:.2f}")
    for model in args.models:
        print(f"\nmask_bias: {model}")
        print(f"{'mask':<20}{'fit':<7}{'found':<8}{'mm (median / max)':<20}"
              f"{'deg (median / max)':<20}{'all: mm / deg':<15}{'ms (med / p95)':<17}"
              f"within 2 mm and 0.5° (found outside)")
        for bias in BIASES:
            for fit in ("track", "cold"):
                r = summary(rows[model, bias, fit])
                results.setdefault(model, {}).setdefault(bias, {})[fit] = r
                n = r["estimates"]
                print(f"{bias:<20}{fit:<7}{r['found']:>2}/{n:<5}"
                      f"{cell(r['mm_median'], r['mm_max']):<20}"
                      f"{cell(r['deg_median'], r['deg_max']):<20}"
                      f"{cell(r['all_mm_median'], r['all_deg_median']):<15}"
                      f"{r['ms_median']:>6.1f} / {r['ms_p95']:<8.1f}"
                      f"{r['within_target']}/{n} ({r['found_outside_target']})")
                if bias != "exact":
                    targets.append((f"{model}: {bias}, {fit}: found within 2 mm and 0.5°",
                                    "all", f"{r['within_target']}/{n}",
                                    r["within_target"] == n))
    return write_report(args.output, "segmentation_bias", targets, poses=args.poses,
                        seed=args.seed, objects=list(OBJECTS), models=list(args.models),
                        results=results)


if __name__ == "__main__":
    sys.exit(main())
