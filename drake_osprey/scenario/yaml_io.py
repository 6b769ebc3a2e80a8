"""Strict loading and saving of frozen dataclasses with ``pydrake.common.yaml``.

``yaml_load_typed`` assigns fields one by one, which frozen dataclasses forbid, and its
messages for a wrong key or type do not name the place in the file. Here the YAML text is
parsed with ``yaml_load_data`` and converted field by field, so that every mistake is a
``ValueError`` that names the dotted path, what was expected and what was given.
Saving uses ``yaml_dump_typed``.
"""

from __future__ import annotations

import dataclasses
import re
import types
import typing

import numpy as np
import yaml
from pydrake.common.yaml import yaml_dump, yaml_dump_typed, yaml_load_data
from pydrake.systems.analysis import SimulatorConfig

__all__ = [
    "apply_overrides",
    "dump_yaml",
    "from_data",
    "load_yaml",
    "parse_override",
    "short_repr",
]


def short_repr(value, limit: int = 60) -> str:
    """A one-line rendering of ``value``, cut to ``limit`` characters."""
    text = repr(value) if not isinstance(value, str) else repr(value)
    text = " ".join(text.split())
    if len(text) <= limit:
        return text
    if text.startswith("["):
        cut = text.rfind(", ", 0, limit - 5)
        head = text[:cut] if cut > 0 else text[: limit - 5]
        return head + ", ...]"
    return text[: limit - 4] + " ..."


def _float(value, path: str) -> float:
    if isinstance(value, bool):
        raise ValueError(f"{path}: must be a number, got {short_repr(value)}")
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str):
        text = value.strip().lower()
        aliases = {".inf": "inf", "+.inf": "inf", "-.inf": "-inf", ".nan": "nan"}
        try:
            return float(aliases.get(text, text))
        except ValueError:
            pass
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


def load_yaml(schema, *, filename: str | None = None, data: str | None = None, path=""):
    """Loads ``schema`` from a YAML file or string, strictly (see module docstring)."""
    if (filename is None) == (data is None):
        raise ValueError("load_yaml: give exactly one of filename= or data=")
    return from_data(schema, parse_yaml(filename=filename, data=data), path)


def parse_yaml(*, filename: str | None = None, data: str | None = None):
    """``yaml_load_data`` with a one-line ValueError for a missing file or bad YAML."""
    import os

    if filename is not None and not os.path.isfile(filename):
        raise ValueError(f"{filename}: no such scenario file")
    if filename is not None:
        try:
            with open(filename, encoding="utf-8") as f:
                data = f.read()
        except (OSError, UnicodeDecodeError) as err:
            raise ValueError(f"{filename}: cannot read the scenario file ({err})") from None
    try:
        return yaml_load_data(data=data)
    except (RuntimeError, yaml.YAMLError) as err:
        where = filename if filename else "<yaml text>"
        mark = getattr(err, "problem_mark", None)
        if getattr(err, "problem", None) and mark is not None:
            raise ValueError(
                f"{where}: not valid YAML: {err.problem} (line {mark.line + 1}, "
                f"column {mark.column + 1})"
            ) from None
        detail = " ".join(str(err).split())
        raise ValueError(f"{where}: not valid YAML ({short_repr(detail, 120)})") from None


_INDEX = re.compile(r"^([^\[\]]*)((?:\[\d+\])*)$")


def _path_tokens(dotted: str) -> list:
    """``a.b[2][0].c`` or ``a.b.2.0.c`` -> ["a", "b", 2, 0, "c"]."""
    tokens: list = []
    for part in dotted.split("."):
        match = _INDEX.match(part)
        if not part or match is None or (not match.group(1) and not match.group(2)):
            raise ValueError(f"{dotted}: not a dotted path (use e.g. controller.beta[0][0])")
        name, indices = match.groups()
        if name:
            tokens.append(int(name) if name.isdigit() else name)
        tokens += [int(i) for i in re.findall(r"\d+", indices)]
    return tokens


def _format_path(tokens) -> str:
    text = ""
    for token in tokens:
        text += f"[{token}]" if isinstance(token, int) else (f".{token}" if text else token)
    return text


def parse_override(text: str) -> tuple[str, object]:
    """``"dotted.path=VALUE"`` -> (path, value); VALUE is parsed as YAML (a scalar or a
    flow list/mapping: ``exact``, ``30``, ``.nan``, ``[1, 2]``)."""
    if "=" not in text:
        raise ValueError(f"--set {text}: must look like dotted.path=VALUE")
    path, _, raw = text.partition("=")
    path = path.strip()
    _path_tokens(path)
    if "\n" in raw:
        raise ValueError(f"--set {path}: VALUE must be on one line")
    try:
        value = yaml_load_data(data=f"value: {raw}")["value"]
    except (RuntimeError, yaml.YAMLError):
        raise ValueError(f"{path}: VALUE is not valid YAML, got {short_repr(raw)}") from None
    return path, value


def apply_overrides(data: dict, overrides) -> dict:
    """Applies ``(dotted path, value)`` pairs (or ``"path=VALUE"`` strings) to parsed YAML
    ``data`` in order, returning a new structure. A path through a missing key creates it
    (the strict conversion then reports it as an unknown key); list indices must exist."""
    import copy

    data = copy.deepcopy(data)
    for item in overrides:
        path, value = parse_override(item) if isinstance(item, str) else item
        tokens = _path_tokens(path)
        node = data
        for depth, token in enumerate(tokens):
            last = depth == len(tokens) - 1
            here = _format_path(tokens[: depth + 1])
            if isinstance(token, int):
                if not isinstance(node, list):
                    raise ValueError(f"{here}: {_format_path(tokens[:depth])} is not a list")
                if not 0 <= token < len(node):
                    raise ValueError(
                        f"{here}: index out of range (the list has {len(node)} entries)"
                    )
            elif not isinstance(node, dict):
                where = _format_path(tokens[:depth]) or "<root>"
                raise ValueError(f"{here}: {where} is not a mapping")
            if last:
                node[token] = value
            else:
                if isinstance(node, dict) and node.get(token) is None:
                    node[token] = {}
                node = node[token]
    return data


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
