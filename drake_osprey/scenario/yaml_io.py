"""Strict loading and saving of frozen dataclasses with ``pydrake.common.yaml``.

``yaml_load_typed`` assigns fields one by one, which frozen dataclasses forbid, and its
messages for a wrong key or type do not name the place in the file. Here the YAML text is
parsed with ``yaml_load_data`` and converted field by field, so that every mistake is a
``ValueError`` that names the dotted path, what was expected and what was given.
Saving uses ``yaml_dump_typed``.
"""

from __future__ import annotations

import dataclasses
import math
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


#: largest YAML text accepted (bytes); the paper scenario is about 5 KB
MAX_YAML_BYTES = 1 << 20
#: deepest nesting of lists and mappings accepted in a YAML document
MAX_YAML_DEPTH = 32
#: largest magnitude of an integer literal (anything bigger is refused, not converted)
MAX_YAML_INT = 2**63


def _bounded_repr(value, budget: int) -> str:
    """repr of ``value`` that stops after about ``budget`` characters, whatever its size."""
    if isinstance(value, str):
        return repr(value[: budget + 2])
    if isinstance(value, bool) or value is None:
        return repr(value)
    if isinstance(value, int):
        if value.bit_length() > 3 * budget:
            return f"<an integer of {value.bit_length()} bits>"
        return repr(value)
    if isinstance(value, (list, tuple, dict)):
        items = value.items() if isinstance(value, dict) else value
        opening, closing = {dict: "{}", tuple: "()"}.get(type(value), "[]")
        parts, used = [], 1
        for item in items:
            if used > budget:
                parts.append("...")
                break
            if isinstance(value, dict):
                text = f"{_bounded_repr(item[0], budget - used)}: "
                text += _bounded_repr(item[1], budget - used - len(text))
            else:
                text = _bounded_repr(item, budget - used)
            parts.append(text)
            used += len(text) + 2
        return opening + ", ".join(parts) + closing
    text = repr(value)
    return text[: budget + 2]


def short_repr(value, limit: int = 60) -> str:
    """A one-line rendering of ``value``, cut to ``limit`` characters (never renders more
    than about ``limit`` characters of a big value, so a huge input cannot blow up a
    message)."""
    text = _bounded_repr(value, limit + 8)
    text = " ".join(text.split())
    text = "".join(c if c.isprintable() else "?" for c in text)  # no terminal controls
    if len(text) <= limit:
        return text
    if text.startswith("["):
        cut = text.rfind(", ", 0, limit - 5)
        head = text[:cut] if cut > 0 else text[: limit - 5]
        return head + ", ...]"
    return text[: limit - 4] + " ..."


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


_PLAIN = "tag:drake-osprey,plain"  # an untagged plain scalar, resolved by _scalar
_STR, _SEQ, _MAP = (f"tag:yaml.org,2002:{k}" for k in ("str", "seq", "map"))


class _YamlProblem(Exception):
    def __init__(self, path, what, mark):
        super().__init__(what)
        self.path, self.what, self.mark = path, what, mark


class _StrictLoader(yaml.SafeLoader):
    """PyYAML's parser and composer only: aliases are refused while composing (before
    anything is expanded); untagged plain scalars keep a marker tag that :func:`_scalar`
    resolves with the YAML 1.2 core schema; :func:`_construct` builds the data."""

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise _YamlProblem(
                None,
                f"aliases (*{_short_path(event.anchor)}) are not allowed",
                event.start_mark,
            )
        return super().compose_node(parent, index)

    def resolve(self, kind, value, implicit):
        if kind is yaml.ScalarNode:
            return _PLAIN if implicit[0] else _STR
        return super().resolve(kind, value, implicit)


