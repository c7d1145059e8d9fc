"""The Scenario: one closed-loop grasp as data, in nested typed configs, one per
component, as Drake's own examples do it (hardware_sim, the manipulation course's
station): the object and the table, the stereo rig, the estimator, the target lookup,
the sequencer, the finger controller and the wrist, and Drake's own
``MultibodyPlantConfig`` and ``SimulatorConfig``.

Scenarios are read with Drake's ``yaml_load_typed``: defaults, then a named scenario
of a file, then ``--scenario-text`` overrides. A file maps names to scenarios; the ones
that ship with the package (:func:`shipped_scenarios`) are found by name from any folder.
Every value is checked once, before anything is built, and a bad one is named by its
path (``object.yaw``): the YAML is first read strictly (duplicate keys, unknown fields
and wrong types refused), then loaded, then every field's range is checked
(:mod:`drake_grasp.fields`).
"""

import copy
import importlib
import importlib.util
import re
import sys
import types
import typing
from dataclasses import dataclass, field, fields, is_dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig

from .cga import rotation_matrix
from .fields import ConfigError, check, choice, number, numbers
from .objects import GRASPABLE, ParametricSurface, Symmetry, make_object, surface_of_revolution
from .perception import EstimatorConfig
from .perception.rig import RigConfig
from .policy import FingerConfig, LookupConfig, SequencerConfig
from .wrist import WristConfig

#: The folder of the scenarios that ship with the package.
SCENARIOS = Path(__file__).resolve().parent / "scenarios"


@dataclass
class SymmetryConfig:
    """An object's symmetry group (:class:`~drake_grasp.objects.Symmetry`), declared."""

    #: "none", "discrete", "axial" (every turn about ``axis``) or "spherical".
    kind: str = choice("none", ("none", "discrete", "axial", "spherical"))
    #: The axis of an axial symmetry (object frame).
    axis: list[float] = numbers([0.0, 0.0, 1.0], size=3, low=-1e3, high=1e3)
    #: The point (m, object frame) every symmetry fixes.
    center: list[float] = numbers([0.0, 0.0, 0.0], size=3, low=-10.0, high=10.0, unit="m")
    #: The group's other discrete turns as rotation vectors (axis times angle, rad),
    #: the identity implied: [[3.14159, 0, 0]] is a turn-over about x.
    rotations: list[list[float]] = field(default_factory=list)

    def check_more(self, path: str) -> None:
        for k, vector in enumerate(self.rotations):
            if len(vector) != 3 or not np.all(np.isfinite(vector)):
                raise ConfigError(f"{path}.rotations[{k}] must be a rotation vector of 3 "
                                  f"finite numbers (rad); got {vector!r}")
        if self.kind == "axial" and not np.linalg.norm(self.axis) > 0:
            raise ConfigError(f"{path}.axis must not be zero for an axial symmetry")

    def make(self) -> Symmetry:
        extras = [rotation_matrix(v, np.linalg.norm(v)) if np.linalg.norm(v) else np.eye(3)
                  for v in self.rotations]
        return Symmetry(self.kind, axis=np.asarray(self.axis) if self.kind == "axial" else None,
                        rotations=np.stack([np.eye(3)] + extras),
                        center=np.asarray(self.center, dtype=float))


