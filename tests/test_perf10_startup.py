"""Issue 10, target B: what a ``simulate`` process no longer does.

- ``main`` builds only the given subcommand's parser; its errors are still the full
  parser's (checked against argparse on the full parser itself);
- scenario YAML goes through libyaml when PyYAML has it, with the same data as PyYAML's
  pure-Python composer, and every refusal still comes from the Python path;
- a ``simulate`` process imports no other subcommand's modules.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from drake_osprey.cli import COMMAND_MODULES, build_parser, main
from drake_osprey.scenario import schema, yaml_strict

REPO = Path(__file__).resolve().parents[1]


def _full_parser_error(argv, capsys) -> str:
    with pytest.raises(SystemExit) as info:
        build_parser().parse_args(argv)
    assert info.value.code == 2
    return capsys.readouterr().err


def test_command_names_are_the_full_parsers():
    parser = build_parser()
    (sub,) = [a for a in parser._actions if isinstance(a.choices, dict)]
    assert list(sub.choices) == list(COMMAND_MODULES)


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "--no-such-flag"],
        ["simulate", "--final-time", "abc"],
        ["simulate", "--backend", "bogus"],
        ["scenario", "--no-such-flag"],
    ],
)
def test_parse_errors_are_the_full_parsers(argv, capsys):
    """The one-subcommand parser hands every error to the full parser: same exit code
    (2) and the same stderr, usage line with every subcommand included."""
    expected = _full_parser_error(argv, capsys)
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    assert capsys.readouterr().err == expected
    assert "{simulate,diagram," in expected or "usage: drake-osprey" in expected


def test_subcommand_help_is_unchanged(capsys):
    """``simulate --help`` from the one-subcommand parser equals the full parser's."""
    with pytest.raises(SystemExit):
        build_parser().parse_args(["simulate", "--help"])
    expected = capsys.readouterr().out
    with pytest.raises(SystemExit) as info:
        main(["simulate", "--help"])
    assert info.value.code == 0
    assert capsys.readouterr().out == expected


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


def test_simulate_process_imports_no_other_subcommand(tmp_path, run_python):
    """``main(["simulate", ...])`` imports no module of another subcommand (bench,
    reproduce, robustness, tuning) and no matplotlib."""
    code = f"""
        import sys
        from drake_osprey.cli import main
        code = main(["simulate", "--out", {str(tmp_path / "out")!r}, "--no-figures"])
        others = sorted(m for m in sys.modules if m.startswith(("drake_osprey.cli.",
                        "drake_osprey.bench", "drake_osprey.studies", "matplotlib")))
        print(code, others)
    """
    proc = run_python(code, tmp_path)
    assert proc.returncode == 0, proc.stderr
    last = proc.stdout.strip().splitlines()[-1]
    assert last == "0 ['drake_osprey.cli.common', 'drake_osprey.cli.simulate']", last
