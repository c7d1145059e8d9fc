"""What every benchmark here shares: timing medians and the JSON report it writes."""

import argparse
import json
import platform
import shutil
import statistics
import sys
import time
from datetime import datetime, timezone
from importlib import metadata

import numpy as np


def median_seconds(function, repeats, calls=1):
    """Median over ``repeats`` of the mean time of ``calls`` back-to-back calls, after one
    warm-up call (kingdon generates code on first use; caches fill)."""
    function()
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            function()
        samples.append((time.perf_counter() - start) / calls)
    return statistics.median(samples)


def write_report(path, benchmark, targets, **fields):
    """Write the JSON report: the date, the machine, ``fields`` and the targets
    [(what, goal, measured, met)]; print where. Returns the exit status (1 if a target
    was missed)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({
        "benchmark": benchmark,
        "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "machine": {"python": sys.version.split()[0], "platform": platform.platform(),
                    "numpy": np.__version__, "drake": metadata.version("drake")},
        **fields,
        "targets": [{"what": w, "goal": g, "measured": m, "met": bool(ok)}
                    for w, g, m, ok in targets],
    }, indent=2) + "\n")
    print(f"\nwrote {path}")
    return 0 if all(ok for *_, ok in targets) else 1


def sweep_arguments(description, sweeps, argv=None):
    """The command line of a benchmark made of named sweeps: ``--sweeps`` (which to run),
    ``--workers``, ``--resume``."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--sweeps", nargs="+", choices=sweeps, default=list(sweeps))
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--resume", action="store_true",
                        help="keep the trials already in the results folders")
    return parser.parse_args(argv)


def run_sweeps(names, sweeps_folder, results_folder, executor, title, resume=False):
    """Run each named sweep file of ``sweeps_folder`` into its folder of
    ``results_folder`` (emptied first unless ``resume``), printing its summary."""
    from drake_grasp.sweep import load_sweep, run_sweep

    for name in names:
        folder = results_folder / name
        if folder.exists() and not resume:
            shutil.rmtree(folder)
        run_sweep(load_sweep(sweeps_folder / f"{name}.yaml"), folder, executor,
                  title=f"{title}: {name}")
        print((folder / "summary.md").read_text())


def by(rows, path):
    """Trial records grouped by the value (as text) of one of their overrides."""
    out = {}
    for row in rows:
        out.setdefault(str(row["config"]["overrides"].get(path)), []).append(row)
    return out
