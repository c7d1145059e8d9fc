"""A sweep: a base scenario and the axes it is varied along, expanded into trials.

A sweep file holds one mapping under ``sweep:``::

    sweep:
      scenario: default            # a shipped scenario, or with ``scenario_file`` one of a file
      scenario_text: "rig: {rate: 10.0}"     # overrides for every trial
      objects: [cylinder, box, {profile: [[0, 0], [0.03, 0], [0.03, 0.1], [0, 0.1]]}]
      seeds: 0-9                   # each trial's object placed at random from its seed
      pair_seeds: false            # true: the i-th object at the i-th seed only
      grid:                        # every combination of these field values
        estimator.segmentation: [label, color]
        object.friction: [0.5, 0.8]
      random:                      # and draws of these fields, the same four for
        count: 4                   # every object, seed and grid point
        seed: 7
        uniform: {object.mass: [0.1, 0.4]}
        per_place: false           # true: each seed's place its own draws (the same for
                                   # every object and grid point)
      timeout: 600                 # wall-time limit (s) of one trial

The trials are every object × seed × grid point × draw (each object at its own seed
with ``pair_seeds``). A vector field is drawn component by component from a list of
[low, high] pairs (``object.com_offset: [[-0.005, 0.005], [-0.005, 0.005], [0, 0.01]]``);
the report sets the held rate against the scalar draws only. Each is plain data (it pickles
and it is JSON), and its ``key`` is a digest of what it simulates: a trial already in a
sweep's results is not run again (but for one that timed out or failed in error).
"""

import hashlib
import itertools
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..config import ConfigError
from ..strict_yaml import read_yaml

#: The fields of a sweep mapping.
FIELDS = ("scenario", "scenario_file", "scenario_text", "objects", "seeds", "pair_seeds",
          "grid", "random", "timeout")
#: The fields of an entry of ``objects``: its shape (the rest of ``object:`` is the
#: base scenario's, or the grid's), and the ``name`` it is reported under.
OBJECT_FIELDS = ("kind", "dimensions", "size", "profile", "function", "arguments",
                 "family", "seed", "symmetry", "name")
#: The most trials a sweep may have.
MAX_TRIALS = 1_000_000
#: Seeds are those of ``--seed``: integers in [0, 2**32).
MAX_SEED = 2**32 - 1
#: What a trial's config holds that is not what it simulates (left out of its key).
UNKEYED = ("key", "name", "label", "timeout")


@dataclass
class Sweep:
    """A base scenario and the axes it is varied along (see the module's docstring).

    Attributes
    ----------
    scenario, scenario_file, scenario_text
        The base scenario, as :func:`~drake_grasp.config.load_scenario` takes it.
    objects : list of (str or dict)
        Library kinds, or ``object:`` mappings of a scenario (a ``profile``, a
        ``function`` with its ``symmetry``...); empty: the base scenario's object.
    seeds : list of int
        Seeds of the objects' random places; empty: where the scenario puts it.
    pair_seeds : bool
        The i-th object at the i-th seed only (as many seeds as objects), instead of
        every object at every seed.
    grid : dict of field path → list of values
    random_count, random_seed : int
    random_uniform : dict of field path → (low, high), or a list of them for a vector
    random_per_place : bool
        Each seed's place its own ``random_count`` draws, drawn from (``random_seed``,
        the place's seed), instead of the same draws at every place.
    timeout : float
        Wall-time limit (s) of one trial.
    """

    scenario: str | None = None
    scenario_file: str | None = None
    scenario_text: str = ""
    objects: list[Any] = field(default_factory=list)
    seeds: list[int] = field(default_factory=list)
    pair_seeds: bool = False
    grid: dict[str, list[Any]] = field(default_factory=dict)
    random_count: int = 0
    random_seed: int = 0
    random_uniform: dict[str, Any] = field(default_factory=dict)
    random_per_place: bool = False
    timeout: float = 600.0

    def trials(self) -> list[dict[str, Any]]:
        """Every trial's config, in a fixed order (objects, then seeds, grid points and
        draws)."""
        base = {"scenario": self.scenario, "scenario_file": self.scenario_file,
                "scenario_text": self.scenario_text}
        names = list(self.grid)
        points = [dict(zip(names, values))
                  for values in itertools.product(*(self.grid[n] for n in names))] or [{}]
        draws = self.draws()
        trials = []
        seeds: list[int | None] = list(self.seeds) or [None]
        objects = self.objects or [None]
        for k, (obj, label) in enumerate(zip(objects, object_labels(objects))):
            for seed in ([seeds[k]] if self.pair_seeds else seeds):
                for point in points:
                    for draw in (self.draws(seed) if self.random_per_place else draws):
                        config = dict(base, object=obj, seed=seed,
                                      overrides=dict(point, **draw), timeout=self.timeout,
                                      label=label)
                        config["key"] = trial_key(config)
                        config["name"] = trial_name(config)
                        trials.append(config)
        return trials

    def draws(self, place: int | None = None) -> list[dict[str, Any]]:
        """The ``random_count`` draws of the ``random_uniform`` fields (one empty draw if
        there are none): those of every place, or with ``random_per_place`` those of the
        place of seed ``place``."""
        rng = np.random.default_rng(self.random_seed if place is None
                                    else [self.random_seed, place])

        def draw(bounds: Any) -> Any:
            if isinstance(bounds[0], (list, tuple)):
                return [float(rng.uniform(low, high)) for low, high in bounds]
            return float(rng.uniform(*bounds))

        return [{path: draw(bounds) for path, bounds in self.random_uniform.items()}
                for _ in range(self.random_count)] or [{}]

    def swept(self) -> list[str]:
        """The variables the report sets the held rate against: ``object`` (if there are
        several) and the field paths of the grid and the draws (not the seeds: a seed
        only names a random place)."""
        paths = list(self.grid) + [path for path, bounds in self.random_uniform.items()
                                   if not isinstance(bounds[0], (list, tuple))]
        return (["object"] if len(self.objects) > 1 else []) + paths


