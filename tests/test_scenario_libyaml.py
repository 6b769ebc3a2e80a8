"""Scenario YAML goes through libyaml when PyYAML has it, with the same data as PyYAML's
pure-Python composer; every refusal (an alias, a duplicate key, a tag) still comes from the
Python path, with its message.
"""

from __future__ import annotations

import pytest
import yaml

from drake_osprey.scenario import schema, yaml_strict


@pytest.mark.skipif(not getattr(yaml, "__with_libyaml__", False), reason="no libyaml")
def test_libyaml_gives_the_python_composers_data():
    """The paper scenario and a few scalar forms: libyaml's nodes give exactly the data
    of PyYAML's pure-Python composer (YAML 1.2 core scalars, quoted strings)."""
    texts = [
        schema._paper_text(),
        "a: off\nb: '1'\nc: 1:30\nd: .inf\ne: 0x1f\nf: ~\ng: [1, 2.5, true]\n",
    ]
    for text in texts:
        loader = yaml_strict._StrictLoader(text)
        try:
            expected = yaml_strict._construct(loader.get_single_node(), "", 0)
        finally:
            loader.dispose()
        assert yaml_strict._parse_with_libyaml(text) == expected


@pytest.mark.parametrize(
    "text, message",
    [
        ("a: &x 1\nb: *x\n", "aliases (*x) are not allowed (line 2, column 4)"),
        ("a: 1\na: 2\n", "a: duplicate key (line 2, column 1)"),
        ("a: !!python/name:os.system x\n", "tag"),
    ],
)
def test_refusals_still_come_from_the_python_parser(text, message):
    with pytest.raises(ValueError, match="^<t>: ") as info:
        yaml_strict.strict_yaml_data(text, "<t>")
    assert message in str(info.value)
