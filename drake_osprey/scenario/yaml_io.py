"""Scenario dataclasses from and to YAML: strict typed loading, and dumping.

``yaml_load_typed`` assigns fields one by one, which frozen dataclasses forbid, and its
messages for a wrong key or type do not name the place in the file. Here the YAML text is
parsed strictly (:mod:`drake_osprey.scenario.yaml_strict`) and converted field by field
(:func:`from_data`), so that every mistake is a ``ValueError`` that names the dotted path,
what was expected and what was given. Saving uses ``yaml_dump_typed``.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing

import numpy as np
from pydrake.common.yaml import yaml_dump, yaml_dump_typed, yaml_load_data
from pydrake.systems.analysis import SimulatorConfig

from drake_osprey.scenario.messages import short_repr
from drake_osprey.scenario.yaml_strict import parse_yaml, strict_yaml_data

__all__ = ["dump_yaml", "from_data", "load_yaml"]


#: the only strings read as numbers: non-finite values as YAML writes them (and as
#: summary.json stores them, JSON having no infinity)
_SPECIAL_FLOATS = {".inf": math.inf, "+.inf": math.inf, "-.inf": -math.inf, ".nan": math.nan}


def _float(value, path: str) -> float:
    """A number: an int or float (no bool, no numeric string such as "20")."""
    if isinstance(value, bool):
        raise ValueError(f"{path}: must be a number, got {short_repr(value)}")
    if isinstance(value, int):
        try:
            return float(value)
        except OverflowError:
            raise ValueError(f"{path}: must be a number, got {short_repr(value)}") from None
    if isinstance(value, float):
        return value
    if isinstance(value, str) and value.strip().lower() in _SPECIAL_FLOATS:
        return _SPECIAL_FLOATS[value.strip().lower()]
    raise ValueError(f"{path}: must be a number, got {short_repr(value)}")


def _int(value, path: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        if isinstance(value, float) and value.is_integer():
            return int(value)
        raise ValueError(f"{path}: must be an integer, got {short_repr(value)}")
    return value


def from_data(schema, data, path: str = ""):
    """Converts parsed YAML ``data`` into an instance of ``schema`` (a type hint)."""
    origin = typing.get_origin(schema)
    label = path or "<root>"
    if dataclasses.is_dataclass(schema):
        if data is None:
            data = {}
        if not isinstance(data, dict):
            raise ValueError(f"{label}: must be a mapping, got {short_repr(data)}")
        hints = typing.get_type_hints(schema)
        names = [f.name for f in dataclasses.fields(schema) if f.init]
        unknown = sorted(map(str, set(data) - set(names)))
        if unknown:
            where = f"{path}." if path else ""
            raise ValueError(f"{where}{unknown[0]}: unknown key (known keys: {', '.join(names)})")
        kwargs = {}
        for name in names:
            if name in data:
                sub = f"{path}.{name}" if path else name
                kwargs[name] = from_data(hints[name], data[name], sub)
        try:
            return schema(**kwargs)
        except TypeError as err:
            missing = [
                f.name
                for f in dataclasses.fields(schema)
                if f.name not in kwargs
                and f.default is dataclasses.MISSING
                and f.default_factory is dataclasses.MISSING
            ]
            if missing:
                where = f"{path}." if path else ""
                raise ValueError(f"{where}{missing[0]}: missing required key") from err
            raise
    if schema is SimulatorConfig:
        if not isinstance(data, dict):
            raise ValueError(f"{label}: must be a mapping, got {short_repr(data)}")
        known = [k for k in dir(SimulatorConfig()) if not k.startswith("_")]
        unknown = sorted(map(str, set(data) - set(known)))
        if unknown:
            raise ValueError(f"{path}.{unknown[0]}: unknown key (known keys: {', '.join(known)})")
        config = SimulatorConfig()
        for key, value in data.items():
            default = getattr(config, key)
            kind = type(default)
            setattr(config, key, from_data(kind, value, f"{path}.{key}"))
        return config
    if schema is float:
        return _float(data, label)
    if schema is int:
        return _int(data, label)
    if schema is bool:
        if not isinstance(data, bool):
            raise ValueError(f"{label}: must be true or false, got {short_repr(data)}")
        return data
    if schema is str:
        if not isinstance(data, str):
            raise ValueError(f"{label}: must be a string, got {short_repr(data)}")
        return data
    if origin in (tuple, list):
        args = typing.get_args(schema)
        if not isinstance(data, (list, tuple)):
            raise ValueError(f"{label}: must be a list, got {short_repr(data)}")
        item = args[0] if args else typing.Any
        return tuple(from_data(item, v, f"{label}[{i}]") for i, v in enumerate(data))
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(schema)
        if data is None and type(None) in args:
            return None
        inner = [a for a in args if a is not type(None)]
        return from_data(inner[0], data, path)
    if schema is typing.Any:
        return data
    raise TypeError(f"{label}: unsupported schema {schema!r}")


def load_yaml(
    schema, *, filename: str | None = None, data: str | None = None, path="", where=None
):
    """Loads ``schema`` from a YAML file or string, strictly (see module docstring);
    ``where`` names a string's origin in messages (default ``<yaml text>``)."""
    if (filename is None) == (data is None):
        raise ValueError("load_yaml: give exactly one of filename= or data=")
    if filename is None and where is not None:
        return from_data(schema, strict_yaml_data(data, where), path)
    return from_data(schema, parse_yaml(filename=filename, data=data), path)


def _plain(value):
    """Turns tuples (used for immutability) into lists so yaml_dump_typed can write them."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):  # numpy scalars, e.g. from arithmetic on arrays
        return value.item()
    if isinstance(value, SimulatorConfig):
        return yaml_load_data(data=yaml_dump_typed(value))
    return value


def dump_yaml(value) -> str:
    """Writes a dataclass instance as YAML text (``yaml_dump_typed`` of its plain form)."""
    return yaml_dump(_plain(value))
