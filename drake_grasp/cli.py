"""`drake-grasp`: the command line. Subcommands: `plan` (the target table of an object)
and `simulate` (one closed-loop grasp)."""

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


def simulate(args):
    """One closed-loop grasp: progress lines, a summary, and the files asked for."""
    from .run import run_grasp, save_plots
    from .scenario import SCENARIOS, load_scenario

    path = args.scenario or (SCENARIOS / f"{args.object}.yaml" if args.object else
                             SCENARIOS / "default.yaml")
    scenario = load_scenario(path)
    if args.seed is not None:                       # a random place on the table
        scenario = scenario.placed_at_random(args.seed)
    if args.segmentation:
        scenario.segmentation = args.segmentation
    meshcat = None
    if args.meshcat:
        from pydrake.geometry import StartMeshcat

        meshcat = StartMeshcat()
        print(f"simulate: open {meshcat.web_url()}", flush=True)
    print(f"simulate: {path}: {scenario.make_object()!r}, {scenario.segmentation} masks, "
          f"cameras at {scenario.camera_rate:g} Hz", flush=True)
    result = run_grasp(scenario, meshcat=meshcat, record=args.record,
                       progress=lambda line: print(line, flush=True))
    error = ("no grasp reached" if np.isnan(result.pose_error_mm) else
             f"{result.pose_error_mm:.2f} mm / {result.pose_error_deg:.2f} deg")
    print(f"simulate: {'HELD' if result.held else 'NOT HELD'}: style {result.style}, "
          f"lifted {100 * result.lift_m:.1f} cm, slip {1000 * result.slip_m:.1f} mm, pose "
          f"error at the grasp {error}, {result.sim_time_s:.1f} s simulated in "
          f"{result.wall_time_s:.1f} s (real-time factor {result.real_time_factor:.2f}), "
          f"last phase {result.phase}")
    if args.json:
        result.to_json(args.json)
        print(f"simulate: wrote {args.json}")
    if args.plots:
        for plot in save_plots(result, args.plots):
            print(f"simulate: wrote {plot}")
    if args.record:
        print(f"simulate: wrote {args.record} (open it in a browser to replay the grasp)")
    return 0


def diagram(args):
    """The closed loop's diagram as a picture, and as Graphviz text beside it."""
    from pathlib import Path

    from .diagram import build_grasp_diagram
    from .diagram_figure import draw_diagram
    from .scenario import SCENARIOS, load_scenario

    output = Path(args.output)
    if output.suffix.lower() not in (".svg", ".png"):
        raise ValueError(f"--output must end in .svg or .png; got {args.output!r}")
    path = args.scenario or SCENARIOS / "default.yaml"
    grasp = build_grasp_diagram(load_scenario(path))
    draw_diagram(grasp.diagram, output, title=f"build_grasp_diagram ({Path(path).name})")
    print(f"diagram: wrote {output}")
    dot = output.with_suffix(".dot")
    dot.write_text(grasp.diagram.GetGraphvizString())
    print(f"diagram: wrote {dot} (Diagram.GetGraphvizString(); `dot -Tsvg` renders it)")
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
    simulation = commands.add_parser("simulate", help="one closed-loop grasp (sec. 9)")
    source = simulation.add_mutually_exclusive_group()
    source.add_argument("--scenario", help="a scenario YAML file (scenarios/*.yaml)")
    source.add_argument("--object", choices=GRASPABLE, help="the shipped scenario of a kind")
    simulation.add_argument("--seed", type=int,
                            help="put the object at a random place in view, from this seed")
    simulation.add_argument("--segmentation", choices=("label", "color"))
    simulation.add_argument("--meshcat", action="store_true", help="serve Meshcat live")
    simulation.add_argument("--record", help="write a Meshcat HTML recording here")
    simulation.add_argument("--plots", help="write PNG plots into this folder")
    simulation.add_argument("--json", help="write the result as JSON here")
    drawing = commands.add_parser("diagram", help="draw the closed loop's Drake diagram")
    drawing.add_argument("--scenario", help="a scenario YAML file (default: the default one)")
    drawing.add_argument("--output", default="docs/diagram.svg", help="an .svg or .png path")
    args = parser.parse_args(argv)
    if args.command in ("simulate", "diagram"):
        try:
            return {"simulate": simulate, "diagram": diagram}[args.command](args)
        except (ValueError, RuntimeError, OSError) as error:
            print(f"drake-grasp {args.command}: error: {error}", file=sys.stderr)
            return 2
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
