"""Where a sweep's trials run: local processes, or the workers of a Dask cluster.

Drake runs a Python diagram on one thread (the GIL), so a trial gets a process of its
own. Both executors hand each finished record to ``done`` as it arrives. A trial whose
process dies (a crash in native code, a worker killed by its cluster) is started once
more; a second death records it as an error and the sweep goes on. Whatever else a
trial's process raises becomes an error record too.
"""

import multiprocessing
import os
import time
import traceback
from collections import Counter, deque
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from .trial import run_trial

#: How many times a trial is started before the death of its process counts against it.
ATTEMPTS = 2
#: The local executor stops a trial's process once the trial has run this long (s) past
#: its ``timeout`` (the run itself stops at its timeout between two steps; this catches a
#: trial stuck elsewhere, e.g. planning the targets of a new surface).
GRACE = 60.0

Done = Callable[[dict[str, Any]], None]


def died(config: dict[str, Any], attempts: int | None, where: str) -> dict[str, Any]:
    """The record of a trial whose process died (``attempts`` times, if known)."""
    times = f" {attempts} times" if attempts else ""
    return {"key": config["key"], "name": config["name"], "object": config.get("label"),
            "config": config, "outcome": "error", "reason": "worker died",
            "attempts": attempts, "why": f"the {where} running it died{times}",
            "wall_time_s": 0.0}


def raised(config: dict[str, Any], error: BaseException, where: str) -> dict[str, Any]:
    """The record of a trial whose process raised ``error`` outside the trial."""
    return {"key": config["key"], "name": config["name"], "object": config.get("label"),
            "config": config, "outcome": "error", "reason": "error",
            "why": f"{type(error).__name__} from the {where}: {error}".splitlines()[0],
            "traceback": "".join(traceback.format_exception(error)), "wall_time_s": 0.0}


def _workers(workers: int | None) -> int:
    """``workers``, checked, or one per core."""
    workers = (os.cpu_count() or 1) if workers is None else workers
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"--workers must be an integer >= 1; got {workers!r}")
    return workers


