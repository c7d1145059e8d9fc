"""Sweeps: trials as plain data, their definition, the local and the Dask executors (a
LocalCluster, and a scheduler and workers of their own), a worker that dies, resuming,
and the report."""

import json
import os
import socket
import subprocess
import sys
import textwrap
import time

import pytest

from drake_grasp import cli
from drake_grasp.config import ConfigError
from drake_grasp.sweep import (DaskExecutor, ProcessExecutor, Sweep, TrialStore, run_sweep,
                               run_trial, sweep_from_data, wilson)

#: A short trial: the approach has begun at 0.5 s, which is enough to run everything.
SHORT = "duration: 0.5"

#: A user's surface function that kills the process it runs in.
KILLER = """
import os, signal

def surface():
    os.kill(os.getpid(), signal.SIGKILL)
"""


def test_a_sweep_expands_its_axes_into_keyed_trials():
    sweep = sweep_from_data({"objects": ["cylinder", "box"], "seeds": "3-4",
                             "grid": {"object.friction": [0.5, 0.8]},
                             "random": {"count": 2, "seed": 1,
                                        "uniform": {"object.mass": [0.1, 0.3]}},
                             "scenario_text": SHORT})
    trials = sweep.trials()
    assert len(trials) == 2 * 2 * 2 * 2
    assert len({t["key"] for t in trials}) == len(trials)
    assert trials == sweep.trials()                          # the same every time
    first = trials[0]
    assert first["object"] == "cylinder" and first["seed"] == 3
    assert set(first["overrides"]) == {"object.friction", "object.mass"}
    assert 0.1 <= first["overrides"]["object.mass"] <= 0.3
    assert json.loads(json.dumps(first)) == first            # plain data
    assert sweep.swept() == ["object", "object.friction", "object.mass"]
    # The draws are the same two for every object, seed and friction (a paired design).
    masses = {(t["object"], t["seed"], t["overrides"]["object.friction"]):
              [u["overrides"]["object.mass"] for u in trials if (u["object"], u["seed"],
               u["overrides"]["object.friction"]) == (t["object"], t["seed"],
               t["overrides"]["object.friction"])] for t in trials}
    assert len({tuple(m) for m in masses.values()}) == 1


def test_each_place_can_have_its_own_draws_and_a_vector_field_is_drawn_per_component():
    bounds = [[-0.01, 0.01], [0.0, 0.002], [-0.005, -0.001]]
    sweep = sweep_from_data({"objects": ["cylinder", "box"], "seeds": "3-5",
                             "random": {"count": 1, "seed": 2, "per_place": True, "uniform": {
                                 "object.mass": [0.1, 0.3], "object.com_offset": bounds}},
                             "scenario_text": SHORT})
    trials = sweep.trials()
    assert len(trials) == 2 * 3
    draws = {(t["object"], t["seed"]): t["overrides"] for t in trials}
    for seed in (3, 4, 5):                          # the same at a place for every object
        assert draws["cylinder", seed] == draws["box", seed]
    assert len({draws["cylinder", seed]["object.mass"] for seed in (3, 4, 5)}) == 3
    for draw in draws.values():
        offset = draw["object.com_offset"]
        assert all(low <= x <= high for x, (low, high) in zip(offset, bounds))
    assert sweep.swept() == ["object", "object.mass"]       # vectors are not binned
    with pytest.raises(ConfigError, match="per_place draws for each place: it needs"):
        sweep_from_data({"random": {"count": 1, "per_place": True,
                                    "uniform": {"object.mass": [0.1, 0.3]}}})
    with pytest.raises(ConfigError, match="or a list of them for a vector field"):
        sweep_from_data({"random": {"count": 1, "uniform": {
            "object.com_offset": [[0.0, 0.01], [0.01, 0.0]]}}})


