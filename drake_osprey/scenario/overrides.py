"""Overrides ``dotted.path=VALUE`` (``--set``): parsing them and applying them to parsed YAML.

A path names a field as the error messages do: ``controller.beta[0][0]`` (or
``controller.beta.0.0``); VALUE is one line of YAML, parsed by the strict rules of
:mod:`drake_osprey.scenario.yaml_strict`.
"""

from __future__ import annotations

import copy
import re

from drake_osprey.scenario.yaml_strict import MAX_YAML_BYTES, strict_value

__all__ = ["apply_overrides", "parse_override"]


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
    return path, strict_value(raw, path)


def apply_overrides(data: dict, overrides) -> dict:
    """Applies ``(dotted path, value)`` pairs (or ``"path=VALUE"`` strings) to parsed YAML
    ``data`` in order, returning a new structure. A path through a missing key creates it
    (the strict conversion then reports it as an unknown key); list indices must exist."""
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
