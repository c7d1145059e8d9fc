"""Generality: grasp targets for 100 objects of four families, and closed-loop grasps of 40.

Part 1: 25 objects per family (drake_grasp.objects.random_object, seeds 0-24), each
planned and its target catalogue built afresh (planning + targets timed; "hand first"
counts the objects whose every target came from closing the hand on it,
drake_grasp.grasping.closing), and every
target it keeps checked with Drake's signed distances between the hand's collision
geometry and the object and its table (drake_grasp.grasping.clearance).
Part 2: the closed loop on 40 of them (seeds 0-9 of each family), label masks, each object
at its own random place (the place's seed is the object's), its mass from a density of
500 kg/m³ (the objects weigh DENSITY × their volume), run as a sweep
(drake_grasp.sweep, one process per core) into benchmarks/results/generality/. Each of
the 40 is also set on its table in the plant alone (no hand control, the hand at its
start, clear of it) for STANDING_SECONDS, and its tilt recorded: an object that falls
over by itself (more than FALLEN_TILT) is told apart from one the hand knocked over.

The machine is shared and its speed varies from run to run: part 1 also times the six
library objects' catalogues (built afresh, before the families and again after them) and
reports the families' median time as a multiple of the library's median in the same run.

Prints the tables and writes benchmarks/results/generality.json. The seeds and the
families are fixed here, before any result is looked at; nothing is tuned per object.
Targets (issue 15): a feasible target for >= 97% of the 100; held for >= 90% of the 40;
planning plus targets <= 1 s median per object; no kept target's hand more than 1 mm
inside its object or table by Drake's query.
"""

import argparse
import json
import shutil
import statistics
import sys
import time
from collections import Counter
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from drake_grasp.grasping import build_target_catalog
from drake_grasp.grasping.clearance import HandAndObject, deepest
from drake_grasp.objects import FAMILIES, GRASPABLE, make_object, random_object
from drake_grasp.sweep import Sweep, make_executor, run_sweep
from report import write_report

HERE = Path(__file__).parent
RESULTS = HERE / "results" / "generality.json"
PLANNED = range(25)              # seeds of part 1, per family
SIMULATED = range(10)            # seeds of part 2, per family (a subset of part 1's)
DENSITY = 500.0                  # kg/m³ of part 2's objects
STANDING_SECONDS = 3.0           # how long part 2's objects stand alone in the plant
FALLEN_TILT = 10.0               # degrees past which an object standing alone has fallen


def plan_one(family, seed):
    """Part 1 for one object: its catalogue's figures and every kept target's depth."""
    obj = random_object(family, seed)
    start = time.perf_counter()
    catalog = build_target_catalog(obj, use_cache=False)
    seconds = time.perf_counter() - start
    depths = []
    if catalog.targets:
        scene = HandAndObject(obj)
        for target in catalog.targets:
            depth, pair = deepest(scene, target.T_OH, target.joints)
            depths.append({"style": target.style, "depth_m": depth,
                           "where": None if pair is None else list(pair)})
    return {"family": family, "seed": seed, "name": obj.name, "seconds": seconds,
            "targets": len(catalog.targets),
            "styles": sorted({t.style for t in catalog.targets}),
            "hand_first": sum(t.hand_first for t in catalog.targets),
            "reasons": {str(k): v for k, v in catalog.reasons.items() if v},
            "depths": depths}


def standing_tilt(config):
    """The object of a sweep trial's config on its table in the plant alone, the hand at
    its start: its tilt (degrees) from upright after STANDING_SECONDS."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder

    from drake_grasp.closed_loop import add_plant, set_initial_state
    from drake_grasp.sweep.trial import trial_scenario

    scenario = trial_scenario(config)
    obj = scenario.object.make()
    builder = DiagramBuilder()
    parts = add_plant(builder, scenario, obj)
    simulator = Simulator(builder.Build())
    set_initial_state(SimpleNamespace(parts=parts, obj=obj), simulator.get_mutable_context(),
                      scenario)
    context = parts.plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    simulator.AdvanceTo(STANDING_SECONDS)
    up = parts.plant.EvalBodyPoseInWorld(context, parts.object_body).rotation().matrix()[2, 2]
    return float(np.degrees(np.arccos(np.clip(up, -1.0, 1.0))))


def library_seconds():
    """The seconds of each library object's catalogue, built afresh: the reference."""
    seconds = []
    for kind in GRASPABLE:
        start = time.perf_counter()
        build_target_catalog(make_object(kind), use_cache=False)
        seconds.append(time.perf_counter() - start)
    return seconds


