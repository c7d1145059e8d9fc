"""`drake-grasp`: visually guided grasping with a Barrett hand, simulated in Drake.

Subcommands: `plan` (the target catalogue of an object), `simulate` (one closed-loop
grasp) and `diagram` (a picture of the loop's Drake diagram)."""

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from scipy.spatial.transform import Rotation

from .grasping import GraspTarget
from .hand import to_counts
from .objects import GRASPABLE, make_object

if TYPE_CHECKING:
    from .config import Scenario


def _format_target(target: GraspTarget) -> str:
    grasp, T = target.grasp, target.T_OH
    rotation = np.degrees(Rotation.from_matrix(T[:3, :3]).as_rotvec())
    lines = [
        "    contacts (mm, F1 F2 F3): " + "  ".join(
            "(" + ", ".join(f"{1000 * c:6.1f}" for c in p) + ")" for p in grasp.contacts),
        "    q (deg):            " + "  ".join(f"{a:7.2f}" for a in np.degrees(target.q))
        + "   (spread, inner 1-3)",
        "    q (BH8-262 counts): " + "  ".join(f"{c:7.0f}" for c in to_counts(target.q)),
        "    T_OH: xyz (mm) " + " ".join(f"{1000 * v:7.1f}" for v in T[:3, 3])
        + "   rotation vector (deg) " + " ".join(f"{v:7.1f}" for v in rotation),
        "    fingertip residuals (mm): " + " ".join(f"{1000 * r:.4f}" for r in target.residuals)
        + "   closed form (eqs. 52-58) alone: "
        + " ".join(f"{1000 * r:.1f}" for r in target.closed_form_residuals),
        f"    quality: force closure {grasp.quality.force_closure}, epsilon "
        f"{grasp.quality.epsilon:.4f}, volume {grasp.quality.volume:.4g}",
    ]
    return "\n".join(lines)


def _scenario(args: argparse.Namespace) -> "Scenario":
    """The scenario the options name: shipped by name, or in a file, then the text."""
    from .config import load_scenario

    name = args.scenario
    if args.scenario_file is None and name is None:
        name = "default"
    return load_scenario(name, filename=args.scenario_file, text=args.scenario_text or "")


def plan(args: argparse.Namespace) -> int:
    """The target catalogue of a library object, or of a scenario's object."""
    from .grasping import build_target_catalog

    if args.object is not None:
        if args.scenario or args.scenario_file or args.scenario_text:
            raise ValueError("give --object or a scenario (--scenario, --scenario-file, "
                             "--scenario-text), not both")
        obj = make_object(args.object)
    else:
        obj = _scenario(args).make_object()
    catalog = build_target_catalog(obj, styles=tuple(args.style), friction=args.friction,
                                   keep=args.keep, use_cache=not args.no_cache)
    source = "read from the cache (built" if catalog.cached else "built"
    print(f"{obj!r}: target catalogue {source} in {catalog.seconds:.2f} s"
          + (")" if catalog.cached else ""))
    for style in args.style:
        targets = catalog.for_style(style)
        print(f"\nstyle {style}: " + (f"{len(targets)} target(s)" if targets else
                                       f"none: {catalog.reasons.get(style, '')}"))
        for n, target in enumerate(targets, start=1):
            print(f"  target {n}")
            print(_format_target(target))
    return 0


