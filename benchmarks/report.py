"""What every benchmark here shares: timing medians and the JSON report it writes."""

import json
import platform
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
