"""The stereo pose estimator on masks that are a little wrong (issue 20's part 2): the
label masks of seeded random poses (bench_pose's), grown or shrunk by 1 and 2 px (OpenCV,
an elliptical element), or the right one shifted by 1 px, each tracked from the truth
perturbed by 1 cm and 5° and cold-started.

Prints a table (found, the errors of the found estimates: median and max, and the median
error of every estimate, found or not) and writes
benchmarks/results/segmentation_bias.json. Targets (issue 20): every biased mask still
gives a found estimate within 2 mm and 0.5°.
"""

import argparse
import sys
from pathlib import Path

import cv2
import numpy as np
from report import write_report

from drake_grasp.objects import make_object
from drake_grasp.perception import PoseEstimator, StereoRigParams, segment_by_label
from drake_grasp.perception.poses import perturb, random_pose_in_view
from drake_grasp.perception.render import StereoRenderer

RESULTS = Path(__file__).parent / "results" / "segmentation_bias.json"
OBJECTS = ("cylinder", "bottle", "box", "disk", "cup")
#: The biases: (name, what it does to the (left, right) masks).
BIASES = ("exact", "grown 1 px", "grown 2 px", "shrunk 1 px", "shrunk 2 px",
          "right shifted 1 px")
TARGET = (2.0, 0.5)                  # mm, degrees


def biased(masks, bias):
    """The (left, right) masks with ``bias`` (one of :data:`BIASES`) applied."""
    left, right = (m.astype(np.uint8) for m in masks)
    if bias == "exact":
        out = (left, right)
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


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=6)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--output", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    if args.poses < 1:
        parser.error("--poses must be positive")
    rig = StereoRigParams()
    rng = np.random.default_rng(args.seed)
    rows = {(bias, mode): [] for bias in BIASES for mode in ("track", "cold")}
    for kind in OBJECTS:
        obj = make_object(kind)
        renderer = StereoRenderer(obj, rig)
        estimator = PoseEstimator(obj, rig)
        for n in range(args.poses):
            T_WO = random_pose_in_view(rng, estimator.model, rig)
            images = renderer.render(T_WO, color=False)
            masks = (segment_by_label(images.label_left, images.object_label),
                     segment_by_label(images.label_right, images.object_label))
            start = perturb(rng, T_WO)
            for bias in BIASES:
                left, right = biased(masks, bias)
                for mode, initial in (("track", start), ("cold", None)):
                    estimate = estimator.estimate(left, right, initial=initial)
                    angle, distance = obj.symmetry.difference(estimate.T_WO, T_WO)
                    rows[bias, mode].append((estimate.found, 1e3 * distance,
                                             float(np.degrees(angle)), estimate.reason))
            print(f"  {kind} {n + 1}/{args.poses}", end="\r", flush=True)
    results, targets = {}, []
    print(f"\n{'mask':<20}{'fit':<7}{'found':<9}{'mm (median / max)':<22}"
          f"{'deg (median / max)':<22}{'all: mm / deg':<16}within 2 mm and 0.5°")
    for (bias, mode), values in rows.items():
        found = [v for v in values if v[0]]
        mm = [v[1] for v in found]
        deg = [v[2] for v in found]
        within = sum(v[0] and v[1] <= TARGET[0] and v[2] <= TARGET[1] for v in values)
        reasons: dict[str, int] = {}
        for v in values:
            if not v[0]:
                reasons[v[3]] = reasons.get(v[3], 0) + 1
        results.setdefault(bias, {})[mode] = {
            "estimates": len(values), "found": len(found), "within_target": within,
            "mm_median": float(np.median(mm)) if mm else None,
            "mm_max": max(mm, default=None), "deg_median": float(np.median(deg)) if deg else None,
            "deg_max": max(deg, default=None), "not_found_reasons": reasons,
            # Every estimate's error, found or not: whether a refused fit was right.
            "all_mm_median": float(np.median([v[1] for v in values])),
            "all_deg_median": float(np.median([v[2] for v in values]))}
        r = results[bias][mode]
        cell = (lambda a, b: "-" if a is None else f"{a:.2f} / {b:.2f}")
        print(f"{bias:<20}{mode:<7}{len(found):>2}/{len(values):<6}"
              f"{cell(r['mm_median'], r['mm_max']):<22}{cell(r['deg_median'], r['deg_max']):<22}"
              f"{cell(r['all_mm_median'], r['all_deg_median']):<16}{within}/{len(values)}")
        if bias != "exact":
            targets.append((f"{bias}, {mode}: found within 2 mm and 0.5°", "all",
                            f"{within}/{len(values)}", within == len(values)))
    return write_report(args.output, "segmentation_bias", targets, poses=args.poses,
                        seed=args.seed, objects=list(OBJECTS), results=results)


if __name__ == "__main__":
    sys.exit(main())