def simulate(args: argparse.Namespace) -> int:
    """One closed-loop grasp: progress lines, a summary, and the files asked for."""
    from .run import run_grasp, save_plots

    scenario = _scenario(args)
    if args.seed is not None:                       # a random place on the table
        scenario = scenario.placed_at_random(args.seed)
    if args.segmentation:
        scenario.estimator.segmentation = args.segmentation
    scenario.check()
    if args.print_scenario:               # a file that --scenario-file reads back
        name = args.scenario or (Path(args.scenario_file).stem if args.scenario_file
                                 else "default")
        print(scenario.to_yaml(name), end="")
        return 0
    meshcat = None
    if args.meshcat:
        from pydrake.geometry import StartMeshcat

        meshcat = StartMeshcat()
        print(f"simulate: open {meshcat.web_url()}", flush=True)
    where = args.scenario_file or f"scenario {args.scenario or 'default'}"
    print(f"simulate: {where}: {scenario.make_object()!r}, "
          f"{scenario.estimator.segmentation} masks, cameras at {scenario.rig.rate:g} Hz",
          flush=True)
    result = run_grasp(scenario=scenario, meshcat=meshcat, record=args.record,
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


def diagram(args: argparse.Namespace) -> int:
    """The closed loop's Drake diagram as a picture, and as Graphviz text beside it."""
    from .closed_loop import build_closed_loop
    from .drawing import draw_diagram

    output = Path(args.output)
    if output.suffix.lower() not in (".svg", ".png"):
        raise ValueError(f"--output must end in .svg or .png; got {args.output!r}")
    loop = build_closed_loop(_scenario(args))
    name = args.scenario_file or args.scenario or "default"
    draw_diagram(loop.diagram, output, title=f"build_closed_loop ({name})")
    print(f"diagram: wrote {output}")
    dot = output.with_suffix(".dot")
    dot.write_text(loop.diagram.GetGraphvizString())
    print(f"diagram: wrote {dot} (Diagram.GetGraphvizString(); `dot -Tsvg` renders it)")
    return 0


def _add_scenario_options(parser: argparse.ArgumentParser) -> None:
    from .config import shipped_scenarios

    parser.add_argument("--scenario", metavar="NAME",
                        help="a scenario by name: one that ships with drake-grasp ("
                             + ", ".join(shipped_scenarios()) + "), or one in --scenario-file "
                             "(default: 'default', or the file's only scenario)")
    parser.add_argument("--scenario-file", metavar="FILE",
                        help="a YAML file that maps names to scenarios")
    parser.add_argument("--scenario-text", metavar="YAML",
                        help="overrides applied last, e.g. \"object: {yaw: 0.3}\"")


def _seed(text: str) -> int:
    """A --seed: an integer in [0, 2**32)."""
    try:
        seed = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0; got {text!r}") from None
    if not 0 <= seed < 2**32:
        raise argparse.ArgumentTypeError(f"must be an integer in [0, 4294967295]; got {seed}")
    return seed


def _friction(text: str) -> float:
    """A --friction: a number in [0, 2] (0 is frictionless)."""
    try:
        friction = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number in [0, 2]; got {text!r}") from None
    if not 0.0 <= friction <= 2.0:
        raise argparse.ArgumentTypeError(f"must be a number in [0, 2]; got {text}")
    return friction


def main(argv: list[str] | None = None) -> int:
    from .config import ConfigError

    parser = argparse.ArgumentParser(prog="drake-grasp", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    planner = commands.add_parser("plan", help="grasp targets of an object (sec. 8)",
                                  description=plan.__doc__)
    planner.add_argument("--object", choices=GRASPABLE,
                         help="a library object (else the scenario's object)")
    _add_scenario_options(planner)
    planner.add_argument("--style", type=int, nargs="+", default=[1, 2, 3], choices=[1, 2, 3],
                         help="the styles to plan (default: all three)")
    planner.add_argument("--friction", type=_friction, default=0.5,
                         help="Coulomb friction of the grasp quality, in [0, 2] (default 0.5)")
    planner.add_argument("--keep", type=int, default=2, help="targets per style")
    planner.add_argument("--no-cache", action="store_true", help="rebuild the catalogue")
    simulation = commands.add_parser("simulate", help="one closed-loop grasp (sec. 9)",
                                     description=simulate.__doc__)
    _add_scenario_options(simulation)
    simulation.add_argument("--seed", type=_seed,
                            help="put the object at a random place in view, from this seed")
    simulation.add_argument("--segmentation", choices=("label", "color"),
                            help="how the estimator finds the object in the images "
                                 "(estimator.segmentation)")
    simulation.add_argument("--print-scenario", action="store_true",
                            help="print the whole resolved scenario as YAML and stop")
    simulation.add_argument("--meshcat", action="store_true", help="serve Meshcat live")
    simulation.add_argument("--record", help="write a Meshcat HTML recording here")
    simulation.add_argument("--plots", help="write PNG plots into this folder")
    simulation.add_argument("--json", help="write the result as JSON here")
    drawing = commands.add_parser("diagram", help="draw the closed loop's Drake diagram",
                                  description=diagram.__doc__)
    _add_scenario_options(drawing)
    drawing.add_argument("--output", default="docs/diagram.svg", help="an .svg or .png path")
    args = parser.parse_args(argv)
    if args.command == "plan" and args.keep < 1:
        parser.error(f"--keep must be >= 1; got {args.keep}")
    try:
        return {"plan": plan, "simulate": simulate, "diagram": diagram}[args.command](args)
    except BrokenPipeError:              # piped into `head`: stop quietly
        sys.stderr.close()
        return 0
    except (ConfigError, ValueError, RuntimeError, OSError) as error:
        print(f"drake-grasp {args.command}: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