def trial_key(config: dict[str, Any]) -> str:
    """A digest of what a trial simulates (its config without :data:`UNKEYED`): its
    identity in a sweep's results."""
    data = {k: v for k, v in config.items() if k not in UNKEYED}
    if isinstance(data.get("object"), dict):          # an entry's name is a label too
        data["object"] = {k: v for k, v in data["object"].items() if k != "name"}
    return hashlib.sha1(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]


def object_name(obj: Any) -> str:
    """A short name of a sweep's object entry: its ``name``, its kind, its family's
    object ("revolution_12"), "profile", or its function's name."""
    if obj is None:
        return "scenario's object"
    if isinstance(obj, str):
        return obj
    if obj.get("name") or obj.get("kind"):
        return str(obj.get("name") or obj.get("kind"))
    if obj.get("family"):
        return f"{obj['family']}_{obj.get('seed', 0)}"
    if obj.get("profile"):
        return "profile"
    return str(obj.get("function", "?")).rpartition(":")[2].rpartition(".")[2] or "?"


def object_labels(objects: list[Any]) -> list[str]:
    """The name each object entry is reported under: :func:`object_name`, numbered where
    two entries would share one ("profile 1", "profile 2")."""
    names = [object_name(obj) for obj in objects]
    return [f"{name} {names[:i + 1].count(name)}" if names.count(name) > 1 else name
            for i, name in enumerate(names)]


def trial_name(config: dict[str, Any]) -> str:
    """A readable name: the object, the seed and the overrides."""
    parts = [config.get("label") or object_name(config["object"])]
    if config["seed"] is not None:
        parts.append(f"seed {config['seed']}")
    parts += [f"{path}={value:.4g}" if isinstance(value, float) else f"{path}={value}"
              for path, value in config["overrides"].items()]
    return ", ".join(parts)


def parse_seeds(value: Any) -> list[int]:
    """Seeds from a list of distinct integers or a range "a-b" (both ends included), each
    in [0, 2**32)."""
    what = (f"sweep.seeds must be a list of distinct integers in [0, {MAX_SEED}] or a range "
            f"'a-b' with a <= b; got {value!r}")
    if isinstance(value, int) and not isinstance(value, bool):
        value = [value]
    if isinstance(value, str):
        low, dash, high = value.partition("-")
        try:
            first, last = int(low), int(high) if dash else int(low)
        except ValueError:
            raise ConfigError(what) from None
        if not 0 <= first <= last <= MAX_SEED:
            raise ConfigError(what)
        if last - first >= MAX_TRIALS:
            raise ConfigError(f"sweep.seeds: {last - first + 1} seeds; at most {MAX_TRIALS}")
        return list(range(first, last + 1))
    if not (isinstance(value, list) and value and all(
            isinstance(s, int) and not isinstance(s, bool) and 0 <= s <= MAX_SEED
            for s in value) and len(set(value)) == len(value)):
        raise ConfigError(what)
    return list(value)


