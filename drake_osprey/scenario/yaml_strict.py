"""Strict parsing of YAML text into plain Python data (the first step of every load).

PyYAML's parser and composer, with rules of our own: at most :data:`MAX_YAML_BYTES`, no
aliases, no tags, string keys only, no duplicate or merge keys, at most
:data:`MAX_YAML_DEPTH` levels, YAML 1.2 core scalars (``off`` and ``1:30`` stay strings,
quoted scalars are strings). Every refusal is a one-line ``ValueError`` naming the place.
"""

from __future__ import annotations

import os
import re
import stat

import yaml

from drake_osprey.scenario.messages import short_repr

__all__ = [
    "MAX_YAML_BYTES",
    "MAX_YAML_DEPTH",
    "MAX_YAML_INT",
    "parse_yaml",
    "read_text_bounded",
    "strict_value",
    "strict_yaml_data",
]

#: largest YAML text accepted (bytes); the paper scenario is about 5 KB
MAX_YAML_BYTES = 1 << 20
#: deepest nesting of lists and mappings accepted in a YAML document
MAX_YAML_DEPTH = 32
#: largest magnitude of an integer literal (anything bigger is refused, not converted)
MAX_YAML_INT = 2**63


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
    """The data of ``text`` through libyaml's C parser and composer (a scenario is parsed
    by every ``simulate``, and the C composer is several times faster than the Python one);
    any problem (an alias, bad YAML, a key the rules refuse) raises, and the caller then
    parses again in Python, whose composer gives the marks of the usual message."""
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


def parse_yaml(
    *, filename: str | None = None, data: str | None = None, what: str = "scenario file"
):
    """Strict parsing (:func:`strict_yaml_data`) of a file or a string; one-line ValueError
    for a missing file or bad YAML (``what``: the file's kind, as the message names it)."""
    if filename is not None:
        data = read_text_bounded(filename, what)
    return strict_yaml_data(data, filename if filename else "<yaml text>")


def strict_value(raw: str, path: str):
    """The value of ``raw``, one line of YAML (a scalar or a flow list/mapping: ``exact``,
    ``30``, ``.nan``, ``[1, 2]``), by the rules above: the VALUE of ``--set path=VALUE``.
    A one-line ValueError naming ``path`` (and the entry within the value) otherwise."""
    try:
        return _parse_strict(f"value: {raw}")["value"]
    except _YamlProblem as err:  # e.g. an alias, a tag, a huge integer: name the path
        where = path + (err.path or "value")[len("value") :]
        raise ValueError(f"{_short_path(where)}: {err.what}") from None
    except (yaml.YAMLError, RecursionError):
        raise ValueError(f"{path}: VALUE is not valid YAML, got {short_repr(raw)}") from None
