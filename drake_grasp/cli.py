"""`drake-grasp`: visually guided grasping with a Barrett hand, simulated in Drake.

Subcommands: `plan` (the target catalogue of an object), `simulate` (one closed-loop
grasp), `sweep` (many, in parallel, with a report) and `diagram` (a picture of the loop's
Drake diagram)."""

import argparse
import dataclasses
import os
import signal
import sys
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.spatial.transform import Rotation

from . import __version__
from .grasping import GraspTarget
from .hand import to_counts
from .objects import GRASPABLE

if TYPE_CHECKING:
    from .config import ObjectConfig, Scenario


def _format_target(target: GraspTarget) -> str:
    grasp, T, wrap = target.grasp, target.T_OH, target.wrap
    rotation = np.degrees(Rotation.from_matrix(T[:3, :3]).as_rotvec())
    lines = [
        "    contacts (mm, F1 F2 F3): " + "  ".join(
            "(" + ", ".join(f"{1000 * c:6.1f}" for c in p) + ")" for p in grasp.contacts),
        "    q (deg):            " + "  ".join(f"{a:7.2f}" for a in np.degrees(target.q))
        + ("   (spread, inner 1-3)" if wrap is None else
           "   (spread, inner 1-3: the motor commands)"),
        "    q (BH8-262 counts): " + "  ".join(f"{c:7.0f}" for c in to_counts(target.q)),
    ]
    if wrap is not None:
        broken = [f"F{k + 1}" for k in np.flatnonzero(wrap.broken)]
        lines += [
            "    joints (deg):       " + "  ".join(f"{a:7.2f}" for a in np.degrees(target.joints))
            + "   (spread, inner 1-3, outer 1-3: where the fingers stop; broken away: "
            + (", ".join(broken) or "none") + ")",
            "    touching: " + ", ".join(sorted(set(wrap.parts)))
            + f" ({len(wrap.contacts)} contacts, all counted in the quality)"]
    lines.append("    T_OH: xyz (mm) " + " ".join(f"{1000 * v:7.1f}" for v in T[:3, 3])
                 + "   rotation vector (deg) " + " ".join(f"{v:7.1f}" for v in rotation))
    if wrap is None:
        lines.append("    fingertip residuals (mm): "
                     + " ".join(f"{1000 * r:.4f}" for r in target.residuals)
                     + "   closed form (eqs. 52-58) alone: "
                     + " ".join(f"{1000 * r:.1f}" for r in target.closed_form_residuals))
    else:
        lines.append("    fingers off the surface (mm, sampled): "
                     + " ".join(f"{1000 * r:.4f}" for r in target.residuals))
    lines.append(f"    quality: force closure {grasp.quality.force_closure}, epsilon "
                 f"(Ferrari-Canny) {grasp.quality.epsilon:.4f}, volume "
                 f"{grasp.quality.volume:.4g}")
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
        obj = args.object.make()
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


def check_output(path: str, option: str, folder: bool = False) -> Path:
    """``path`` for the output ``option``, checked before anything runs: a file (or, with
    ``folder``, a folder) that can be written where it is named. Writing is tried (a
    file made and removed where the output will go); nothing is left behind."""
    import tempfile

    if not path.strip():
        raise ValueError(f"{option}: the path is empty")
    target = Path(path)
    if target.exists():
        if folder and not target.is_dir():
            raise ValueError(f"{option}: {target} is a file; it must be a folder")
        if not folder and target.is_dir():
            raise ValueError(f"{option}: {target} is a folder; it must be a file to write")
        if not folder and not target.is_file():
            raise ValueError(f"{option}: {target} is not a regular file")
    ancestor = (target if folder else target.parent).resolve()
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise ValueError(f"{option}: {ancestor} is a file, so {target} cannot be made")
    if target.is_file() and not os.access(target, os.W_OK):
        raise ValueError(f"{option}: {target} cannot be written")
    try:
        with tempfile.NamedTemporaryFile(dir=ancestor, prefix=".drake-grasp-"):
            pass
    except OSError as error:
        raise ValueError(f"{option}: cannot write in {ancestor} ({error.strerror})") from None
    return target


