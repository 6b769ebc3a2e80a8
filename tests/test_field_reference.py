"""The scenario field reference (the user guide's table) covers every field of the schema,
with a unit, and its defaults are the shipped paper scenario's."""

from __future__ import annotations

import re
from pathlib import Path

import yaml

import drake_osprey
from drake_osprey.scenario.field_reference import (
    FIELD_UNITS,
    field_reference_markdown,
    scenario_fields,
)

PAPER_YAML = Path(drake_osprey.__file__).parent / "scenario" / "data" / "paper_scenario.yaml"


def _yaml_leaves(value, path: str = ""):
    """Leaf paths of a YAML tree, lists of mappings as [i] (numbers and matrices are leaves)."""
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _yaml_leaves(item, f"{path}.{key}" if path else key)
    elif isinstance(value, list) and value and isinstance(value[0], (dict, list)):
        if isinstance(value[0], list) and not isinstance((value[0] or [None])[0], (dict, list)):
            yield path, value  # a matrix
        else:
            yield from _yaml_leaves(value[0], f"{path}[i]" if "[i]" not in path[-3:] else path)
    else:
        yield path, value


def test_every_field_has_one_entry_and_every_entry_a_field():
    paths = [row.path for row in scenario_fields()]
    assert len(paths) == len(set(paths))
    assert set(paths) == set(FIELD_UNITS)
    for row in scenario_fields():
        assert row.unit and row.meaning and row.type, row


def test_the_paper_files_fields_are_all_in_the_reference():
    tree = yaml.safe_load(PAPER_YAML.read_text())
    leaves = dict(_yaml_leaves(tree))
    # YAML nests the segments of a channel as lists of lists: channels[i][j]
    leaves = {re.sub(r"channels\[i\]", "channels[i][j]", p): v for p, v in leaves.items()}
    reference = {row.path: row for row in scenario_fields()}
    assert set(leaves) <= set(reference), set(leaves) - set(reference)
    for path, value in leaves.items():  # the defaults shown are the file's values
        shown = reference[path].default
        if isinstance(value, str) and re.fullmatch(r"[-+]?\d+\.?\d*e[-+]?\d+", value):
            value = float(value)  # YAML 1.2's 1.0e6, a string to PyYAML's YAML 1.1
        if isinstance(value, bool) or value is None:
            assert shown == {True: "True", False: "False", None: "null"}[value], path
        elif isinstance(value, (int, float)):
            assert float(shown) == float(value), path
        elif isinstance(value, str):
            assert shown == value, path
        elif isinstance(value, list) and value and isinstance(value[0], list):
            assert shown == f"{len(value)} x {len(value[0])} matrix", path


def test_markdown_table_has_a_row_per_field():
    table = field_reference_markdown().splitlines()
    assert table[0] == "| field | type | unit | default (paper) | meaning |"
    assert len(table) == 2 + len(FIELD_UNITS)
    assert "| `metrics.steady_state_window` | `float \\| None` | s | `null` |" in "\n".join(table)