def test_a_trial_s_key_is_what_it_simulates():
    """The wall-time limit and the names are not part of a trial's identity; two profiles
    are reported apart, under names of their own."""
    square = [[0, 0], [0.03, 0], [0.03, 0.1], [0, 0.1]]
    wide = [[0, 0], [0.04, 0], [0.04, 0.08], [0, 0.08]]
    one = sweep_from_data({"objects": [{"profile": square}, {"profile": wide}],
                           "scenario_text": SHORT, "timeout": 100}).trials()
    other = sweep_from_data({"objects": [{"profile": square}, {"profile": wide, "name": "w"}],
                             "scenario_text": SHORT, "timeout": 200}).trials()
    assert [t["key"] for t in one] == [t["key"] for t in other]
    assert [t["label"] for t in one] == ["profile 1", "profile 2"]
    assert [t["label"] for t in other] == ["profile", "w"]


@pytest.mark.parametrize("data, message", [
    ({"objets": ["box"]}, "sweep.objets is not a field of a sweep"),
    ({"seeds": "a-b"}, "sweep.seeds must be a list of distinct integers"),
    ({"seeds": "5-2"}, r"or a range 'a-b' with a <= b; got '5-2'"),
    ({"seeds": "1-"}, "sweep.seeds must be a list of distinct integers"),
    ({"seeds": "0-4294967296"}, "sweep.seeds must be a list of distinct integers"),
    ({"seeds": "0-2000000"}, "sweep.seeds: 2000001 seeds; at most 1000000"),
    ({"seeds": [1, 1]}, "sweep.seeds must be a list of distinct integers"),
    ({"scenario_text": {"rig": {"rate": 5}}}, r"sweep.scenario_text must be a string"),
    ({"scenario_file": 5}, "sweep.scenario_file must be a string"),
    ({"objects": [{"kind": "box", "friction": 0.1}]},
     r"sweep.objects\[0\].friction: an object entry gives its shape only"),
    ({"objects": ["box", "box"]}, r"sweep.objects\[1\] repeats sweep.objects\[0\]"),
    ({"objects": [3]}, r"sweep.objects\[0\] must be a library kind or an object mapping"),
    ({"grid": {"object.friction": [0.5, 0.5]}}, "sweep.grid.object.friction lists a value twice"),
    ({"grid": {"object.mass": [float("nan")]}}, "sweep.grid.object.mass: nan is not plain data"),
    ({"grid": {"object.friction": [0.5]}, "random": {"count": 1, "uniform": {
        "object.friction": [0.2, 0.4]}}}, "set the same field; vary it in one place"),
    ({"grid": {"object": [{"mass": 0.3}], "object.friction": [0.5]}},
     "set the same field; vary it in one place"),
    ({"seeds": [1], "grid": {"object.position": [[0, 0.15]]}},
     "sweep.grid.object.position and sweep.seeds both set where the object stands"),
    ({"grid": {"seed": [1, 2]}}, "sweep.grid.seed only records a seed"),
    ({"objects": ["box"], "grid": {"object.kind": ["sphere"]}},
     "sweep.grid.object.kind and sweep.objects both set the object's shape"),
    ({"random": {"count": 1, "uniform": {"object.mass": [0.1, float("inf")]}}},
     r"sweep.random.uniform.object.mass must be \[low, high\], finite"),
    ({"grid": {"object.friction": 0.5}}, "sweep.grid must map field paths to non-empty lists"),
    ({"grid": {"object.friction": [5.0]}},
     r"trial 'scenario's object, object.friction=5': object.friction must be in \[0.05, 2\]"),
    ({"grid": {"object.colour": ["red"]}}, "object.colour is not a field of object"),
    ({"objects": ["teapot"]}, "object.kind must be one of"),
    ({"random": {"count": 2, "uniform": {"object.mass": [0.3, 0.1]}}},
     r"sweep.random.uniform.object.mass must be \[low, high\]"),
    ({"timeout": 0}, "sweep.timeout must be seconds > 0"),
])
def test_a_bad_sweep_is_refused_naming_the_field(data, message):
    with pytest.raises(ConfigError, match=message):
        sweep_from_data(data)


