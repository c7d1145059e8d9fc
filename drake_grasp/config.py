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
import inspect
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import GetIntegrationSchemes, SimulatorConfig

from .cga import rotation_matrix
from .fields import ConfigError, Range, check, check_value, choice, number, numbers
from .hold_test import HoldTestConfig
from .objects import (FAMILIES, GRASPABLE, LIBRARY, ParametricSurface, Symmetry,
                      check_symmetry, find_symmetry, import_surface, make_object,
                      random_object, surface_of_revolution)
from .perception import EstimatorConfig, MotionFilterConfig
from .perception.rig import RigConfig
from .policy import FingerConfig, LookupConfig, SequencerConfig
from .strict_yaml import check_types, read_yaml, schema_fields
from .servo import ServoConfig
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
        if self.rotations and self.kind not in ("discrete", "axial"):
            raise ConfigError(f"{path}.rotations are for a discrete or axial symmetry; "
                              f"this one is {self.kind!r}")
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
    (with its ``dimensions``, a box's ``size``), a surface-of-revolution ``profile``, a
    user's ``function`` (``"package.module:callable"`` or ``"path/to/file.py:callable"``
    returning a ParametricSurface, called with ``arguments``), or one of a ``family`` of
    random solids by its ``seed`` (:func:`drake_grasp.objects.random_object`). With none,
    the library's cylinder."""

    kind: str = choice("", ("",) + GRASPABLE)
    #: A family of random solids (drake_grasp.objects.FAMILIES) ...
    family: str = choice("", ("",) + FAMILIES)
    #: ... and the seed of its object (the same seed, the same solid).
    seed: int = number(0, low=0, high=2**32 - 1, integer=True)
    #: The library constructor's keyword dimensions (m), e.g. {radius: 0.03}.
    dimensions: dict[str, float] = field(default_factory=dict)
    #: A box's edge lengths (m).
    size: list[float] = numbers([], size=None, low=0.0, low_open=True, high=1.0, unit="m")
    #: (radius, height) points (m) of a solid of revolution's profile about z.
    profile: list[list[float]] = field(default_factory=list)
    function: str = ""
    #: Keyword arguments of ``function``: numbers, passed as floats.
    arguments: dict[str, float] = field(default_factory=dict)
    #: Declares the object's symmetry (the shape's own when null).
    symmetry: SymmetryConfig | None = None
    mass: float = number(0.2, low=0.005, high=6.0, unit="kg")
    #: A density (kg/m³) instead of ``mass``: when > 0 the mass is density × the solid's
    #: volume (water 1000, pine 500), and ``mass`` is not used.
    density: float = number(0.0, low=0.0, high=20000.0, unit="kg/m³")
    #: Coulomb friction of the object, and of the table unless ``table.friction`` says.
    friction: float = number(0.8, low=0.05, high=2.0)
    #: Where it stands on the table (x, y in m, world frame) ...
    position: list[float] = numbers([0.0, 0.15], size=2, low=-2.0, high=2.0, unit="m")
    #: ... and its yaw (rad) about the table's normal.
    yaw: float = number(0.0, low=-2 * np.pi, high=2 * np.pi, unit="rad")
    #: Where its centre of mass stands from its solid's centroid (m, object frame), as
    #: in an object of uneven density: the plant's only (the estimator and the planner
    #: keep the nominal model, as a user's would).
    com_offset: list[float] = numbers([0.0, 0.0, 0.0], size=3, low=-0.05, high=0.05,
                                      unit="m")

    def check_more(self, path: str) -> None:
        given = [name for name, value in (("kind", self.kind), ("profile", self.profile),
                                          ("function", self.function),
                                          ("family", self.family)) if value]
        if len(given) > 1:
            raise ConfigError(f"{' and '.join(f'{path}.{g}' for g in given)} are both set: "
                              "the object is one of a library kind, a profile, a function "
                              "or a family (set the others to \"\" or [])")
        if self.seed and not self.family:
            raise ConfigError(f"{path}.seed is the seed of a family's object; no "
                              f"{path}.family is given ({', '.join(FAMILIES)})")
        if (self.dimensions or self.size) and given and given[0] != "kind":
            raise ConfigError(f"{path}.dimensions and {path}.size are for a library kind; "
                              f"this object is a {given[0]}")
        if self.arguments and not self.function:
            raise ConfigError(f"{path}.arguments are for a function; none is given")
        kind = self.kind or "cylinder"
        takes = [name for name in inspect.signature(LIBRARY[kind]).parameters if name != "size"]
        for name, value in self.dimensions.items():
            if name not in takes:
                raise ConfigError(f"{path}.dimensions.{name}: a {kind} takes "
                                  f"{', '.join(takes) or 'no dimensions'}"
                                  + (f" ({path}.size for its edges)" if kind == "box" else ""))
            if not (np.isfinite(value) and 0 < value <= 1.0):
                raise ConfigError(f"{path}.dimensions.{name} must be a length in (0, 1] m; "
                                  f"got {value!r}")
        if self.size and kind != "box":
            raise ConfigError(f"{path}.size is a box's edge lengths; this object is a {kind} "
                              f"(give its {path}.dimensions)")
        if self.size and len(self.size) != 3:
            raise ConfigError(f"{path}.size must be 3 edge lengths (x, y, z) in m; got "
                              f"{self.size!r}")
        for k, point in enumerate(self.profile):
            if len(point) != 2 or not np.all(np.isfinite(point)) or point[0] < 0:
                raise ConfigError(f"{path}.profile[{k}] must be (radius >= 0, height) in m; "
                                  f"got {point!r}")
        if self.profile:                     # closed by the axis, as the solid is
            points = np.array(self.profile, dtype=float)
            r, z = np.concatenate([[[0.0, points[0, 1]]], points, [[0.0, points[-1, 1]]]]).T
            area = 0.5 * abs(np.dot(r, np.roll(z, 1)) - np.dot(z, np.roll(r, 1)))
            if not area > 1e-8:              # with the axis closing it: a solid's section
                raise ConfigError(f"{path}.profile encloses no area with the axis: it turns "
                                  "into no solid")
        if self.function and ":" not in self.function:
            raise ConfigError(f"{path}.function must read 'module:callable' or "
                              f"'file.py:callable'; got {self.function!r}")

    def make(self) -> ParametricSurface:
        """The object's ParametricSurface. A declared ``symmetry`` replaces its own once
        checked on the surface (:func:`~drake_grasp.objects.check_symmetry`); a closed
        surface that comes with none gets the one :func:`~drake_grasp.objects.find_symmetry`
        finds."""
        if self.family:
            surface = random_object(self.family, self.seed)
        elif self.function:
            try:
                surface = import_surface(self.function, self.arguments)
            except ValueError as error:
                raise ConfigError(f"object.function: {error}") from None
        elif self.profile:
            surface = surface_of_revolution(self.profile)
        else:
            dimensions: dict[str, Any] = dict(self.dimensions)
            if self.size:
                dimensions["size"] = tuple(self.size)
            surface = make_object(self.kind or "cylinder", **dimensions)
        if self.symmetry is not None:                  # declared: checked on the surface
            declared = self.symmetry.make()
            try:
                check_symmetry(surface, declared)
            except ValueError as error:
                raise ConfigError(f"object.symmetry: {error}") from None
            surface = copy.copy(surface)
            surface.symmetry = declared
        elif surface.symmetry.kind == "none" and surface.closed:   # found, where it has one
            surface = copy.copy(surface)
            surface.symmetry = find_symmetry(surface)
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