@dataclass
class ObjectConfig:
    """The object to grasp and where it stands. Its shape is one of: a library ``kind``
    (with its ``dimensions``, a box's ``size``), a surface-of-revolution ``profile``, or
    a user's ``function`` (``"package.module:callable"`` or ``"path/to/file.py:callable"``
    returning a ParametricSurface, called with ``arguments``). With none, the library's
    cylinder."""

    kind: str = choice("", ("",) + GRASPABLE)
    #: The library constructor's keyword dimensions (m), e.g. {radius: 0.03}.
    dimensions: dict[str, float] = field(default_factory=dict)
    #: A box's edge lengths (m).
    size: list[float] = numbers([], size=None, low=0.0, low_open=True, high=1.0, unit="m")
    #: (radius, height) points (m) of a solid of revolution's profile about z.
    profile: list[list[float]] = field(default_factory=list)
    function: str = ""
    #: Keyword arguments of ``function``.
    arguments: dict[str, float] = field(default_factory=dict)
    #: Declares the object's symmetry (the shape's own when null).
    symmetry: SymmetryConfig | None = None
    mass: float = number(0.2, low=0.005, high=6.0, unit="kg")
    #: Coulomb friction of the object, and of the table unless ``table.friction`` says.
    friction: float = number(0.8, low=0.05, high=2.0)
    #: Where it stands on the table (x, y in m, world frame) ...
    position: list[float] = numbers([0.0, 0.15], size=2, low=-2.0, high=2.0, unit="m")
    #: ... and its yaw (rad) about the table's normal.
    yaw: float = number(0.0, low=-2 * np.pi, high=2 * np.pi, unit="rad")

    def check_more(self, path: str) -> None:
        given = [name for name, value in (("kind", self.kind), ("profile", self.profile),
                                          ("function", self.function)) if value]
        if len(given) > 1:
            raise ConfigError(f"{' and '.join(f'{path}.{g}' for g in given)} are both set: "
                              "the object is one of a library kind, a profile or a "
                              "function (set the others to \"\" or [])")
        if (self.dimensions or self.size) and given and given[0] != "kind":
            raise ConfigError(f"{path}.dimensions and {path}.size are for a library kind; "
                              f"this object is a {given[0]}")
        if self.arguments and not self.function:
            raise ConfigError(f"{path}.arguments are for a function; none is given")
        for name, value in self.dimensions.items():
            if not (np.isfinite(value) and 0 < value <= 1.0):
                raise ConfigError(f"{path}.dimensions.{name} must be a length in (0, 1] m; "
                                  f"got {value!r}")
        for k, point in enumerate(self.profile):
            if len(point) != 2 or not np.all(np.isfinite(point)) or point[0] < 0:
                raise ConfigError(f"{path}.profile[{k}] must be (radius >= 0, height) in m; "
                                  f"got {point!r}")
        if self.function and ":" not in self.function:
            raise ConfigError(f"{path}.function must read 'module:callable' or "
                              f"'file.py:callable'; got {self.function!r}")

    def make(self) -> ParametricSurface:
        """The object's ParametricSurface (its declared symmetry in place of its own)."""
        if self.function:
            surface = _call_function(self.function, self.arguments)
        elif self.profile:
            surface = surface_of_revolution(self.profile)
        else:
            dimensions: dict[str, Any] = dict(self.dimensions)
            if self.size:
                dimensions["size"] = tuple(self.size)
            surface = make_object(self.kind or "cylinder", **dimensions)
        if self.symmetry is not None:
            surface = copy.copy(surface)
            surface.symmetry = self.symmetry.make()
        return surface


def _call_function(reference: str, arguments: dict[str, float]) -> ParametricSurface:
    """Import and call a user's surface function, "module:name" or "file.py:name"; the
    current folder is on the import path (as for ``python -m``)."""
    module_name, _, name = reference.rpartition(":")
    try:
        if module_name.endswith(".py"):
            path = Path(module_name).expanduser().resolve()
            if not path.is_file():
                raise ConfigError(f"object.function: no file {path}")
            spec = importlib.util.spec_from_file_location(path.stem, path)
            if spec is None or spec.loader is None:
                raise ConfigError(f"object.function: {path} is not a Python module")
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
        else:
            if "" not in sys.path and str(Path.cwd()) not in sys.path:
                sys.path.insert(0, str(Path.cwd()))
            module = importlib.import_module(module_name)
    except ConfigError:
        raise
    except Exception as error:                  # the user's module failed to import
        raise ConfigError(f"object.function: cannot import {module_name!r}: "
                          f"{type(error).__name__}: {error}") from None
    function = getattr(module, name, None)
    if not callable(function):
        raise ConfigError(f"object.function: {module_name!r} has no callable {name!r}")
    try:
        surface = function(**arguments)
    except Exception as error:
        raise ConfigError(f"object.function: {reference}({', '.join(arguments)}) failed: "
                          f"{type(error).__name__}: {error}") from None
    if not isinstance(surface, ParametricSurface):
        raise ConfigError(f"object.function: {reference} must return a ParametricSurface "
                          f"(drake_grasp.objects.from_function); got {type(surface).__name__}")
    return surface