def cause(reason):
    """A short cause of a style's failure, from its reason (the text before a colon or a
    figure)."""
    text = reason.removeprefix("no feasible target: ")
    for mark in (":", " (", ";", " 0.", " 1", " 2", " 3", " 4", " 5", " 6", " 7", " 8", " 9"):
        text = text.split(mark)[0]
    return text.strip()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=None,
                        help="closed-loop trials at a time (default: one per core)")
    parser.add_argument("--skip-loop", action="store_true", help="part 1 only")
    parser.add_argument("--output", type=Path, default=RESULTS)
    args = parser.parse_args(argv)

    reference = library_seconds()
    rows = []
    for family in FAMILIES:
        for seed in PLANNED:
            rows.append(plan_one(family, seed))
            row = rows[-1]
            print(f"  {row['name']:<20} {row['seconds']:6.2f} s  targets {row['targets']} "
                  f"styles {row['styles']}", flush=True)
    reference += library_seconds()
    families = {}
    for family in FAMILIES:
        mine = [r for r in rows if r["family"] == family]
        failed = [r for r in mine if not r["targets"]]
        causes = Counter(cause(reason) for r in failed for reason in r["reasons"].values())
        families[family] = {
            "objects": len(mine), "feasible": len(mine) - len(failed),
            "styles": dict(Counter(s for r in mine for s in r["styles"])),
            "hand_first": sum(1 for r in mine if r["targets"] and r["targets"] == r["hand_first"]),
            "median_seconds": statistics.median(r["seconds"] for r in mine),
            "max_seconds": max(r["seconds"] for r in mine),
            "deepest_m": min((d["depth_m"] for r in mine for d in r["depths"]), default=0.0),
            "without_target": [r["name"] for r in failed],
            "causes": dict(causes.most_common())}
    feasible = sum(f["feasible"] for f in families.values())
    median_s = statistics.median(r["seconds"] for r in rows)
    deepest_m = min(f["deepest_m"] for f in families.values())
    library = {"seconds": reference, "median_seconds": statistics.median(reference),
               "families_median_ratio": median_s / statistics.median(reference)}

    print(f"\n{'family':<16}{'feasible':>9}{'hand first':>11}{'styles (objects)':>22}"
          f"{'median s':>10}{'max s':>8}{'deepest mm':>12}")
    for family, f in families.items():
        styles = ", ".join(f"{s}: {n}" for s, n in sorted(f["styles"].items()))
        print(f"{family:<16}{f['feasible']:>5}/{f['objects']:<3}{f['hand_first']:>11}{styles:>22}"
              f"{f['median_seconds']:>10.2f}{f['max_seconds']:>8.2f}{1e3 * f['deepest_m']:>12.2f}")
    print(f"library (reference, {len(reference)} catalogues): median "
          f"{library['median_seconds']:.2f} s; the families' median is "
          f"{library['families_median_ratio']:.2f} x it")
    for family, f in families.items():
        for text, count in f["causes"].items():
            print(f"  {family}: {count} x {text}")

    loop = None
    if not args.skip_loop:
        objects = [{"family": family, "seed": seed} for family in FAMILIES for seed in SIMULATED]
        # As the recorded results ran: the palm's pose measured, the nearest target of
        # any style.
        sweep = Sweep(scenario_text=f"{{hand_pose: measured, lookup: {{palm_first: false}}, "
                                    f"object: {{density: {DENSITY}}}}}",
                      objects=objects, seeds=[o["seed"] for o in objects], pair_seeds=True)
        folder = args.output.with_suffix("")
        if folder.exists():
            shutil.rmtree(folder)
        summary = run_sweep(sweep, folder, make_executor("process", args.workers),
                            title="Generality: the closed loop on 40 objects")
        records = [json.loads(line) for line in (folder / "trials.jsonl").read_text().splitlines()]
        standing = {r["object"]: standing_tilt(r["config"]) for r in records}
        per_family = {}
        for family in FAMILIES:
            groups = [g for name, g in summary["objects"].items() if name.startswith(family)]
            mine = [r for r in records if r["object"].startswith(family)]
            per_family[family] = {
                "trials": sum(g["trials"] for g in groups),
                "held": sum(g["held"] for g in groups),
                "falls_alone": [r["object"] for r in mine if standing[r["object"]] > FALLEN_TILT],
                "not_held": {r["object"]: r["reason"] + (" (it falls over alone)"
                                                         if standing[r["object"]] > FALLEN_TILT
                                                         else "")
                             for r in mine if r["outcome"] != "held"}}
            print(f"  {family}: fall over alone {per_family[family]['falls_alone']}; "
                  f"not held {per_family[family]['not_held']}")
        loop = {"summary": summary, "families": per_family, "standing_tilt_deg": standing}
        print((folder / "summary.md").read_text())
    held = None if loop is None else sum(f["held"] for f in loop["families"].values())
    trials = None if loop is None else sum(f["trials"] for f in loop["families"].values())

    targets = [
        ("objects with a feasible target", ">= 97%", f"{feasible}/{len(rows)}",
         feasible >= 0.97 * len(rows)),
        ("planning + targets per object (median)", "<= 1 s", f"{median_s:.2f} s",
         median_s <= 1.0),
        ("deepest kept target (Drake's signed distance)", ">= -1 mm",
         f"{1e3 * deepest_m:.2f} mm", deepest_m >= -1e-3),
    ]
    if loop is not None:
        targets.append(("held in the closed loop", ">= 90%", f"{held}/{trials}",
                        held >= 0.9 * trials))
    print(f"\n{'target':<50}{'goal':<10}{'measured':<12}result")
    for what, goal, measured, met in targets:
        print(f"{what:<50}{goal:<10}{measured:<12}{'met' if met else 'MISSED'}")
    return write_report(args.output, "generality", targets, families=families, objects=rows,
                        library=library, loop=loop)


if __name__ == "__main__":
    sys.exit(main())
