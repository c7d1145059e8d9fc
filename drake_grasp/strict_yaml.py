"""YAML read strictly, for configs: a key given twice in one mapping is refused, YAML's
merge keys (``<<: *base``) work, ``1e-9`` is a number (as Drake reads it), and data is
checked against a config's schema before Drake's ``yaml_load_typed`` builds it, so that
an unknown field or a value of the wrong type is named by its path (``object.yaw``)."""

import re
import types
import typing
from dataclasses import fields, is_dataclass
from typing import Any

import yaml

from .fields import ConfigError


class StrictLoader(yaml.SafeLoader):
    """A YAML loader that refuses a key given twice in one mapping."""


def _mapping(loader: StrictLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    loader.flatten_mapping(node)               # YAML's merge keys (<<: *base) first
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise ConfigError(f"duplicate key {key!r} (line {key_node.start_mark.line + 1})")
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping)
# YAML 1.1 reads 1e-9 (no dot) as a string; read it as the number it is, as Drake does.
StrictLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"), list("-+0123456789"))


def read_yaml(text: str, where: str) -> Any:
    """The data of YAML ``text``, read strictly; errors name ``where`` (a file) and the
    line."""
    try:
        return yaml.load(text, Loader=StrictLoader)
    except ConfigError as error:
        raise ConfigError(f"{where}: {error}") from None
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        line = f" (line {mark.line + 1})" if mark is not None else ""
        problem = getattr(error, "problem", None) or str(error).splitlines()[0]
        raise ConfigError(f"{where}: not YAML{line}: {problem}") from None


def schema_fields(schema: Any) -> dict[str, Any]:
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


def check_types(data: Any, schema: Any, path: str = "") -> None:
    """Refuse, naming the field by its path, data that does not fit ``schema`` (a config
    dataclass, or a Drake config with ``__fields__``): unknown fields, and values of the
    wrong type (Drake's loader would say only 'could not convert'). ``path`` names
    ``data`` itself ("" for a whole scenario)."""
    where = path or "the scenario"
    if not isinstance(data, dict):
        raise ConfigError(f"{where} must be a mapping of its fields; got {_describe(data)}")
    known = schema_fields(schema)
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
        check_types(value, kind, path)


__all__ = ["StrictLoader", "read_yaml", "check_types", "schema_fields"]
