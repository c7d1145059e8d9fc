"""One grasp per object family: the hand at the first target of the lowest-seeded object of
each family that has one, side by side in Meshcat (the Drake models of the objects and
the hand).

    python examples/family_grasps.py                         # Meshcat, until Ctrl-C
    python examples/family_grasps.py --html families.html --test

``--html`` writes Meshcat's self-contained recording of the scene (open it in a browser,
or screenshot it headless). Runs headless: Meshcat serves on localhost.
"""

import argparse
import sys

import numpy as np

from drake_grasp.grasping import build_target_catalog
from drake_grasp.objects import FAMILIES, random_object
from grasp_targets import draw_meshcat
from serving import serve

#: The seeds tried per family, lowest first.
SEEDS = range(25)


def first_grasps(seeds=SEEDS):
    """[(object, target)]: per family, the first target of its lowest seed with one."""
    found = []
    for family in FAMILIES:
        for seed in seeds:
            obj = random_object(family, seed)
            catalog = build_target_catalog(obj)
            if catalog.targets:
                found.append((obj, catalog.targets[0]))
                break
    return found


def draw(meshcat, grasps, spacing=0.3):
    """The objects in a row along x, each with a Barrett hand at its target, seen from
    the front."""
    draw_meshcat(meshcat, grasps, spacing)
    meshcat.SetProperty("/Axes", "visible", False)
    width = spacing * len(grasps)
    meshcat.SetCameraPose([0.0, -0.5 * width, 0.22 * width], [0.0, 0.0, 0.05])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--html", help="write Meshcat's static recording here")
    parser.add_argument("--duration", type=float, help="exit after this many seconds")
    parser.add_argument("--test", action="store_true", help="draw once and exit")
    args = parser.parse_args(argv)
    grasps = first_grasps()
    for obj, target in grasps:
        print(f"{obj.name}: style {target.style}, q (deg) "
              f"{np.degrees(target.q).round(1)}, contacts moved "
              f"{1000 * target.contacts_moved:.1f} mm")
    from pydrake.geometry import StartMeshcat

    meshcat = StartMeshcat()
    draw(meshcat, grasps)
    if args.html:
        with open(args.html, "w") as f:
            f.write(meshcat.StaticHtml())
        print(f"family_grasps: wrote {args.html}")
    if args.test:
        return 0
    return serve(meshcat, "family_grasps", args.duration)


if __name__ == "__main__":
    sys.exit(main())
