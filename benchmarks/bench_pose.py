"""Accuracy and speed of the CGA stereo pose estimator on Drake's renderings.

For each object (cylinder, bottle, box, disk, cup) and each of --poses seeded random
poses (0.4-0.8 m from the rig, whole in both views, random orientations) the scene is
rendered once; then the pose is estimated:
  label          label-image masks, cold start (no prior)
  label-track    the same masks, from the truth perturbed by 1 cm and 5 degrees, tracked
                 on correspondence lines (estimator.tracker: lines, the default)
  label-outline  the same, tracked by the contour fit (estimator.tracker: outline)
  color          colour-segmented masks, cold start
  color-noise    colour masks of the image with Gaussian noise (sigma 2 of 255), cold
  noise-track    the noisy colour masks, from the perturbed truth, on lines
  noise-outline  the same, by the contour fit
Errors are symmetry-aware (Symmetry.difference): the smallest rotation over the object's
symmetry group and the distance between the symmetry centres. Time per stereo pair is
split into rendering (label and colour images, in Drake), segmentation and
optimisation; the ratio of optimisation to label rendering is the same-run yardstick.

Prints a table and writes benchmarks/results/pose.json. Run with `make bench`.
Targets (issue 6): label masks max <= 0.2 deg and <= 1 mm; noisy colour masks max
<= 0.4 deg and <= 2 mm; tracking <= 20 ms per stereo pair excluding rendering; cold
start <= 200 ms. Issue 20: tracking <= 5 ms p95 per stereo pair with its segmentation;
cold start <= 100 ms p95; tracked maxima <= 0.4 deg and <= 1 mm; each tracker's
accuracy beside the contour fit's, in the same run. Views the estimator itself flags as
degenerate (found = False with an "ambiguous view" or "degenerate view" reason) are
left out of the maxima and counted;
every other estimate counts, found or not.
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from drake_grasp.fields import check
from drake_grasp.objects import make_object
from drake_grasp.perception import StereoRigParams, segment_by_color, segment_by_label
from drake_grasp.perception import PoseEstimator
from drake_grasp.perception.estimation import EstimatorConfig
from drake_grasp.perception.poses import perturb, random_pose_in_view
from drake_grasp.perception.render import StereoRenderer
from report import write_report

RESULTS = Path(__file__).parent / "results" / "pose.json"
OBJECTS = ("cylinder", "bottle", "box", "disk", "cup")
MODES = ("label", "label-track", "label-outline", "color", "color-noise", "noise-track",
         "noise-outline")
NOISE_SIGMA = 2.0
PAPER = (0.4, 5.0)          # the paper's maximum error for its disk: degrees, mm


def noisy(image, rng, sigma=NOISE_SIGMA):
    """The colour image with Gaussian noise of ``sigma`` (of 255) on R, G and B."""
    out = image.astype(float)
    out[..., :3] += rng.normal(0.0, sigma, out[..., :3].shape)
    return np.clip(np.round(out), 0, 255).astype(np.uint8)


def timed(function):
    start = time.perf_counter()
    out = function()
    return out, time.perf_counter() - start


def run_object(kind, poses, rng, rig, fields):
    """Per-mode lists of (rotation deg, translation mm, found, segmentation s, fit s),
    and the rendering times (s) of label and colour images. ``fields``: the estimator's
    config fields beyond the defaults (not the contour fit's)."""
    obj = make_object(kind)
    renderer = StereoRenderer(obj, rig)
    estimator = PoseEstimator(obj, rig, check(EstimatorConfig(**fields), "estimator"))
    outline = PoseEstimator(obj, rig, EstimatorConfig(tracker="outline"))
    estimator.lines                    # the viewpoints, built or read from the cache once
    renderer.render(np.eye(4))                     # the renderer's first image is slow
    out = {mode: [] for mode in MODES}
    render_label, render_color = [], []
    for n in range(poses):
        T_WO = random_pose_in_view(rng, estimator.model, rig)
        _, seconds = timed(lambda: renderer.render(T_WO, color=False))
        render_label.append(seconds)
        images, seconds = timed(lambda: renderer.render(T_WO, color=True))
        render_color.append(seconds)
        start = perturb(rng, T_WO)
        label_masks, label_s = timed(lambda: [segment_by_label(images.label_left, images.object_label),
                                              segment_by_label(images.label_right, images.object_label)])
        color_masks, color_s = timed(lambda: [segment_by_color(images.color_left),
                                              segment_by_color(images.color_right)])
        left, right = noisy(images.color_left, rng), noisy(images.color_right, rng)
        noise_masks, noise_s = timed(lambda: [segment_by_color(left), segment_by_color(right)])
        for mode, masks, seg_s, initial, fitter in (
                ("label", label_masks, label_s, None, estimator),
                ("label-track", label_masks, label_s, start, estimator),
                ("label-outline", label_masks, label_s, start, outline),
                ("color", color_masks, color_s, None, estimator),
                ("color-noise", noise_masks, noise_s, None, estimator),
                ("noise-track", noise_masks, noise_s, start, estimator),
                ("noise-outline", noise_masks, noise_s, start, outline)):
            estimate, fit_s = timed(lambda: fitter.estimate(*masks, initial=initial))
            rotation, translation = obj.symmetry.difference(estimate.T_WO, T_WO)
            degenerate = estimate.reason.startswith(("ambiguous view", "degenerate view"))
            out[mode].append((np.degrees(rotation), 1e3 * translation, estimate.found, seg_s,
                              fit_s, n, degenerate))
        print(f"  {kind} {n + 1}/{poses}", end="\r", flush=True)
    return out, render_label, render_color


def summarize(rows):
    """Error and time statistics of (rotation, translation, found, segmentation s, fit s,
    pose index, degenerate) rows; degenerate views are left out of the error figures."""
    rows = np.array(rows, dtype=float)
    found, degenerate = rows[:, 2] > 0, rows[:, 6] > 0
    kept = rows[~degenerate]

    def stats(column):
        values = kept[:, column]
        if not len(values):
            return {"median": None, "p95": None, "max": None}
        return {"median": float(np.median(values)), "p95": float(np.percentile(values, 95)),
                "max": float(values.max())}

    worst = int(kept[np.argmax(kept[:, 0]), 5]) if len(kept) else None
    accepted = rows[found]
    return {
        "rotation_deg": stats(0), "translation_mm": stats(1),
        # The worst of the estimates the estimator accepted (found = True): what a user
        # of its output sees; the maxima above also count the ones it refused.
        "found_max_rotation_deg": float(accepted[:, 0].max()) if len(accepted) else None,
        "found_max_translation_mm": float(accepted[:, 1].max()) if len(accepted) else None,
        "worst_rotation_pose": worst,
        "degenerate": int(np.count_nonzero(degenerate)),
        "not_found_otherwise": int(np.count_nonzero(~found & ~degenerate)),
        "within_paper": float(np.mean((rows[:, 0] <= PAPER[0]) & (rows[:, 1] <= PAPER[1]))),
        "within_5deg_5cm": float(np.mean((rows[:, 0] <= 5.0) & (rows[:, 1] <= 50.0))),
        "segmentation_ms": 1e3 * float(np.median(rows[:, 3])),
        "optimisation_ms": {"median": 1e3 * float(np.median(rows[:, 4])),
                            "p95": 1e3 * float(np.percentile(rows[:, 4], 95)),
                            "max": 1e3 * float(rows[:, 4].max())},
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=50)
    parser.add_argument("--objects", nargs="+", default=list(OBJECTS), choices=OBJECTS)
    parser.add_argument("--seed", type=int, default=0,
                        help="seed of the random poses and noise (docs report seeds 0 and 1)")
    parser.add_argument("--output", type=Path, default=RESULTS)
    parser.add_argument("--estimator", default="",
                        help="estimator fields beyond the defaults (not the contour fit's "
                             "of the *-outline modes), e.g. 'mask_bias: offset'")
    args = parser.parse_args(argv)
    if args.poses < 1:
        parser.error("--poses must be positive")
    fields = yaml.safe_load(f"{{{args.estimator}}}")
    rig = StereoRigParams()
    rng = np.random.default_rng(args.seed)
    print(f"bench_pose: {len(args.objects)} objects x {args.poses} poses, seed {args.seed} ...",
          flush=True)
    results, all_rows = {}, {mode: [] for mode in MODES}
    renders = {"label": [], "color": []}
    for kind in args.objects:
        rows, render_label, render_color = run_object(kind, args.poses, rng, rig, fields)
        renders["label"] += render_label
        renders["color"] += render_color
        results[kind] = {mode: summarize(rows[mode]) for mode in MODES}
        for mode in MODES:
            all_rows[mode] += rows[mode]
    results["all"] = {mode: summarize(all_rows[mode]) for mode in MODES}
    render_ms = {k: 1e3 * statistics.median(v) for k, v in renders.items()}

    print(f"\n{'object':<9}{'mode':<13}{'rot med/p95/max (deg)':<24}{'trans med/p95/max (mm)':<25}"
          f"{'degen':>6}{'lost':>5}{'<=0.4/5':>9}{'<=5/50':>8}{'seg ms':>8}"
          f"{'fit ms med/p95':>16}")
    for kind, modes in results.items():
        for mode, r in modes.items():
            rot, tra, fit = r["rotation_deg"], r["translation_mm"], r["optimisation_ms"]
            fmt = (lambda s: "-" if s["median"] is None else
                   f"{s['median']:.3f}/{s['p95']:.3f}/{s['max']:.3f}")
            print(f"{kind:<9}{mode:<13}{fmt(rot):<24}{fmt(tra):<25}{r['degenerate']:>6}"
                  f"{r['not_found_otherwise']:>5}"
                  f"{100 * r['within_paper']:>8.0f}%{100 * r['within_5deg_5cm']:>7.0f}%"
                  f"{r['segmentation_ms']:>8.2f}{fit['median']:>8.1f}/{fit['p95']:<7.1f}")
    print(f"\nrendering per stereo pair (median): label and depth {render_ms['label']:.1f} ms, "
          f"label, colour and depth {render_ms['color']:.1f} ms")

    total = results["all"]

    def worst(mode, key):
        value = total[mode][key]["max"]
        return np.inf if value is None else value

    def track_ms(mode):
        return total[mode]["optimisation_ms"]["p95"] + total[mode]["segmentation_ms"]

    cold_ms = max(total[m]["optimisation_ms"]["p95"] + total[m]["segmentation_ms"]
                  for m in ("label", "color", "color-noise"))
    accuracy = (("label masks", "label", 0.2, 1.0),
                ("noisy colour masks", "color-noise", 0.4, 2.0),
                ("label masks tracked", "label-track", 0.2, 1.0),
                ("noisy colour tracked", "noise-track", 0.4, 2.0))
    targets = []
    for what, mode, degrees, millimetres in accuracy:
        rotation, translation = worst(mode, "rotation_deg"), worst(mode, "translation_mm")
        targets += [(f"{what}, max rotation", f"<= {degrees} deg", f"{rotation:.3f} deg",
                     rotation <= degrees),
                    (f"{what}, max translation", f"<= {millimetres:g} mm",
                     f"{translation:.3f} mm", translation <= millimetres)]
    tracked_ms = max(track_ms("label-track"), track_ms("noise-track"))
    targets += [
        ("tracking per stereo pair (p95, no render)", "<= 20 ms", f"{tracked_ms:.1f} ms",
         tracked_ms <= 20.0),
        ("cold start per stereo pair (p95, no render)", "<= 200 ms", f"{cold_ms:.1f} ms",
         cold_ms <= 200.0),
        ("issue 20: tracking (p95, with segmentation)", "<= 5 ms", f"{tracked_ms:.1f} ms",
         tracked_ms <= 5.0),
        ("issue 20: cold start (p95, with segmentation)", "<= 100 ms", f"{cold_ms:.1f} ms",
         cold_ms <= 100.0),
    ]
    for what, mode in (("label masks tracked", "label-track"),
                       ("noisy colour tracked", "noise-track")):
        rotation, translation = worst(mode, "rotation_deg"), worst(mode, "translation_mm")
        targets += [(f"issue 20: {what}, max rotation", "<= 0.4 deg", f"{rotation:.3f} deg",
                     rotation <= 0.4),
                    (f"issue 20: {what}, max translation", "<= 1 mm", f"{translation:.3f} mm",
                     translation <= 1.0)]
    for what, lines, contour in (("label", "label-track", "label-outline"),
                                 ("noisy colour", "noise-track", "noise-outline")):
        for key, unit in (("rotation_deg", "deg"), ("translation_mm", "mm")):
            ours, theirs = worst(lines, key), worst(contour, key)
            targets.append((f"issue 20: {what} tracked max {unit}, lines vs contour fit",
                            "no worse", f"{ours:.3f} vs {theirs:.3f}", ours <= theirs))
    flagged = {mode: total[mode]["degenerate"] for mode in MODES}
    lost = {mode: total[mode]["not_found_otherwise"] for mode in MODES}
    print(f"degenerate views (flagged by the estimator, left out of the maxima): {flagged}")
    print(f"not found for other reasons (counted in the maxima): {lost}")
    print(f"\n{'target':<46}{'goal':<13}{'measured':<13}result")
    for what, goal, measured, ok in targets:
        print(f"{what:<46}{goal:<13}{measured:<13}{'met' if ok else 'MISSED'}")
    return write_report(args.output, "pose", targets, poses=args.poses, seed=args.seed,
                        noise_sigma=NOISE_SIGMA, paper_max_error=list(PAPER),
                        rendering_ms=render_ms, estimator=fields, results=results)


if __name__ == "__main__":
    sys.exit(main())