def _check_outputs(args: argparse.Namespace) -> dict[str, Path | None]:
    """The files ``simulate`` writes, each checked, and none where another goes."""
    from .plots import PLOT_NAMES

    outputs = {option: None if path is None else check_output(path, option,
                                                               folder=option == "--plots")
               for option, path in (("--json", args.json), ("--record", args.record),
                                    ("--plots", args.plots))}
    files = {option: path.resolve() for option, path in outputs.items()
             if path is not None and option != "--plots"}
    if outputs["--plots"]:
        files.update({f"--plots ({name})": (outputs["--plots"] / name).resolve()
                      for name in PLOT_NAMES})
    seen: dict[Path, str] = {}
    for option, path in files.items():
        if path in seen:
            raise ValueError(f"{option}: {path} is also where {seen[path]} goes; give each "
                             "output its own path")
        seen[path] = option
    return {option.removeprefix("--"): path for option, path in outputs.items()}


def simulate(args: argparse.Namespace) -> int:
    """One closed-loop grasp: progress lines, a summary, and the files asked for. Exit
    status: 0 when the run completed (held or not), 1 when the simulation stopped on an
    error (the files are still written, flagged), 2 for a bad scenario or option, 130
    when interrupted (Ctrl-C)."""
    from .closed_loop import check_scenario
    from .plots import save_plots
    from .run import run_grasp

    outputs = _check_outputs(args)
    scenario = _scenario(args)
    if args.object is not None:       # another shape, where it stood, of its mass and friction
        before = scenario.object
        scenario.object = dataclasses.replace(args.object, position=before.position,
                                              yaw=before.yaw, mass=before.mass,
                                              density=before.density, friction=before.friction)
    if args.seed is not None:                       # a random place on the table
        scenario = scenario.placed_at_random(args.seed)
    if args.segmentation:
        scenario.estimator.segmentation = args.segmentation
    if args.styles:
        scenario.lookup.styles = list(args.styles)
    if args.duration is not None:
        scenario.duration = args.duration
    obj = check_scenario(scenario)
    name = args.scenario or (Path(args.scenario_file).stem if args.scenario_file
                             else "default")
    if args.print_scenario:               # a file that --scenario-file reads back
        print(scenario.to_yaml(name), end="")
        return 0
    meshcat = None
    if args.meshcat:
        from pydrake.geometry import StartMeshcat

        meshcat = StartMeshcat()
        print(f"simulate: open {meshcat.web_url()} (the run plays live, then its replay "
              "stays there)", flush=True)
    print(f"simulate: scenario {name}: {obj!r}, {scenario.estimator.segmentation} masks, "
          f"cameras at {scenario.rig.rate:g} Hz", flush=True)
    try:
        result = run_grasp(scenario=scenario, meshcat=meshcat, record=outputs["record"],
                           progress=lambda line: print(line, flush=True))
    except KeyboardInterrupt:
        print("drake-grasp simulate: interrupted; nothing written", file=sys.stderr)
        return 130
    if result.pose_error_mm is None:
        error = f"none ({result.notes['pose_error_mm']})"
    else:
        error = f"{result.pose_error_mm:.2f} mm / {result.pose_error_deg:.2f} deg"
    slip = "no hold" if result.slip_m is None else f"slip {1000 * result.slip_m:.1f} mm"
    verdict = "HELD" if result.held else f"NOT HELD ({result.reason}: {result.why})"
    print(f"simulate: {verdict}: style {result.style or '-'}, lifted "
          f"{100 * result.lift_m + 0.0:.1f} cm, {slip}, pose error at the grasp {error}, "
          f"{result.sim_time_s:.1f} s simulated in {result.wall_time_s:.1f} s (real-time "
          f"factor {result.real_time_factor:.2f}), last phase {result.phase}")
    if outputs["json"]:
        result.to_json(outputs["json"], scenario_name=name)
        print(f"simulate: wrote {outputs['json']}")
    if outputs["plots"]:
        for plot in save_plots(result, outputs["plots"], title=f"scenario {name}: {obj.name}"):
            print(f"simulate: wrote {plot}")
    if outputs["record"]:
        print(f"simulate: wrote {outputs['record']} (open it in a browser to replay the grasp)")
    if not result.completed:
        print(f"drake-grasp simulate: error: {result.failure}", file=sys.stderr, flush=True)
    if meshcat is not None:
        _serve(meshcat, args.wait)
    return 0 if result.completed else 1


def _serve(meshcat: Any, wait: float | None) -> None:
    """Keep the live Meshcat page served: for ``wait`` seconds, or until Ctrl-C."""
    import time

    if wait is not None:
        print(f"simulate: serving {meshcat.web_url()} for {wait:g} s", flush=True)
    else:
        print(f"simulate: serving {meshcat.web_url()}; press Ctrl-C to stop", flush=True)
    try:
        time.sleep(1e9 if wait is None else wait)
    except KeyboardInterrupt:
        print("simulate: stopped serving", flush=True)