def test_a_trial_is_plain_data_in_and_out_and_deterministic():
    (config,) = sweep_from_data({"seeds": [5], "scenario_text": SHORT}).trials()
    first, second = run_trial(config), run_trial(config)
    for record in (first, second):
        assert record["outcome"] == "not held" and record["reason"] == "not reached"
        assert json.loads(json.dumps(record, allow_nan=False)) == record
    timings = ("wall_time_s", "run_wall_time_s", "real_time_factor", "servo")  # wall times
    assert first["servo"]["solves"] == second["servo"]["solves"]
    assert {k: v for k, v in first.items() if k not in timings} == \
        {k: v for k, v in second.items() if k not in timings}


def test_what_goes_wrong_inside_a_trial_is_its_record_not_an_exception(tmp_path):
    (refused,) = sweep_from_data({"scenario_text": SHORT}).trials()
    refused["overrides"] = {"object.position": [0.44, 0.15]}     # past what the sweep checked
    record = run_trial(refused)
    assert record["outcome"] == "refused" and "overhangs the table" in record["why"]
    (slow,) = sweep_from_data({"scenario_text": "duration: 30.0", "timeout": 0.5}).trials()
    record = run_trial(slow)
    assert record["outcome"] == "not held" and record["reason"] == "timed out"


def test_wilson_intervals_agree_with_scipy():
    from scipy.stats import binomtest

    assert wilson(0, 0) == (0.0, 1.0)
    for held, trials in ((0, 5), (9, 10), (10, 10), (50, 100), (197, 200)):
        interval = binomtest(held, trials).proportion_ci(method="wilson")
        assert wilson(held, trials) == pytest.approx((interval.low, interval.high), abs=1e-12)


@pytest.mark.slow
def test_the_command_line_runs_in_processes_records_as_it_goes_and_resumes(tmp_path, capsys):
    sweep_file = tmp_path / "s.yaml"
    sweep_file.write_text(textwrap.dedent(f"""
        sweep:
          objects: [cylinder, box]
          seeds: [0, 1]
          scenario_text: "{SHORT}"
    """))
    out = tmp_path / "out"
    argv = ["sweep", str(sweep_file), "--out", str(out), "--workers", "2", "--quiet"]
    assert cli.main(argv) == 0
    records = TrialStore(out).records()
    assert len(records) == 4 and {r["outcome"] for r in records} == {"not held"}
    assert {r["object"] for r in records} == {"cylinder", "box"}
    for name in ("summary.json", "summary.md", "held_by_object.png"):
        assert (out / name).is_file(), name
    assert not (out / "pose_error.png").exists()        # no trial reached the grasp
    summary = json.loads((out / "summary.json").read_text())
    assert summary["all"]["trials"] == 4 and summary["reasons"] == {"not reached": 4}
    assert "held 0/4" in capsys.readouterr().out
    # Cut the file as an interrupted sweep would: the last record and half a line.
    lines = (out / "trials.jsonl").read_text().splitlines()
    (out / "trials.jsonl").write_text("\n".join(lines[:2]) + "\n" + lines[2][:40])
    assert cli.main(argv) == 0
    records = TrialStore(out).records()          # every line: none written twice
    assert len(records) == 4 and len({r["key"] for r in records}) == 4
    assert records[:2] == [json.loads(line) for line in lines[:2]]
    # A sweep file and scenario options together are refused, not merged.
    assert cli.main(argv + ["--scenario-text", "duration: 5"]) == 2


def test_a_resumed_sweep_runs_again_the_trials_that_timed_out_or_failed(tmp_path):
    sweep = sweep_from_data({"objects": ["cylinder", "box", "sphere"],
                             "scenario_text": SHORT})
    store = TrialStore(tmp_path)
    cylinder, box, sphere = sweep.trials()
    for config, outcome, reason in ((cylinder, "not held", "timed out"),
                                    (box, "error", "worker died"),
                                    (sphere, "refused", "refused")):
        store.append({"key": config["key"], "object": config["label"], "config": config,
                      "outcome": outcome, "reason": reason})
    assert store.done() == {sphere["key"]}
    ran = []

    class Recording:
        def run(self, trials, done):
            ran.extend(t["key"] for t in trials)
            for config in trials:
                done({"key": config["key"], "name": config["name"], "object": config["label"],
                      "config": config, "outcome": "held", "reason": ""})

    summary = run_sweep(sweep, tmp_path, Recording(), progress=False)
    assert ran == [cylinder["key"], box["key"]]
    assert summary["outcomes"] == {"held": 2, "not held": 0, "refused": 1, "error": 0}
    assert list(summary["objects"]) == ["cylinder", "box", "sphere"]   # the sweep's order
    assert summary["all"]["ran"] == 2 and summary["all"]["held_of_ran"] == 1.0


