"""Runs in one process free what they built (closed_loop.release): the memory benchmark,
short, in a process of its own."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).parents[1] / "benchmarks"


@pytest.mark.slow
def test_repeated_runs_do_not_keep_their_diagrams(tmp_path):
    """Before the release, each run of 1 s kept 15 MiB (45 MiB over these three); the
    tolerance is a third of one run's leak."""
    output = tmp_path / "memory.json"
    result = subprocess.run([sys.executable, str(BENCHMARKS / "bench_memory.py"), "--runs",
                             "4", "--duration", "1.0", "--output", str(output)],
                            capture_output=True, text=True, cwd=BENCHMARKS, timeout=600)
    report = json.loads(output.read_text())
    assert report["runs"] == 4 and len(report["rss_mib"]) == 4, result.stdout
    assert report["growth_mib"] < 5.0, result.stdout