def sweep(args: argparse.Namespace) -> int:
    """Many closed-loop grasps, in parallel: the trials of SWEEP.yaml (or of --objects and
    --seeds over a scenario) not yet in OUT/trials.jsonl, then OUT/summary.md,
    OUT/summary.json and plots. Rerunning the same command skips the trials done."""
    from .sweep import load_sweep, make_executor, run_sweep, sweep_from_data

    out = check_output(args.out, "--out", folder=True)
    if args.definition is not None:
        if (args.objects or args.seeds or args.scenario or args.scenario_file
                or args.scenario_text):
            raise ValueError("give a sweep file or --objects/--seeds with a scenario "
                             "(--scenario, --scenario-file, --scenario-text), not both")
        definition = load_sweep(args.definition)
        title = f"Sweep {Path(args.definition).stem}"
    else:
        data: dict[str, Any] = {"scenario": args.scenario, "scenario_file": args.scenario_file,
                                "scenario_text": args.scenario_text or ""}
        if args.objects:
            data["objects"] = args.objects.split(",")
        if args.seeds:
            data["seeds"] = args.seeds
        definition = sweep_from_data(data)
        title = f"Sweep of {args.scenario or args.scenario_file or 'default'}"
    from .sweep import TrialStore

    executor = make_executor(args.executor, args.workers, args.scheduler)
    trials = definition.trials()
    stored = len(TrialStore(out).done() & {config["key"] for config in trials})
    print(f"sweep: {len(trials)} trials"
          + (f" ({stored} already in {out / 'trials.jsonl'})" if stored else "")
          + f", {args.executor} executor"
          + (f" at {args.scheduler}" if args.scheduler else
             f", {executor.workers} workers"), flush=True)
    # A batch system's SIGTERM stops the sweep as Ctrl-C does: what is stored stays.
    previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        summary = run_sweep(definition, out, executor, progress=not args.quiet, title=title)
    except KeyboardInterrupt:
        stored = len(TrialStore(out).done() & {config["key"] for config in trials})
        print(f"drake-grasp sweep: interrupted with {stored} of {len(trials)} trials in "
              f"{out / 'trials.jsonl'}; the same command resumes", file=sys.stderr)
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)
    every = summary["all"]
    low, high = every["interval_95"]
    print(f"sweep: held {every['held']}/{every['trials']} ({100 * (every['rate'] or 0):.0f}%, "
          f"Wilson 95% [{100 * low:.0f}, {100 * high:.0f}]); wrote {out / 'trials.jsonl'}, "
          f"{out / 'summary.md'}, {out / 'summary.json'} and {len(summary['plots'])} plots")
    return 0


def _interrupt(signum: int, frame: Any) -> None:
    """A signal handler that stops the program as Ctrl-C does."""
    raise KeyboardInterrupt


def diagram(args: argparse.Namespace) -> int:
    """The closed loop's Drake diagram as a picture, and as Graphviz text beside it."""
    from .closed_loop import build_closed_loop
    from .drawing import draw_diagram, graphviz_text

    output = check_output(args.output, "--output")
    if output.suffix.lower() not in (".svg", ".png"):
        raise ValueError(f"--output must end in .svg or .png; got {args.output!r}")
    loop = build_closed_loop(_scenario(args))
    name = args.scenario_file or args.scenario or "default"
    draw_diagram(loop.diagram, output, title=f"build_closed_loop ({name})")
    print(f"diagram: wrote {output}")
    dot = output.with_suffix(".dot")
    dot.write_text(graphviz_text(loop.diagram))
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


def _object(text: str) -> "ObjectConfig":
    """An --object: a library object by name, or a family's object as FAMILY:SEED."""
    from .config import ConfigError, ObjectConfig
    from .fields import check
    from .objects import FAMILIES

    family, colon, seed = text.partition(":")
    if not colon:
        if text not in GRASPABLE:
            raise argparse.ArgumentTypeError(
                f"must be a library object ({', '.join(GRASPABLE)}) or FAMILY:SEED with a "
                f"family of {', '.join(FAMILIES)}; got {text!r}")
        return ObjectConfig(kind=text)
    try:
        return check(ObjectConfig(family=family, seed=_seed(seed)), "--object")
    except (argparse.ArgumentTypeError, ConfigError) as error:
        raise argparse.ArgumentTypeError(f"FAMILY:SEED: {error}") from None


