"""Scenarios of the closed loop (sec. 9), as dataclasses loaded from YAML with Drake's
``yaml_load_typed``: the object and where it stands, the stereo rig, the hand's start,
the controllers' rates and limits, the phases, disturbances and the segmentation."""

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .objects import GRASPABLE, make_object

#: The folder of the scenarios that ship with the package.
SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


@dataclass
class ObjectSpec:
    """The object: a library kind and its dimensions (metres; a box's ``size``), or a
    surface-of-revolution ``profile`` of (radius, height) points."""

    kind: str = "cylinder"
    dimensions: dict[str, float] = field(default_factory=dict)
    size: list[float] = field(default_factory=list)
    profile: list[list[float]] = field(default_factory=list)
    mass: float = 0.2
    friction: float = 0.8
    #: Where it stands on the table (x, y in m, world frame) and its yaw (rad).
    position: list[float] = field(default_factory=lambda: [0.0, 0.15])
    yaw: float = 0.0


@dataclass
class Disturbance:
    """Move the object by ``offset`` (x, y, yaw) at ``time`` s (the paper's fig. 17)."""

    time: float = 0.0
    offset: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])


@dataclass
class Scenario:
    """One closed-loop grasp."""

    object: ObjectSpec = field(default_factory=ObjectSpec)
    #: The stereo rig's eye and the point it looks at (m, world frame).
    rig_eye: list[float] = field(default_factory=lambda: [0.0, -0.45, 0.45])
    rig_target: list[float] = field(default_factory=lambda: [0.0, 0.15, 0.05])
    image_size: list[int] = field(default_factory=lambda: [640, 480])
    #: The palm's start position (m) and its roll-pitch-yaw (rad), world frame.
    hand_position: list[float] = field(default_factory=lambda: [0.0, 0.15, 0.45])
    hand_rpy: list[float] = field(default_factory=lambda: [np.pi, 0.0, 0.0])
    camera_rate: float = 15.0
    control_period: float = 0.01
    #: The wrist's speed limits: m/s and rad/s.
    approach_speed: float = 0.15
    reach_speed: float = 0.05
    turn_speed: float = 0.8
    #: Rad past the target on the inner joints (ExponentialBlendController).
    squeeze: float = 0.12
    #: Seconds the fingers get to close before the lift, and of the final hold.
    close_time: float = 1.2
    lift_height: float = 0.10
    hold_time: float = 2.0
    duration: float = 30.0
    segmentation: str = "label"
    #: The seed of the last ``placed_at_random`` (for the record; the run is deterministic).
    seed: int = 0
    disturbances: list[Disturbance] = field(default_factory=list)

    def placed_at_random(self, seed):
        """This scenario with the object at a random place in the rig's view (x within
        ±6 cm, y 10-20 cm) and a random yaw, drawn from ``seed`` (an int, or a
        numpy Generator to draw from in turn)."""
        from dataclasses import replace

        rng = np.random.default_rng(seed)      # a Generator passes through unchanged
        position = [float(rng.uniform(-0.06, 0.06)), float(rng.uniform(0.10, 0.20))]
        spec = replace(self.object, position=position, yaw=float(rng.uniform(-np.pi, np.pi)))
        return replace(self, object=spec,
                       seed=seed if isinstance(seed, (int, np.integer)) else self.seed)

    def make_object(self):
        """The scenario's ParametricSurface."""
        spec = self.object
        if spec.profile:
            from .objects import surface_of_revolution

            return surface_of_revolution(spec.profile)
        if spec.kind not in GRASPABLE:
            raise ValueError(f"unknown object kind {spec.kind!r}; the library has "
                             f"{', '.join(GRASPABLE)}")
        dimensions = dict(spec.dimensions)
        if spec.size:
            dimensions["size"] = tuple(spec.size)
        return make_object(spec.kind, **dimensions)

    def check(self):
        """Raise ValueError naming the first bad value."""
        if self.segmentation not in ("label", "color"):
            raise ValueError(f"segmentation must be 'label' or 'color'; got "
                             f"{self.segmentation!r}")
        for name in ("camera_rate", "control_period", "approach_speed", "reach_speed",
                     "turn_speed", "close_time", "hold_time", "duration"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be > 0; got {value!r}")
        if not (self.object.mass > 0 and self.object.friction > 0):
            raise ValueError(f"object mass and friction must be > 0; got "
                             f"{self.object.mass!r}, {self.object.friction!r}")
        for name, value, size in (("object.position", self.object.position, 2),
                                  ("hand_position", self.hand_position, 3),
                                  ("hand_rpy", self.hand_rpy, 3), ("rig_eye", self.rig_eye, 3),
                                  ("rig_target", self.rig_target, 3),
                                  ("image_size", self.image_size, 2)):
            if len(value) != size or not np.all(np.isfinite(value)):
                raise ValueError(f"{name} must be {size} finite numbers; got {value!r}")
        for disturbance in self.disturbances:
            if len(disturbance.offset) != 3 or not disturbance.time >= 0:
                raise ValueError(f"a disturbance needs a time >= 0 and an offset (dx, dy, "
                                 f"dyaw); got {disturbance}")
        if not self.lift_height > 0 or self.squeeze < 0:
            raise ValueError(f"lift_height must be > 0 and squeeze >= 0; got "
                             f"{self.lift_height!r}, {self.squeeze!r}")
        if not self.hand_position[2] > 0:
            raise ValueError(f"hand_position must start above the table (z > 0); got "
                             f"{self.hand_position!r}")
        if np.linalg.norm(np.subtract(self.rig_target, self.rig_eye)) < 1e-3:
            raise ValueError("rig_eye and rig_target must differ")
        self.make_object()
        return self


def load_scenario(path=None, text=None):
    """A Scenario from a YAML file (or text); the defaults where it is silent.

    Raises
    ------
    ValueError
        For a file that is not there, YAML that does not parse or names unknown
        fields, or bad values (:meth:`Scenario.check`).
    """
    from pydrake.common.yaml import yaml_load_typed

    if path is not None:
        path = Path(path)
        if not path.is_file():
            raise ValueError(f"no scenario file {path}")
        text = path.read_text()
    try:
        scenario = yaml_load_typed(schema=Scenario, data=text or "{}")
    except Exception as error:                    # Drake raises RuntimeError with details
        raise ValueError(f"bad scenario{f' {path}' if path else ''}: "
                         f"{str(error).splitlines()[0]}") from None
    return scenario.check()
