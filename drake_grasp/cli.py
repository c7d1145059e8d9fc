"""`drake-grasp`: the command line. Subcommands: `plan` (the target table of an object)."""

import argparse
import sys

import numpy as np
from scipy.spatial.transform import Rotation

from .hand import to_counts
from .objects import GRASPABLE, make_object


def _format_target(target):
    grasp, T = target.grasp, target.T_OH
    rotation = np.degrees(Rotation.from_matrix(T[:3, :3]).as_rotvec())
    lines = [
        f"    contacts (mm, F1 F2 F3): " + "  ".join(
            "(" + ", ".join(f"{1000 * c:6.1f}" for c in p) + ")" for p in grasp.contacts),
        f"    q (deg):            " + "  ".join(f"{a:7.2f}" for a in np.degrees(target.q))
        + "   (spread, inner 1-3)",
        f"    q (BH8-262 counts): " + "  ".join(f"{c:7.0f}" for c in to_counts(target.q)),
        f"    X_OH: xyz (mm) " + " ".join(f"{1000 * v:7.1f}" for v in T[:3, 3])
        + "   rotation vector (deg) " + " ".join(f"{v:7.1f}" for v in rotation),
        f"    fingertip residuals (mm): " + " ".join(f"{1000 * r:.4f}" for r in target.residuals)
        + "   closed form (eqs. 52-58) alone: "
        + " ".join(f"{1000 * r:.1f}" for r in target.closed_form_residuals),
        f"    quality: force closure {grasp.quality.force_closure}, epsilon "
        f"{grasp.quality.epsilon:.4f}, volume {grasp.quality.volume:.4g}",
    ]
    return "\n".join(lines)


def plan(args):
    from .grasping import build_target_table

    obj = make_object(args.object)
    table = build_target_table(obj, styles=tuple(args.style), friction=args.friction,
                               keep=args.keep, use_cache=not args.no_cache)
    source = "read from the cache (built" if table.cached else "built"
    print(f"{obj!r}: target table {source} in {table.seconds:.2f} s"
          + (")" if table.cached else ""))
    for style in args.style:
        targets = table.for_style(style)
        print(f"\nstyle {style}: " + (f"{len(targets)} target(s)" if targets else
                                       f"none: {table.reasons.get(style, '')}"))
        for n, target in enumerate(targets, start=1):
            print(f"  target {n}")
            print(_format_target(target))
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="drake-grasp", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    planner = commands.add_parser("plan", help="grasp targets of a library object (sec. 8)")
    planner.add_argument("--object", required=True, choices=GRASPABLE)
    planner.add_argument("--style", type=int, nargs="+", default=[1, 2, 3], choices=[1, 2, 3])
    planner.add_argument("--friction", type=float, default=0.5)
    planner.add_argument("--keep", type=int, default=2, help="targets per style")
    planner.add_argument("--no-cache", action="store_true", help="rebuild the table")
    args = parser.parse_args(argv)
    if args.friction < 0:
        parser.error(f"--friction must be >= 0; got {args.friction}")
    if args.keep < 1:
        parser.error(f"--keep must be >= 1; got {args.keep}")
    try:
        return {"plan": plan}[args.command](args)
    except BrokenPipeError:              # piped into `head`: stop quietly
        sys.stderr.close()
        return 0


if __name__ == "__main__":
    sys.exit(main())