@dataclass
class TableConfig:
    """The table the object stands on: its top is the plane z = 0 of the world."""

    #: Length (x) and width (y) of the top (m), centred on the world's origin.
    size: list[float] = numbers([0.9, 0.9], size=2, low=0.1, high=5.0, unit="m")
    thickness: float = number(0.05, low=0.005, high=1.0, unit="m")
    #: RGBA in [0, 1]: grey-blue, with no orange in it, so colour segmentation does not
    #: take it for the object (a brown one did, and the object was never found).
    color: list[float] = numbers([0.45, 0.5, 0.55, 1.0], size=4, low=0.0, high=1.0)
    #: Coulomb friction of the top; null: the object's (so the pair's is the object's).
    friction: float | None = None

    def check_more(self, path: str) -> None:
        if self.friction is not None and not (np.isfinite(self.friction)
                                              and 0.05 <= self.friction <= 2.0):
            raise ConfigError(f"{path}.friction must be null or in [0.05, 2]; got "
                              f"{self.friction!r}")


@dataclass
class Disturbance:
    """Move the object by ``offset`` (dx, dy in m, dyaw in rad) at ``time`` s (the
    paper's fig. 17)."""

    time: float = number(0.0, low=0.0, high=3600.0, unit="s")
    offset: list[float] = numbers([0.0, 0.0, 0.0], size=3, low=-1.0, high=1.0)


def _plant_config() -> MultibodyPlantConfig:
    return MultibodyPlantConfig(time_step=0.002, discrete_contact_approximation="sap")


@dataclass
class Scenario:
    """One closed-loop grasp (sec. 9). Each field is a component's config; the
    defaults are the default scenario."""

    object: ObjectConfig = field(default_factory=ObjectConfig)
    table: TableConfig = field(default_factory=TableConfig)
    rig: RigConfig = field(default_factory=RigConfig)
    estimator: EstimatorConfig = field(default_factory=EstimatorConfig)
    lookup: LookupConfig = field(default_factory=LookupConfig)
    sequencer: SequencerConfig = field(default_factory=SequencerConfig)
    fingers: FingerConfig = field(default_factory=FingerConfig)
    wrist: WristConfig = field(default_factory=WristConfig)
    #: The period (s) of the target lookup, the sequencer, the finger controller and
    #: the logs: they tick together.
    control_period: float = number(0.01, low=1e-4, high=0.1, unit="s")
    #: Drake's plant: a discrete step (s) and SAP, which the hand's couplers and PD
    #: actuators need.
    plant: MultibodyPlantConfig = field(default_factory=_plant_config)
    simulator: SimulatorConfig = field(default_factory=SimulatorConfig)
    #: Longest simulated time (s); a run ends earlier once the grasp is done.
    duration: float = number(30.0, low=0.0, low_open=True, high=3600.0, unit="s")
    #: The seed of the last :meth:`placed_at_random` (for the record: the run is
    #: deterministic).
    seed: int = number(0, low=0, high=2**32 - 1, integer=True)
    disturbances: list[Disturbance] = field(default_factory=list)

    def check_more(self, path: str) -> None:
        plant = self.plant
        if not (np.isfinite(plant.time_step) and 1e-4 <= plant.time_step <= 0.01):
            raise ConfigError(f"plant.time_step must be in [0.0001, 0.01] s (a discrete "
                              f"plant); got {plant.time_step!r}")
        if plant.discrete_contact_approximation not in ("sap", "lagged", "similar"):
            raise ConfigError("plant.discrete_contact_approximation must be 'sap', "
                              "'lagged' or 'similar' (the hand's couplers need SAP); got "
                              f"{plant.discrete_contact_approximation!r}")
        if self.simulator.target_realtime_rate < 0 or not np.isfinite(
                self.simulator.target_realtime_rate):
            raise ConfigError("simulator.target_realtime_rate must be >= 0 (0: as fast as "
                              f"it can); got {self.simulator.target_realtime_rate!r}")

    def placed_at_random(self, seed: int | np.random.Generator) -> "Scenario":
        """This scenario with the object at a random place in the rig's view (x within
        ±6 cm, y 10-20 cm) and a random yaw, drawn from ``seed`` (an int, or a
        numpy Generator to draw from in turn)."""
        rng = np.random.default_rng(seed)      # a Generator passes through unchanged
        position = [float(rng.uniform(-0.06, 0.06)), float(rng.uniform(0.10, 0.20))]
        placed = replace(self.object, position=position, yaw=float(rng.uniform(-np.pi, np.pi)))
        return replace(self, object=placed,
                       seed=int(seed) if isinstance(seed, (int, np.integer)) else self.seed)

    def make_object(self) -> ParametricSurface:
        """The scenario's ParametricSurface."""
        return self.object.make()

    def to_yaml(self) -> str:
        """The whole scenario as YAML (every field, defaults included)."""
        return yaml_dump_typed(self)

    def check(self) -> "Scenario":
        """Check every field (:func:`drake_grasp.fields.check`) and that the object can be
        made; returns the scenario. Raises ConfigError naming the bad field."""
        check(self)
        try:
            self.make_object()
        except ConfigError:
            raise
        except ValueError as error:
            raise ConfigError(f"object: {error}") from None
        return self