def _json_value(path: str, value: Any) -> None:
    """Refuse a grid value that is not plain JSON data, naming its field."""
    try:
        json.dumps(value, allow_nan=False)
    except (TypeError, ValueError):
        raise ConfigError(f"sweep.grid.{path}: {value!r} is not plain data (finite numbers, "
                          "strings, booleans, and lists and mappings of them)") from None


def _check_paths(sweep: "Sweep") -> None:
    """Refuse field paths that would overwrite one another, or a place and seeds."""
    paths = [("sweep.grid", path) for path in sweep.grid] + [
        ("sweep.random.uniform", path) for path in sweep.random_uniform]
    for i, (where, path) in enumerate(paths):
        for other_where, other in paths[i + 1:]:
            if path == other or other.startswith(path + ".") or path.startswith(other + "."):
                raise ConfigError(f"{other_where}.{other} and {where}.{path} set the same "
                                  "field; vary it in one place")
        if path == "seed":
            raise ConfigError(f"{where}.seed only records a seed; vary the place with "
                              "sweep.seeds")
        if sweep.seeds and path in ("object", "object.position", "object.yaw"):
            raise ConfigError(f"{where}.{path} and sweep.seeds both set where the object "
                              "stands; use one")
        shape = path.partition(".")[2] if path.startswith("object.") else ""
        if sweep.objects and (path == "object" or shape.split(".")[0] in OBJECT_FIELDS):
            raise ConfigError(f"{where}.{path} and sweep.objects both set the object's "
                              "shape; use one")


def _objects(value: Any) -> list[Any]:
    """The object entries: library kinds, or mappings of shape fields."""
    if not isinstance(value, list):
        raise ConfigError("sweep.objects must be a list of library kinds or object mappings")
    for i, obj in enumerate(value):
        if isinstance(obj, dict):
            unknown = [str(k) for k in obj if k not in OBJECT_FIELDS]
            if unknown:
                raise ConfigError(
                    f"sweep.objects[{i}].{unknown[0]}: an object entry gives its shape only "
                    f"({', '.join(OBJECT_FIELDS)}); vary the rest with sweep.grid (e.g. "
                    f"object.{unknown[0]}: [...])")
            if "name" in obj and not (isinstance(obj["name"], str) and obj["name"]):
                raise ConfigError(f"sweep.objects[{i}].name must be a non-empty string")
        elif not isinstance(obj, str):
            raise ConfigError(f"sweep.objects[{i}] must be a library kind or an object "
                              f"mapping; got {obj!r}")
        for j in range(i):
            if value[j] == obj:
                raise ConfigError(f"sweep.objects[{i}] repeats sweep.objects[{j}]")
    return value