@dataclass
class Push:
    """A push on the object: ``force`` (N, world x, y, z) at its centre of mass from
    ``time`` s for ``duration`` s (a push during the approach, say)."""

    time: float = number(0.0, low=0.0, high=3600.0, unit="s")
    duration: float = number(0.2, low=0.0, low_open=True, high=60.0, unit="s")
    force: list[float] = numbers([0.0, 0.0, 0.0], size=3, low=-200.0, high=200.0, unit="N")


@dataclass
class ConveyorConfig:
    """The table as a conveyor belt: from ``start`` s its top moves at ``velocity``
    (m/s, along x and y), carrying the object on it (by friction); still when the
    velocity is zero (the default). The belt is as wide as the table, so the object
    never reaches its edge; it may leave the cameras' view (the estimate is then not
    found), which the scenario's check does not foresee."""

    start: float = number(0.0, low=0.0, high=3600.0, unit="s")
    velocity: list[float] = numbers([0.0, 0.0], size=2, low=-0.5, high=0.5, unit="m/s")

    @property
    def moving(self) -> bool:
        """Whether the belt moves at all."""
        return any(v != 0.0 for v in self.velocity)


#: How often (Hz) the hand is fitted by default (``Scenario.hand_rate``): at 5 Hz rather
#: than every 15 Hz frame the grasps under a calibration error held alike and the loop
#: ran 9-37% faster (docs/results.md, "Speed").
HAND_RATE = 5.0