# ---- reading scenarios --------------------------------------------------------------------

class _StrictLoader(yaml.SafeLoader):
    """A YAML loader that refuses a key given twice in one mapping."""


def _mapping(loader: _StrictLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise ConfigError(f"duplicate key {key!r} (line {key_node.start_mark.line + 1})")
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping)
# YAML 1.1 reads 1e-9 (no dot) as a string; read it as the number it is, as Drake does.
_StrictLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"), list("-+0123456789"))


def _read_yaml(text: str, where: str) -> Any:
    try:
        return yaml.load(text, Loader=_StrictLoader)
    except ConfigError as error:
        raise ConfigError(f"{where}: {error}") from None
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        line = f" (line {mark.line + 1})" if mark is not None else ""
        problem = getattr(error, "problem", None) or str(error).splitlines()[0]
        raise ConfigError(f"{where}: not YAML{line}: {problem}") from None


def _schema_fields(schema: Any) -> dict[str, Any]:
    """{name: type} of a config dataclass or of a Drake config (its ``__fields__``)."""
    if is_dataclass(schema):
        hints = typing.get_type_hints(schema)
        return {item.name: hints[item.name] for item in fields(schema)}
    return {item.name: item.type for item in schema.__fields__}


def _describe(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    return repr(value)


def _check_types(data: Any, schema: Any, path: str) -> None:
    """Refuse, naming the field by its path, data that does not fit the schema: unknown
    fields, and values of the wrong type (Drake's loader would say only 'could not
    convert')."""
    where = path or "the scenario"
    if not isinstance(data, dict):
        raise ConfigError(f"{where} must be a mapping of its fields; got {_describe(data)}")
    known = _schema_fields(schema)
    for name, value in data.items():
        field_path = f"{path}.{name}" if path else str(name)
        if name not in known:
            raise ConfigError(f"{field_path} is not a field of {where}; its fields: "
                              f"{', '.join(known)}")
        _check_value(value, known[name], field_path)


def _check_value(value: Any, kind: Any, path: str) -> None:
    origin, arguments = typing.get_origin(kind), typing.get_args(kind)
    if origin in (typing.Union, types.UnionType):
        options = [a for a in arguments if a is not type(None)]
        if value is None and type(None) in arguments:
            return
        _check_value(value, options[0], path)
        return
    if kind is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{path} must be a number; got {_describe(value)}")
    elif kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{path} must be an integer; got {_describe(value)}")
    elif kind is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{path} must be true or false; got {_describe(value)}")
    elif kind is str:
        if not isinstance(value, str):
            raise ConfigError(f"{path} must be a string; got {_describe(value)}")
    elif origin is list:
        if not isinstance(value, list):
            raise ConfigError(f"{path} must be a list; got {_describe(value)}")
        for k, entry in enumerate(value):
            _check_value(entry, arguments[0], f"{path}[{k}]")
    elif origin is dict:
        if not isinstance(value, dict):
            raise ConfigError(f"{path} must be a mapping; got {_describe(value)}")
        for key, entry in value.items():
            _check_value(entry, arguments[1], f"{path}.{key}")
    else:                                         # a nested config
        _check_types(value, kind, path)


def shipped_scenarios() -> dict[str, Path]:
    """{name: file} of the scenarios that ship with the package."""
    found: dict[str, Path] = {}
    for path in sorted(SCENARIOS.glob("*.yaml")):
        data = _read_yaml(path.read_text(), str(path)) or {}
        for name in data:
            found.setdefault(str(name), path)
    return found


def load_scenario(name: str | None = None, *, filename: str | Path | None = None,
                  text: str = "") -> Scenario:
    """A Scenario: the defaults, then the scenario ``name`` of ``filename`` (or of the
    shipped scenarios, :func:`shipped_scenarios`), then the overrides in ``text``.

    Parameters
    ----------
    name : str, optional
        The scenario's name in the file; without it, a file's only scenario, or the
        shipped "default".
    filename : path, optional
        A YAML file mapping names to scenarios.
    text : str
        YAML of overrides, e.g. ``"object: {yaw: 0.3}"``.

    Raises
    ------
    ConfigError
        One line naming the file or the field: no such file or scenario, YAML that does
        not parse, a duplicate key, an unknown field, a value of the wrong type or out
        of its range.

    Examples
    --------
    >>> load_scenario("vase").object.mass
    0.15
    >>> load_scenario(text="object: {yaw: 0.5}").object.yaw
    0.5
    """
    scenario = Scenario()
    if filename is not None or name is not None:
        if filename is None:
            shipped = shipped_scenarios()
            if name not in shipped:
                raise ConfigError(f"no shipped scenario {name!r}; known: "
                                  f"{', '.join(shipped)} (or give a file)")
            filename = shipped[name]
        path = Path(filename)
        if not path.is_file():
            raise ConfigError(f"no scenario file {path}")
        data = _read_yaml(path.read_text(), str(path))
        if not isinstance(data, dict) or not data:
            raise ConfigError(f"{path} holds no scenarios: it must map names to scenarios "
                              "(e.g. 'default: {object: {kind: box}}')")
        if name is None:
            if len(data) != 1:
                raise ConfigError(f"{path} holds {len(data)} scenarios ({', '.join(data)}): "
                                  "name one")
            (name,) = data
        if name not in data:
            fields_named = [key for key in data if key in _schema_fields(Scenario)]
            hint = (f" (its top level names fields, {', '.join(fields_named)}: a file "
                    "maps names to scenarios)" if fields_named else "")
            raise ConfigError(f"{path} has no scenario {name!r}; it has: "
                              f"{', '.join(map(str, data))}{hint}")
        body = data[name] if data[name] is not None else {}
        _check_types(body, Scenario, "")
        scenario = yaml_load_typed(schema=Scenario, data=yaml.safe_dump({"s": body}),
                                   child_name="s", defaults=scenario)
    if text:
        overrides = _read_yaml(text, "--scenario-text")
        if overrides is not None:
            _check_types(overrides, Scenario, "")
            scenario = yaml_load_typed(schema=Scenario, data=yaml.safe_dump(overrides),
                                       defaults=scenario)
    return scenario.check()


__all__ = ["Scenario", "ObjectConfig", "SymmetryConfig", "TableConfig", "Disturbance",
           "load_scenario", "shipped_scenarios", "SCENARIOS", "ConfigError"]