def sweep_from_data(data: Any, where: str = "sweep") -> Sweep:
    """A Sweep from the mapping under ``sweep:`` (already read), checked field by field
    and then by expanding every trial's scenario once.

    Raises
    ------
    ConfigError
        Naming the field (``sweep.grid.object.friction``) or the trial.
    """
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: a sweep file holds one mapping under 'sweep:'")
    unknown = [str(k) for k in data if k not in FIELDS]
    if unknown:
        raise ConfigError(f"sweep.{unknown[0]} is not a field of a sweep; its fields: "
                          f"{', '.join(FIELDS)}")
    for name in ("scenario", "scenario_file", "scenario_text"):
        if data.get(name) is not None and not isinstance(data[name], str):
            raise ConfigError(f"sweep.{name} must be a string; got {data[name]!r}"
                              + (" (quote the YAML)" if name == "scenario_text" else ""))
    sweep = Sweep(scenario=data.get("scenario"), scenario_file=data.get("scenario_file"),
                  scenario_text=data.get("scenario_text") or "")
    if sweep.scenario_file and not Path(sweep.scenario_file).is_absolute() \
            and Path(where).is_file():          # relative to the sweep file's folder
        sweep.scenario_file = str(Path(where).resolve().parent / sweep.scenario_file)
    sweep.objects = _objects(data.get("objects") or [])
    if data.get("seeds") is not None:
        sweep.seeds = parse_seeds(data["seeds"])
    pair = data.get("pair_seeds", False)
    if not isinstance(pair, bool):
        raise ConfigError(f"sweep.pair_seeds must be true or false; got {pair!r}")
    if pair and len(sweep.seeds) != len(sweep.objects):
        raise ConfigError(f"sweep.pair_seeds puts the i-th object at the i-th seed: it needs "
                          f"as many seeds as objects; has {len(sweep.seeds)} seeds and "
                          f"{len(sweep.objects)} objects")
    sweep.pair_seeds = pair
    grid = data.get("grid") or {}
    if not isinstance(grid, dict) or not all(isinstance(v, list) and v for v in grid.values()):
        raise ConfigError("sweep.grid must map field paths to non-empty lists of values")
    for path, values in grid.items():
        for value in values:
            _json_value(str(path), value)
        if len({json.dumps(v, sort_keys=True) for v in values}) < len(values):
            raise ConfigError(f"sweep.grid.{path} lists a value twice")
    sweep.grid = {str(k): v for k, v in grid.items()}
    random = data.get("random") or {}
    if not isinstance(random, dict) or set(random) - {"count", "seed", "uniform", "per_place"}:
        raise ConfigError("sweep.random must be a mapping of count, seed, uniform and "
                          "per_place")
    per_place = random.get("per_place", False)
    if not isinstance(per_place, bool):
        raise ConfigError(f"sweep.random.per_place must be true or false; got {per_place!r}")
    if per_place and not sweep.seeds:
        raise ConfigError("sweep.random.per_place draws for each place: it needs sweep.seeds")
    sweep.random_per_place = per_place
    sweep.random_count = random.get("count", 0)
    sweep.random_seed = random.get("seed", 0)
    uniform = random.get("uniform") or {}
    for name, value in (("count", sweep.random_count), ("seed", sweep.random_seed)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise ConfigError(f"sweep.random.{name} must be an integer >= 0; got {value!r}")
    if not isinstance(uniform, dict):
        raise ConfigError("sweep.random.uniform must map field paths to [low, high]")
    def interval(bounds: Any) -> bool:
        return (isinstance(bounds, list) and len(bounds) == 2 and all(
            isinstance(b, (int, float)) and not isinstance(b, bool) and np.isfinite(b)
            for b in bounds) and bounds[0] < bounds[1])

    for path, bounds in uniform.items():
        vector = isinstance(bounds, list) and bool(bounds) and all(
            isinstance(b, list) for b in bounds)
        if not (all(interval(b) for b in bounds) if vector else interval(bounds)):
            raise ConfigError(f"sweep.random.uniform.{path} must be [low, high], finite, "
                              f"with low < high, or a list of them for a vector field; got "
                              f"{bounds!r}")
    sweep.random_uniform = {
        str(k): ([(float(a), float(b)) for a, b in v] if isinstance(v[0], list)
                 else (float(v[0]), float(v[1]))) for k, v in uniform.items()}
    if uniform and not sweep.random_count:
        raise ConfigError("sweep.random.count must be > 0 with sweep.random.uniform")
    timeout = data.get("timeout", 600.0)
    if isinstance(timeout, bool) or not isinstance(timeout, (int, float)) or not timeout > 0:
        raise ConfigError(f"sweep.timeout must be seconds > 0; got {timeout!r}")
    sweep.timeout = float(timeout)
    _check_paths(sweep)
    count = (max(len(sweep.objects), 1) * (1 if pair else max(len(sweep.seeds), 1))
             * int(np.prod([len(v) for v in sweep.grid.values()])) * max(sweep.random_count, 1))
    if count > MAX_TRIALS:
        raise ConfigError(f"sweep: {count} trials; at most {MAX_TRIALS}")
    check_trials(sweep)
    return sweep


def check_trials(sweep: Sweep) -> None:
    """Expand each distinct object, grid point and draw into its scenario once (not its
    seeds): a bad value is refused before any trial runs, naming the field."""
    from .trial import trial_scenario

    seen = set()
    for config in sweep.trials():
        signature = json.dumps([config["object"], config["overrides"]], sort_keys=True)
        if signature in seen:
            continue
        seen.add(signature)
        try:
            trial_scenario(config)
        except ConfigError as error:
            raise ConfigError(f"sweep: trial '{config['name']}': {error}") from None


def load_sweep(path: str | Path) -> Sweep:
    """The sweep of a YAML file (a mapping under ``sweep:``).

    Raises
    ------
    ConfigError
        For a missing file, YAML that does not parse, or a bad field (named).
    """
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"no sweep file {path}")
    data = read_yaml(path.read_text(), str(path))
    if not isinstance(data, dict) or set(data) != {"sweep"}:
        raise ConfigError(f"{path} must hold one mapping under 'sweep:'")
    return sweep_from_data(data["sweep"], str(path))


__all__ = ["Sweep", "load_sweep", "sweep_from_data", "trial_key", "trial_name", "object_name",
           "object_labels", "check_trials", "parse_seeds", "FIELDS", "OBJECT_FIELDS",
           "MAX_TRIALS", "UNKEYED"]