def test_the_report_gives_each_object_against_each_variable():
    from drake_grasp.sweep.report import markdown, summarize

    sweep = sweep_from_data({"objects": ["cylinder", "box"], "seeds": "0-1",
                             "grid": {"estimator.segmentation": ["label", "color"]}})
    records = []
    for config in sweep.trials():
        lost = (config["label"], config["overrides"]["estimator.segmentation"]) == ("box",
                                                                                   "color")
        records.append({"key": config["key"], "object": config["label"], "config": config,
                        "outcome": "not held" if lost else "held", "reason": ""})
    against = summarize(records, sweep)["objects_against"]["estimator.segmentation"]
    assert {name: {value: group["held"] for value, group in by_value.items()}
            for name, by_value in against.items()} == {
        "cylinder": {"color": 2, "label": 2}, "box": {"color": 0, "label": 2}}
    assert "| box, color | 0/2 |" in markdown(summarize(records, sweep), "t")


def test_paired_seeds_put_each_object_at_its_own_place():
    from drake_grasp.sweep import trial_scenario

    objects = [{"family": "revolution", "seed": 1}, {"family": "box", "seed": 2}]
    sweep = sweep_from_data({"objects": objects, "seeds": [5, 6], "pair_seeds": True})
    assert [t["name"] for t in sweep.trials()] == ["revolution_1, seed 5", "box_2, seed 6"]
    scenarios = [trial_scenario(t) for t in sweep.trials()]        # each its own shape
    assert [s.object.make().name for s in scenarios] == ["revolution_1", "box_2"]
    assert scenarios[0].object.position != scenarios[1].object.position
    with pytest.raises(ConfigError, match="needs as many seeds as objects; has 3 seeds"):
        sweep_from_data({"objects": objects, "seeds": "0-2", "pair_seeds": True})
    with pytest.raises(ConfigError, match="sweep.pair_seeds must be true or false"):
        sweep_from_data({"objects": objects, "seeds": [5, 6], "pair_seeds": "yes"})


def killing_sweep(folder):
    """A sweep of a cylinder and a surface whose function kills its process (the Sweep
    is made directly: its own check would run the function here)."""
    (folder / "killer.py").write_text(KILLER)
    return Sweep(objects=["cylinder", {"function": f"{folder}/killer.py:surface"}],
                 scenario_text=SHORT)


def check_killed(records, attempts):
    """One normal trial, and the killer's: started ``attempts`` times (None: by Dask's
    scheduler, which does not say), then recorded as an error."""
    assert len(records) == 2
    by_object = {r["config"]["object"] if isinstance(r["config"]["object"], str)
                 else "killer": r for r in records}
    assert set(by_object) == {"cylinder", "killer"}
    assert by_object["cylinder"]["outcome"] == "not held"
    killed = by_object["killer"]
    assert killed["outcome"] == "error" and killed["reason"] == "worker died"
    assert killed["attempts"] == attempts
    assert killed["why"] == ("the Dask workers running it died" if attempts is None
                             else f"the process running it died {attempts} times")


@pytest.mark.slow
def test_a_local_process_that_dies_is_retried_once_then_recorded(tmp_path):
    run_sweep(killing_sweep(tmp_path), tmp_path / "out", ProcessExecutor(2), progress=False)
    check_killed(TrialStore(tmp_path / "out").records(), attempts=2)


#: A user's surface function that never returns.
SLEEPER = """
import time

def surface():
    time.sleep(3600)
"""