def _duration(text: str) -> float:
    """A duration (s): a number in (0, 3600]."""
    try:
        seconds = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be seconds in (0, 3600]; got {text!r}") from None
    if not 0.0 < seconds <= 3600.0:
        raise argparse.ArgumentTypeError(f"must be seconds in (0, 3600]; got {text}")
    return seconds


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
    parser.add_argument("--version", action="version",
                        version=f"drake-grasp {__version__} "
                                f"(drake {metadata.version('drake')})")
    commands = parser.add_subparsers(dest="command", required=True)
    planner = commands.add_parser("plan", help="grasp targets of an object (sec. 8)",
                                  description=plan.__doc__)
    planner.add_argument("--object", type=_object,
                         help="a library object, or a family's as FAMILY:SEED (e.g. "
                              "revolution:12); else the scenario's object")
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
    simulation.add_argument("--object", type=_object,
                            help="the scenario's object replaced by a library object or a "
                                 "family's, FAMILY:SEED (e.g. revolution:12), where it stood")
    simulation.add_argument("--seed", type=_seed,
                            help="put the object at a random place in view, from this seed")
    simulation.add_argument("--segmentation", choices=("label", "color"),
                            help="how the estimator finds the object in the images "
                                 "(estimator.segmentation)")
    simulation.add_argument("--styles", type=int, nargs="+", choices=[1, 2, 3],
                            metavar="STYLE",
                            help="the grasp styles (1, 2, 3) the loop may take "
                                 "(lookup.styles; default: the scenario's)")
    simulation.add_argument("--print-scenario", action="store_true",
                            help="print the whole resolved scenario as YAML and stop")
    simulation.add_argument("--duration", type=_duration, metavar="SECONDS",
                            help="simulate at most this long (the scenario's duration)")
    simulation.add_argument("--meshcat", action="store_true",
                            help="serve Meshcat live; after the run its replay stays served "
                                 "until Ctrl-C (or --wait)")
    simulation.add_argument("--wait", type=_duration, metavar="SECONDS",
                            help="with --meshcat: serve this long after the run, then exit")
    simulation.add_argument("--record", metavar="FILE.html",
                            help="write a self-contained Meshcat recording of the run here")
    simulation.add_argument("--plots", metavar="FOLDER",
                            help="write PNG plots (hand pose error ε, joints, pose error) here")
    simulation.add_argument("--json", metavar="FILE.json",
                            help="write the result, its scenario and its logs here (strict JSON)")
    sweeping = commands.add_parser("sweep", help="many grasps in parallel, with a report",
                                   description=sweep.__doc__)
    sweeping.add_argument("definition", nargs="?", metavar="SWEEP.yaml",
                          help="a sweep file (a mapping under 'sweep:'; docs/sweeps.md)")
    sweeping.add_argument("--out", required=True, metavar="FOLDER",
                          help="where trials.jsonl, the summary and the plots go")
    _add_scenario_options(sweeping)
    sweeping.add_argument("--objects", metavar="KINDS",
                          help="without a sweep file: library objects, comma-separated")
    sweeping.add_argument("--seeds", metavar="A-B",
                          help="without a sweep file: random places from seeds A to B")
    sweeping.add_argument("--executor", choices=("process", "dask"), default="process",
                          help="local processes (default) or a Dask cluster")
    sweeping.add_argument("--workers", type=int, metavar="N",
                          help="processes at a time (default: one per core)")
    sweeping.add_argument("--scheduler", metavar="ADDRESS",
                          help="with --executor dask: a running scheduler (tcp://host:8786); "
                               "without it a LocalCluster is started")
    sweeping.add_argument("--quiet", action="store_true", help="no progress bar")
    drawing = commands.add_parser("diagram", help="draw the closed loop's Drake diagram",
                                  description=diagram.__doc__)
    _add_scenario_options(drawing)
    drawing.add_argument("--output", default="out/diagram.svg",
                         help="an .svg or .png path (default out/diagram.svg); the Graphviz "
                              "text goes beside it as .dot")
    args = parser.parse_args(argv)
    if args.command == "plan" and args.keep < 1:
        parser.error(f"--keep must be >= 1; got {args.keep}")
    if args.command == "simulate" and args.wait is not None and not args.meshcat:
        simulation.error("--wait is for --meshcat: it serves the live page after the run")
    try:
        return {"plan": plan, "simulate": simulate, "sweep": sweep,
                "diagram": diagram}[args.command](args)
    except BrokenPipeError:              # piped into `head`: stop quietly
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        print(f"drake-grasp {args.command}: interrupted", file=sys.stderr)
        return 130
    except (ConfigError, ValueError, RuntimeError, OSError) as error:
        print(f"drake-grasp {args.command}: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