class ProcessExecutor:
    """Trials in local processes, ``workers`` at a time (default: one per core).

    Each worker is a process of its own (started once, by "spawn", and reused), so a
    process that dies takes only its own trial with it; the trial is started again in a
    new process, once. A trial still running ``grace`` seconds past its ``timeout``
    has its process stopped and is recorded as timed out. When the sweep stops (Ctrl-C,
    an error), the processes still running a trial are stopped with it."""

    def __init__(self, workers: int | None = None, grace: float = GRACE) -> None:
        self.workers = _workers(workers)
        self.grace = grace
        self._context = multiprocessing.get_context("spawn")

    def _pool(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(max_workers=1, mp_context=self._context)

    def run(self, trials: list[dict[str, Any]], done: Done) -> None:
        """Run ``trials``; ``done(record)`` as each finishes."""
        pending = deque(trials)
        attempts: Counter = Counter()
        slots = [self._pool() for _ in range(min(self.workers, len(trials)))]
        running: dict[Future, tuple[int, dict[str, Any], float]] = {}

        def start(slot: int) -> None:
            config = pending.popleft()
            attempts[config["key"]] += 1
            running[slots[slot].submit(run_trial, config)] = (slot, config, time.monotonic())

        def replace(slot: int) -> None:
            _stop(slots[slot])
            slots[slot] = self._pool()

        try:
            for slot in range(len(slots)):
                if pending:
                    start(slot)
            while running:
                finished, _ = wait(running, timeout=1.0, return_when=FIRST_COMPLETED)
                for future in finished:
                    slot, config, _ = running.pop(future)
                    try:
                        record = future.result()
                    except BrokenProcessPool:       # the worker process died
                        replace(slot)
                        if attempts[config["key"]] < ATTEMPTS:
                            pending.appendleft(config)
                            start(slot)
                            continue
                        record = died(config, attempts[config["key"]], "process")
                    except Exception as error:      # e.g. a record that does not pickle
                        record = raised(config, error, "worker process")
                    record["attempts"] = attempts[config["key"]]
                    done(record)
                    if pending:
                        start(slot)
                now = time.monotonic()
                for future, (slot, config, started) in list(running.items()):
                    limit = config.get("timeout")
                    if limit is not None and now - started > limit + self.grace:
                        del running[future]
                        replace(slot)
                        done({"key": config["key"], "name": config["name"],
                              "object": config.get("label"), "config": config,
                              "outcome": "error", "reason": "timed out",
                              "why": f"still running {limit + self.grace:g} s after it started "
                                     f"(timeout {limit:g} s); its process was stopped",
                              "attempts": attempts[config["key"]],
                              "wall_time_s": now - started})
                        if pending:
                            start(slot)
        finally:
            for pool in slots:
                _stop(pool)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Shut ``pool`` down now, stopping the process of a trial it is running (the
    standard shutdown would wait for the trial to end): terminated, killed if it is still
    alive 10 s later, and only then the pool shut down, waiting for its manager thread.
    (Shut down without waiting while a worker ends abnormally, CPython's manager thread
    can still write to the pool's closed pipes, CPython gh-132969: a sweep stopped by
    SIGTERM once ended on "OSError: [Errno 9] Bad file descriptor".)"""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=10)
        if process.is_alive():
            process.kill()
            process.join(timeout=10)
    pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor:
    """Trials on the workers of a Dask cluster: the one at ``address``
    ("tcp://host:8786"), or, without one, a LocalCluster of ``workers`` processes (one
    thread each) started for the sweep.

    The scheduler reruns a trial whose worker died; with ``allowed-failures`` at 1 (set
    here for a LocalCluster; for a cluster of your own, start its scheduler with
    ``DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES=1``) a second death fails it. The
    scheduler does the retries, so a record's ``attempts`` is null; and only the run's
    own limit (between two steps) bounds a trial's time. The workers need drake_grasp
    installed, and a trial's user function importable there."""

    def __init__(self, address: str | None = None, workers: int | None = None) -> None:
        self.address = address
        self.workers = _workers(workers)

    def run(self, trials: list[dict[str, Any]], done: Done) -> None:
        """Run ``trials``; ``done(record)`` as each finishes."""
        import dask
        from distributed import Client, LocalCluster, as_completed
        from distributed.scheduler import KilledWorker

        cluster = client = None
        try:
            with dask.config.set({"distributed.scheduler.allowed-failures": ATTEMPTS - 1}):
                if not self.address:
                    cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1,
                                           processes=True, dashboard_address=None)
                client = Client(self.address or cluster)
            futures = {client.submit(run_trial, config, key=f"trial-{config['key']}",
                                     pure=False): config for config in trials}
            for future in as_completed(futures):
                config = futures[future]
                try:
                    record = future.result()
                except KilledWorker:
                    record = died(config, None, "Dask workers")
                except Exception as error:          # e.g. drake_grasp missing on a worker
                    record = raised(config, error, "Dask worker")
                record["attempts"] = None
                done(record)
                future.release()
        finally:
            if client is not None:
                client.close()
            if cluster is not None:
                cluster.close()


def make_executor(kind: str, workers: int | None = None,
                  scheduler: str | None = None) -> "ProcessExecutor | DaskExecutor":
    """The executor named ``kind``: "process" or "dask"."""
    if kind == "process":
        if scheduler:
            raise ValueError("--scheduler is for --executor dask")
        return ProcessExecutor(workers)
    if kind == "dask":
        return DaskExecutor(scheduler, workers)
    raise ValueError(f"--executor must be 'process' or 'dask'; got {kind!r}")


__all__ = ["ProcessExecutor", "DaskExecutor", "make_executor", "ATTEMPTS", "GRACE", "died",
           "raised"]