def _plant_config() -> MultibodyPlantConfig:
    return MultibodyPlantConfig(time_step=0.002, discrete_contact_approximation="sap")


#: The allowed values of the fields of Drake's configs that a scenario nests, checked
#: with ours (Drake would refuse some of them only once the plant or the simulator is
#: built, some with an assertion that ends the process).
DRAKE_FIELDS: dict[str, dict[str, tuple[Range | None, tuple[str, ...] | None, str]]] = {
    "plant": {
        "time_step": (Range(1e-4, 0.01, unit="s"), None,
                      "a discrete plant: the hand's PD actuators need one"),
        "penetration_allowance": (Range(0.0, 0.1, low_open=True, unit="m"), None, ""),
        "stiction_tolerance": (Range(0.0, 0.1, low_open=True, unit="m/s"), None, ""),
        "contact_model": (None, ("point", "hydroelastic", "hydroelastic_with_fallback"), ""),
        "discrete_contact_approximation": (None, ("sap", "lagged", "similar"),
                                           "the hand's couplers need SAP"),
        "sap_near_rigid_threshold": (Range(0.0, 10.0), None, ""),
        "contact_surface_representation": (None, ("triangle", "polygon"), ""),
    },
    "simulator": {
        "integration_scheme": (None, tuple(GetIntegrationSchemes()), ""),
        "max_step_size": (Range(0.0, 10.0, low_open=True, unit="s"), None, ""),
        "accuracy": (Range(0.0, 1.0, low_open=True), None, ""),
        "start_time": (Range(0.0, 0.0, unit="s"), None,
                       "a run's time starts at 0: the duration and disturbances count from it"),
        "target_realtime_rate": (Range(0.0, 1e3), None, "0: as fast as it can"),
    },
}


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
    duration: float = number(30.0, low=0.1, high=3600.0, unit="s")
    #: The seed the object was placed at random with (:meth:`placed_at_random`,
    #: ``--seed``), for the record: setting it here does not move the object, and a run
    #: is deterministic whatever it is.
    seed: int = number(0, low=0, high=2**32 - 1, integer=True)
    disturbances: list[Disturbance] = field(default_factory=list)
    #: Pushes on the object (:class:`Push`).
    pushes: list[Push] = field(default_factory=list)
    #: The table as a conveyor belt (:class:`ConveyorConfig`); still by default.
    conveyor: ConveyorConfig = field(default_factory=ConveyorConfig)
    #: How the palm is servoed to each phase's goal (:mod:`drake_grasp.servo`).
    servo: ServoConfig = field(default_factory=ServoConfig)
    #: The object's motion filter (:mod:`drake_grasp.perception.motion_filter`).
    prediction: MotionFilterConfig = field(default_factory=MotionFilterConfig)
    #: The hold test after the hold (:mod:`drake_grasp.hold_test`); off by default.
    hold_test: HoldTestConfig = field(default_factory=HoldTestConfig)
    #: How the loop places the object against the hand: "estimated" fits the hand to
    #: its pixels in both views too (:class:`~drake_grasp.perception.HandPoseEstimator`)
    #: and gives the controllers the object where the cameras see it against the hand,
    #: so that ε and the wrist's goals are measured between the hand and the object as
    #: the cameras see them and a rig calibration error drops out; "measured" gives them
    #: the object's estimate as it is, against the palm's pose by the wrist's kinematics
    #: (exact in simulation), so a calibration error moves the grasp. The wrist is
    #: servoed in its own kinematics either way.
    hand_pose: str = choice("estimated", ("estimated", "measured"))
    #: How often (Hz) the hand is fitted with ``hand_pose: estimated``, at most the
    #: cameras' ``rig.rate``; null: :data:`HAND_RATE`, or ``rig.rate`` if lower. The fits
    #: fall on camera frames (:attr:`frames_per_hand_fit`). Between fits the last fit's
    #: correction of the measured palm (a calibration error, which does not change)
    #: places the seen hand.
    hand_rate: float | None = None

    @property
    def frames_per_hand_fit(self) -> int:
        """The camera frames from one fit of the hand to the next: ``rig.rate`` over
        ``hand_rate`` (or its default) rounded down, so the hand is fitted at least as
        often as asked, and at least 1. A fit on a frame the object's fit also reads
        shares its rendered images."""
        rate = min(HAND_RATE, self.rig.rate) if self.hand_rate is None else self.hand_rate
        return max(1, math.floor(self.rig.rate / rate + 1e-9))

    def check_more(self, path: str) -> None:
        for name, rules in DRAKE_FIELDS.items():
            config = getattr(self, name)
            for field_name, (allowed, options, why) in rules.items():
                check_value(f"{name}.{field_name}", getattr(config, field_name), allowed,
                            options, why=why)
        if self.fingers.rate * self.control_period > 1.0:
            raise ConfigError(f"fingers.rate ({self.fingers.rate:g} /s) times control_period "
                              f"({self.control_period:g} s) must be at most 1: a tick's step "
                              "would overshoot the fingertips' error")
        if self.hand_rate is not None:
            if not (isinstance(self.hand_rate, (int, float))
                    and not isinstance(self.hand_rate, bool)
                    and 0.0 < self.hand_rate <= 240.0):
                raise ConfigError(f"hand_rate must be null or in (0, 240] Hz; got "
                                  f"{self.hand_rate!r}")
            if self.hand_rate > self.rig.rate:
                raise ConfigError(f"hand_rate ({self.hand_rate:g} Hz) must be at most "
                                  f"rig.rate ({self.rig.rate:g} Hz): the hand is fitted to "
                                  "camera frames, which come no faster")
        if self.rig.noise > 0 and self.estimator.segmentation != "color":
            raise ConfigError(f"rig.noise ({self.rig.noise:g}) is on the colour images; "
                              "estimator.segmentation is 'label', which does not read them "
                              "(set it to 'color' or the noise to 0)")
        for i, disturbance in enumerate(self.disturbances):
            if disturbance.time > self.duration:
                raise ConfigError(f"disturbances[{i}].time: {disturbance.time:g} s is after "
                                  f"the end of the run (duration = {self.duration:g} s)")
        for i, push in enumerate(self.pushes):
            if push.time > self.duration:
                raise ConfigError(f"pushes[{i}].time: {push.time:g} s is after the end of "
                                  f"the run (duration = {self.duration:g} s)")
        if self.conveyor.moving and self.conveyor.start > self.duration:
            raise ConfigError(f"conveyor.start: {self.conveyor.start:g} s is after the end of "
                              f"the run (duration = {self.duration:g} s)")

    def placed_at_random(self, seed: int | np.random.Generator) -> "Scenario":
        """This scenario with the object at a random place in the rig's view (x within
        ±6 cm, y 10-20 cm) and a random yaw, drawn from ``seed`` (an int, or a
        numpy Generator to draw from in turn)."""
        rng = np.random.default_rng(seed)      # a Generator passes through unchanged
        position = [float(rng.uniform(-0.06, 0.06)), float(rng.uniform(0.10, 0.20))]
        placed = copy.deepcopy(self)           # nothing shared with this scenario
        placed.object = replace(placed.object, position=position,
                                yaw=float(rng.uniform(-np.pi, np.pi)))
        return replace(placed,
                       seed=int(seed) if isinstance(seed, (int, np.integer)) else self.seed)

    def make_object(self) -> ParametricSurface:
        """The scenario's ParametricSurface."""
        return self.object.make()

    def to_yaml(self, name: str | None = None) -> str:
        """The scenario as YAML: every field, defaults included, but those that are null
        (an undeclared ``object.symmetry``, ``table.friction``), which YAML leaves out;
        under ``name`` (a file that :func:`load_scenario` reads back) if given."""
        text = yaml_dump_typed(self)
        if name is None:
            return text
        return f"{name}:\n" + "".join(f"  {line}\n" for line in text.splitlines())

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

