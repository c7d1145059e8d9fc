"""Sweeps: many grasps, in parallel, on this machine or on a Dask cluster, with progress,
resumable results and a report.

:mod:`.definition` (a base scenario and its axes, expanded into trials), :mod:`.trial`
(one trial, plain data in and out), :mod:`.executors` (local processes or Dask),
:mod:`.store` (``trials.jsonl``), :mod:`.report` (the summary). ``drake-grasp sweep`` is
:func:`run_sweep` on the command line.
"""

from pathlib import Path
from typing import Any

from .definition import Sweep, load_sweep, sweep_from_data
from .executors import DaskExecutor, ProcessExecutor, make_executor
from .report import wilson, write_summary
from .store import TrialStore
from .trial import run_trial, trial_scenario


def run_sweep(sweep: Sweep, folder: str | Path, executor: Any = None,
              progress: bool = True, title: str = "Sweep") -> dict[str, Any]:
    """Run the trials of ``sweep`` not yet in ``folder / "trials.jsonl"``, appending each
    record as it finishes, then write the summary of them all (:func:`write_summary`).

    Parameters
    ----------
    sweep : Sweep
    folder : path
        Where the records, the summary and the plots go.
    executor : ProcessExecutor or DaskExecutor, optional
        A ProcessExecutor with a worker per core by default.
    progress : bool
        Show a progress bar (tqdm, on stderr) with the count of each outcome (held, not
        held, refused: no feasible target, error: the trial raised).

    Returns
    -------
    dict
        The summary.
    """
    from tqdm import tqdm

    store = TrialStore(folder)
    trials = sweep.trials()
    keys = {config["key"] for config in trials}
    done = store.done() & keys
    todo = [config for config in trials if config["key"] not in done]
    executor = executor or ProcessExecutor()
    counts = {"held": 0, "not held": 0, "refused": 0, "error": 0}
    latest = store.latest()
    for key in done:                       # a resumed sweep counts what it has already
        outcome = latest[key]["outcome"]
        counts[outcome] += 1
    bar = tqdm(total=len(trials), initial=len(trials) - len(todo), unit="trial",
               disable=not progress, dynamic_ncols=True, postfix=counts)

    def finished(record: dict[str, Any]) -> None:
        store.append(record)
        outcome = record["outcome"]
        counts[outcome] += 1
        bar.set_postfix(counts, refresh=False)
        bar.update(1)

    try:
        if todo:
            executor.run(todo, finished)
    finally:
        bar.close()
    latest = store.latest()
    records = [latest[config["key"]] for config in trials if config["key"] in latest]
    return write_summary(folder, records, sweep, title)


__all__ = ["Sweep", "load_sweep", "sweep_from_data", "run_sweep", "run_trial",
           "trial_scenario", "ProcessExecutor", "DaskExecutor", "make_executor", "TrialStore",
           "write_summary", "wilson"]