# YAML 1.2 core schema (https://yaml.org/spec/1.2.2/#1032-tag-resolution)
_NULL = re.compile(r"^(?:~|null|Null|NULL|)$")
_BOOL = re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$")
_INT = re.compile(r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$")
_FLOAT = re.compile(
    r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
    r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"
)


def _scalar(node, path: str):
    """A scalar node's value: quoted or ``!!str`` scalars are strings; plain ones follow the
    core schema (so ``off``, ``yes`` and ``1:30`` stay strings)."""
    text = node.value
    if node.tag == _STR:
        return text
    if node.tag != _PLAIN:
        raise _YamlProblem(path, f"tag {short_repr(node.tag)} is not allowed", node.start_mark)
    if _NULL.match(text):
        return None
    if _BOOL.match(text):
        return text.lower() == "true"
    if _INT.match(text):
        value = None
        if len(text) <= 24:
            value = int(text, 0) if text[:2] in ("0o", "0x") else int(text)
        if value is None or abs(value) > MAX_YAML_INT:
            what = f"integer out of range (|n| <= 2**63), got {short_repr(text)}"
            raise _YamlProblem(path, what, node.start_mark)
        return value
    if _FLOAT.match(text):
        return float(text.lower().replace(".inf", "inf").replace(".nan", "nan"))
    return text


def _short_path(path: str) -> str:
    text = short_repr(path, 100)
    return text[1:-1] if text.startswith(("'", '"')) else text


def _construct(node, path: str, depth: int):
    """Plain Python data of a composed node: string keys only, no duplicate or merge keys,
    no tags, at most MAX_YAML_DEPTH levels."""
    label = path or "<root>"
    if depth > MAX_YAML_DEPTH:
        raise _YamlProblem(label, f"nested deeper than {MAX_YAML_DEPTH} levels", node.start_mark)
    if isinstance(node, yaml.ScalarNode):
        return _scalar(node, label)
    if node.tag not in (_SEQ, _MAP):
        raise _YamlProblem(label, f"tag {short_repr(node.tag)} is not allowed", node.start_mark)
    if isinstance(node, yaml.SequenceNode):
        return [_construct(v, f"{label}[{i}]", depth + 1) for i, v in enumerate(node.value)]
    result = {}
    for key_node, value_node in node.value:
        key = None
        if isinstance(key_node, yaml.ScalarNode):
            key = _scalar(key_node, label)
        if not isinstance(key, str):
            got = short_repr(key) if isinstance(key_node, yaml.ScalarNode) else "a collection"
            what = f"mapping keys must be strings, got {got}"
            raise _YamlProblem(label, what, key_node.start_mark)
        if key == "<<" and key_node.tag == _PLAIN:
            raise _YamlProblem(label, "merge keys (<<) are not allowed", key_node.start_mark)
        sub = f"{path}.{key}" if path else key
        if key in result:
            raise _YamlProblem(_short_path(sub), "duplicate key", key_node.start_mark)
        result[key] = _construct(value_node, sub, depth + 1)
    return result


def strict_yaml_data(text: str, where: str = "<yaml text>"):
    """Parses YAML ``text`` strictly: at most :data:`MAX_YAML_BYTES`, no aliases, no tags,
    string keys only, no duplicate keys, YAML 1.2 core scalars (``off`` and ``1:30`` are
    strings, quoted scalars are strings). Raises a one-line ValueError naming ``where``."""
    if len(text) > MAX_YAML_BYTES:
        raise ValueError(f"{where}: larger than the limit of {MAX_YAML_BYTES} bytes")
    try:
        return _parse_strict(text)
    except _YamlProblem as err:
        mark = err.mark
        at = f" (line {mark.line + 1}, column {mark.column + 1})" if mark is not None else ""
        prefix = f"{err.path}: " if err.path else ""
        raise ValueError(f"{where}: {prefix}{err.what}{at}") from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        if getattr(err, "problem", None) and mark is not None:
            raise ValueError(
                f"{where}: not valid YAML: {err.problem} (line {mark.line + 1}, "
                f"column {mark.column + 1})"
            ) from None
        detail = " ".join(str(err).split())
        raise ValueError(f"{where}: not valid YAML ({short_repr(detail, 120)})") from None
    except RecursionError:
        raise ValueError(f"{where}: nested deeper than {MAX_YAML_DEPTH} levels") from None


class _Repeated(Exception):
    """A node met twice: an alias (the C composer shares the anchored node)."""


def _no_shared_nodes(node, seen) -> None:
    if id(node) in seen:
        raise _Repeated
    seen.add(id(node))
    if isinstance(node, yaml.SequenceNode):
        for item in node.value:
            _no_shared_nodes(item, seen)
    elif isinstance(node, yaml.MappingNode):
        for key, value in node.value:
            _no_shared_nodes(key, seen)
            _no_shared_nodes(value, seen)


def _parse_with_libyaml(text: str):
    """The data of ``text`` through libyaml's C parser and composer (about 10x faster than
    the pure-Python ones: 1.4 ms against 18 ms for the paper scenario); any problem (an
    alias, bad YAML, a key the rules refuse) raises, and the caller then parses again in
    Python for the usual message."""
    loader = _CStrictLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _no_shared_nodes(node, set())
        return _construct(node, "", 0)
    finally:
        loader.dispose()


_CStrictLoader = None
if getattr(yaml, "__with_libyaml__", False):

    class _CStrictLoader(yaml.CSafeLoader):
        """libyaml's parser and composer with :class:`_StrictLoader`'s scalar tags."""

        def resolve(self, kind, value, implicit):
            if kind is yaml.ScalarNode:
                return _PLAIN if implicit[0] else _STR
            return yaml.resolver.Resolver.resolve(self, kind, value, implicit)


def _parse_strict(text: str):
    """The data of YAML ``text``; raises _YamlProblem or yaml.YAMLError."""
    if _CStrictLoader is not None:
        try:
            return _parse_with_libyaml(text)
        except Exception:  # noqa: BLE001 - the Python parser below names the problem
            pass
    loader = _StrictLoader(text)
    try:
        node = loader.get_single_node()
        return None if node is None else _construct(node, "", 0)
    finally:
        loader.dispose()


def read_text_bounded(filename, what: str = "scenario file", limit: int = MAX_YAML_BYTES) -> str:
    """The UTF-8 text of a regular file of at most ``limit`` bytes; a one-line ValueError
    otherwise (never reads more than ``limit + 1`` bytes, so a device file cannot hang it)."""
    import os
    import stat

    try:
        info = os.stat(filename)
    except OSError:
        raise ValueError(f"{filename}: no such {what}") from None
    if not stat.S_ISREG(info.st_mode):
        raise ValueError(f"{filename}: the {what} must be a regular file")
    try:
        with open(filename, "rb") as f:
            raw = f.read(limit + 1)
    except OSError as err:
        raise ValueError(f"{filename}: cannot read the {what} ({err.strerror})") from None
    if len(raw) > limit:
        raise ValueError(f"{filename}: the {what} is larger than the limit of {limit} bytes")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise ValueError(f"{filename}: cannot read the {what} ({err})") from None


def parse_yaml(*, filename: str | None = None, data: str | None = None):
    """Strict parsing (:func:`strict_yaml_data`) of a file or a string; one-line ValueError
    for a missing file or bad YAML."""
    if filename is not None:
        data = read_text_bounded(filename)
    return strict_yaml_data(data, filename if filename else "<yaml text>")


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
    if len(raw) > MAX_YAML_BYTES:
        raise ValueError(f"--set {path}: VALUE is larger than {MAX_YAML_BYTES} bytes")
    try:
        value = _parse_strict(f"value: {raw}")["value"]
    except _YamlProblem as err:  # e.g. an alias, a tag, a huge integer: name the path
        where = path + (err.path or "value")[len("value") :]
        raise ValueError(f"{_short_path(where)}: {err.what}") from None
    except (yaml.YAMLError, RecursionError):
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