def shipped_scenarios() -> dict[str, Path]:
    """{name: file} of the scenarios that ship with the package."""
    found: dict[str, Path] = {}
    for path in sorted(SCENARIOS.glob("*.yaml")):
        data = read_yaml(path.read_text(), str(path)) or {}
        for name in data:
            found.setdefault(str(name), path)
    return found


def _field_names(data: dict) -> list[str]:
    """The keys of ``data`` that are fields of a Scenario."""
    known = schema_fields(Scenario)
    return [str(key) for key in data if str(key) in known]


def _resolve_function(body: dict, folder: Path) -> dict:
    """``body`` with a relative ``object.function`` file path made relative to the
    scenario file's ``folder`` (a module name is imported as it is)."""
    spec = body.get("object")
    if not isinstance(spec, dict) or not isinstance(spec.get("function"), str):
        return body
    module, _, name = spec["function"].rpartition(":")
    if module.endswith(".py") and not Path(module).expanduser().is_absolute():
        return dict(body, object=dict(spec, function=f"{folder / module}:{name}"))
    return body


def load_scenario(name: str | None = None, *, filename: str | Path | None = None,
                  text: str = "") -> Scenario:
    """A Scenario: the defaults, then the scenario ``name`` of ``filename`` (or of the
    shipped scenarios, :func:`shipped_scenarios`), then the overrides in ``text``.

    Parameters
    ----------
    name : str, optional
        The scenario's name in the file; without it, a file's only scenario. With
        neither a name nor a file, the defaults (which are the shipped "default").
    filename : path, optional
        A YAML file mapping names to scenarios (YAML's anchors and merge keys, ``<<:
        *base``, share settings between them). A relative ``object.function`` file path
        in it is taken relative to the file's folder.
    text : str
        YAML of overrides, e.g. ``"object: {yaw: 0.3}"``.

    Raises
    ------
    ConfigError
        One line naming the file, the scenario or the field: no such file or scenario,
        YAML that does not parse, a duplicate key, an unknown field, a value of the
        wrong type or out of its range.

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
        data = read_yaml(path.read_text(), str(path))
        if not isinstance(data, dict) or not data:
            raise ConfigError(f"{path} holds no scenarios: it must map names to scenarios "
                              "(e.g. 'default: {object: {kind: box}}')")
        data = {str(key): value for key, value in data.items()}
        fields_named = _field_names(data)
        hint = (f" (its top level names fields of a scenario, {', '.join(fields_named)}: "
                "a file maps names to scenarios; put them under a name)"
                if fields_named else "")
        if name is None:
            if len(data) != 1 or fields_named:
                raise ConfigError(f"{path} holds {len(data)} scenarios ({', '.join(data)}): "
                                  f"name one{hint}")
            (name,) = data
        if name not in data:
            raise ConfigError(f"{path} has no scenario {name!r}; it has: "
                              f"{', '.join(data)}{hint}")
        body = data[name] if data[name] is not None else {}
        try:
            check_types(body, Scenario, "")
        except ConfigError as error:
            raise ConfigError(f"{path}, scenario {name!r}: {error}") from None
        body = _resolve_function(body, path.resolve().parent)
        scenario = yaml_load_typed(schema=Scenario, data=yaml.safe_dump({"s": body}),
                                   child_name="s", defaults=scenario)
    if text:
        overrides = read_yaml(text, "--scenario-text")
        if overrides is not None:
            try:
                check_types(overrides, Scenario, "")
            except ConfigError as error:
                raise ConfigError(f"--scenario-text: {error}") from None
            scenario = yaml_load_typed(schema=Scenario, data=yaml.safe_dump(overrides),
                                       defaults=scenario)
    return scenario.check()


__all__ = ["Scenario", "HAND_RATE", "ObjectConfig", "SymmetryConfig", "TableConfig",
           "Disturbance", "Push", "ConveyorConfig",
           "load_scenario", "shipped_scenarios", "SCENARIOS", "ConfigError", "HoldTestConfig"]