@pytest.mark.slow
def test_a_trial_stuck_past_its_timeout_is_stopped_and_recorded(tmp_path):
    """Stuck before its run starts (building the object), where the run's own limit
    cannot see it; the sweep ends with no process left behind."""
    import multiprocessing

    (tmp_path / "sleeper.py").write_text(SLEEPER)
    sweep = Sweep(objects=[{"function": f"{tmp_path}/sleeper.py:surface"}], timeout=1.0)
    start = time.monotonic()
    run_sweep(sweep, tmp_path / "out", ProcessExecutor(1, grace=2.0), progress=False)
    (record,) = TrialStore(tmp_path / "out").records()
    assert (record["outcome"], record["reason"]) == ("error", "timed out"), record
    assert "its process was stopped" in record["why"]
    assert time.monotonic() - start < 60
    assert multiprocessing.active_children() == []


@pytest.mark.slow
def test_a_local_dask_cluster_of_two_worker_processes(tmp_path):
    """The same sweep on a LocalCluster: a normal trial, and one whose worker dies twice."""
    summary = run_sweep(killing_sweep(tmp_path), tmp_path / "out", DaskExecutor(workers=2),
                        progress=False)
    check_killed(TrialStore(tmp_path / "out").records(), attempts=None)
    assert summary["outcomes"] == {"held": 0, "not held": 1, "refused": 0, "error": 1}


def free_port():
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@pytest.mark.slow
def test_a_scheduler_and_workers_started_on_their_own(tmp_path):
    """A cluster as a user starts one by hand: `dask scheduler`, two `dask worker`s."""
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    env = dict(os.environ, DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES="1")
    processes = [subprocess.Popen(dask + ["--host", "127.0.0.1", "--port", str(port),
                                          "--dashboard-address", ":0"], env=env,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for _ in range(2):
            processes.append(subprocess.Popen(
                [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads",
                 "1", "--nworkers", "1", "--no-dashboard"], env=env,
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client

        with Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=120)
        sweep = sweep_from_data({"objects": ["cylinder", "box"], "scenario_text": SHORT})
        summary = run_sweep(sweep, tmp_path / "out", DaskExecutor(address), progress=False)
        assert summary["outcomes"]["not held"] == 2
        workers = {r["config"]["object"] for r in TrialStore(tmp_path / "out").records()}
        assert workers == {"cylinder", "box"}
    finally:
        for process in processes[::-1]:
            process.terminate()
            process.wait(timeout=60)


@pytest.mark.slow
@pytest.mark.parametrize("how", ["Ctrl-C", "SIGTERM"])
def test_an_interrupted_sweep_keeps_what_it_finished_and_the_same_command_resumes(tmp_path,
                                                                                   how):
    """Ctrl-C in a terminal signals the whole process group; a batch system's SIGTERM
    reaches the sweep's own process."""
    import signal

    out = tmp_path / "out"
    argv = [sys.executable, "-m", "drake_grasp", "sweep", "--objects", "cylinder,box",
            "--seeds", "0-2", "--scenario-text", SHORT, "--workers", "1", "--out", str(out),
            "--quiet"]
    sweep = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             start_new_session=True,
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 300
    while not TrialStore(out).records() and time.monotonic() < deadline:
        time.sleep(0.2)
    if how == "Ctrl-C":
        os.killpg(sweep.pid, signal.SIGINT)
    else:
        sweep.send_signal(signal.SIGTERM)
    _, err = sweep.communicate(timeout=120)
    assert sweep.returncode == 130, err
    stored = TrialStore(out).records()
    assert 1 <= len(stored) < 6 and len({r["key"] for r in stored}) == len(stored)
    assert err.strip().splitlines()[-1] == (
        f"drake-grasp sweep: interrupted with {len(stored)} of 6 trials in "
        f"{out / 'trials.jsonl'}; the same command resumes")
    resumed = subprocess.run(argv, capture_output=True, text=True, timeout=600)
    assert resumed.returncode == 0, resumed.stderr
    assert f"({len(stored)} already in" in resumed.stdout
    records = TrialStore(out).records()
    assert len(records) == 6 and len({r["key"] for r in records}) == 6
    assert records[:len(stored)] == stored          # the finished ones were not run again
