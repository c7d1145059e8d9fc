"""Typed configuration fields with their allowed ranges, and the check that walks a
configuration and names a bad value by its path (``estimator.min_confidence``).

Every component's config is a dataclass whose fields say their range here, once:
``min_confidence: float = number(0.9, low=0.0, high=1.0)``. :func:`check` reads the
ranges back, so the documented range and the enforced one cannot drift apart. No other
part of drake_grasp is imported here.
"""

from dataclasses import dataclass, field, fields, is_dataclass
from typing import Any

import numpy as np


class ConfigError(ValueError):
    """A configuration value outside its allowed range or of the wrong type; the message
    is one line that names the field by its path."""


@dataclass(frozen=True)
class Range:
    """The values a number may take: within [low, high], ends open where said, an
    integer where ``integer``; ``unit`` is for the message and the docs."""

    low: float = -np.inf
    high: float = np.inf
    low_open: bool = False
    high_open: bool = False
    integer: bool = False
    unit: str = ""

    def describe(self) -> str:
        """The range as a reader writes it: '> 0 s', 'in [0, 1]', 'an integer >= 1'."""
        unit = f" {self.unit}" if self.unit else ""
        kind = "an integer " if self.integer else ""
        low, high = _text(self.low, self.integer), _text(self.high, self.integer)
        if self.low == self.high:
            return f"{low}{unit}"
        if np.isfinite(self.low) and np.isfinite(self.high):
            left, right = "(" if self.low_open else "[", ")" if self.high_open else "]"
            return f"{kind}in {left}{low}, {high}{right}{unit}"
        if np.isfinite(self.low):
            return f"{kind}{'>' if self.low_open else '>='} {low}{unit}"
        if np.isfinite(self.high):
            return f"{kind}{'<' if self.high_open else '<='} {high}{unit}"
        return f"{kind}finite".strip() + unit

    def admits(self, value: float) -> bool:
        if not np.isfinite(value):
            return False
        if self.integer and value != int(value):
            return False
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return bool(above and below)


def _text(value: float, integer: bool) -> str:
    return str(int(value)) if integer and np.isfinite(value) else f"{value:g}"


def number(default: float, *, low: float = -np.inf, high: float = np.inf,
           low_open: bool = False, high_open: bool = False, integer: bool = False,
           unit: str = "") -> Any:
    """A numeric dataclass field with its default and allowed range."""
    return field(default=default, metadata={"range": Range(low, high, low_open, high_open,
                                                           integer, unit)})


def numbers(default: list, *, size: int | None = None, low: float = -np.inf,
            high: float = np.inf, low_open: bool = False, high_open: bool = False,
            integer: bool = False, unit: str = "") -> Any:
    """A list-of-numbers dataclass field: ``size`` entries (any number if None), each in
    the range."""
    return field(default_factory=lambda: list(default),
                 metadata={"range": Range(low, high, low_open, high_open, integer, unit),
                           "size": size})


def choice(default: str, options: tuple[str, ...]) -> Any:
    """A string field that takes one of ``options``."""
    return field(default=default, metadata={"options": tuple(options)})


def check(config: Any, path: str = "") -> Any:
    """Check every field of a config dataclass (and of the configs nested in it) against
    its declared range, size or options, then the config's own ``check_more()`` for rules
    that join fields. Returns ``config``.

    Raises
    ------
    ConfigError
        One line naming the first bad field by its path and its allowed values.
    """
    for item in fields(config):
        name = f"{path}.{item.name}" if path else item.name
        value = getattr(config, item.name)
        if is_dataclass(value):
            check(value, name)
            continue
        if isinstance(value, list) and value and all(is_dataclass(v) for v in value):
            for k, entry in enumerate(value):
                check(entry, f"{name}[{k}]")
            continue
        check_value(name, value, item.metadata.get("range"), item.metadata.get("options"),
                    item.metadata.get("size", "scalar"))
    more = getattr(config, "check_more", None)
    if more is not None:
        more(path)
    return config


def check_value(name: str, value: Any, allowed: Range | None = None,
                options: tuple[str, ...] | None = None, size: int | str | None = "scalar",
                why: str = "") -> None:
    """Check one value named ``name``: a number in ``allowed`` (a list of ``size`` of
    them, any number if None, unless ``size`` is "scalar"), or one of ``options``.

    Raises
    ------
    ConfigError
        Naming ``name`` and what it may be (and ``why``, in brackets, if given).
    """
    try:
        if options is not None and value not in options:
            raise ConfigError(f"{name} must be one of {', '.join(map(repr, options))}; "
                              f"got {value!r}")
        if allowed is not None:
            _check_numbers(name, value, allowed, size)
    except ConfigError as error:
        if why:
            raise ConfigError(f"{error} ({why})") from None
        raise


def _check_numbers(name: str, value: Any, allowed: Range, size: int | str | None) -> None:
    if size == "scalar":
        if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
            raise ConfigError(f"{name} must be a number {allowed.describe()}; got {value!r}")
        if not allowed.admits(float(value)):
            raise ConfigError(f"{name} must be {allowed.describe()}; got {value!r}")
        return
    if not isinstance(value, (list, tuple)) or (size is not None and len(value) != size):
        count = f"{size} numbers" if size is not None else "a list of numbers"
        raise ConfigError(f"{name} must be {count}, each {allowed.describe()}; got {value!r}")
    for k, entry in enumerate(value):
        if isinstance(entry, bool) or not isinstance(entry, (int, float, np.number)) \
                or not allowed.admits(float(entry)):
            raise ConfigError(f"{name}[{k}] must be {allowed.describe()}; got {entry!r} "
                              f"(in {value!r})")


def range_of(config_type: type, name: str) -> Range:
    """The declared range of field ``name`` of a config dataclass (for docs and tests)."""
    for item in fields(config_type):
        if item.name == name:
            return item.metadata["range"]
    raise KeyError(name)


__all__ = ["ConfigError", "Range", "number", "numbers", "choice", "check", "check_value",
           "range_of"]
