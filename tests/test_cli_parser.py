"""The one-subcommand parser of ``drake-osprey``: ``main`` builds only the subcommand given,
and every parse error and ``--help`` still reads as the full parser's.
"""

from __future__ import annotations

import pytest

from drake_osprey.cli import COMMAND_MODULES, build_parser, main


def _full_parser_error(argv, capsys) -> str:
    with pytest.raises(SystemExit) as info:
        build_parser().parse_args(argv)
    assert info.value.code == 2
    return capsys.readouterr().err


def test_full_parser_has_every_subcommand():
    parser = build_parser()
    (sub,) = [a for a in parser._actions if isinstance(a.choices, dict)]
    assert list(sub.choices) == list(COMMAND_MODULES)


@pytest.mark.parametrize(
    "argv, error",
    [
        (
            ["simulate", "--no-such-flag"],
            "drake-osprey: error: unrecognized arguments: --no-such-flag",
        ),
        (
            ["simulate", "--final-time", "abc"],
            "drake-osprey simulate: error: argument --final-time: invalid float value: 'abc'",
        ),
        (
            ["simulate", "--backend", "bogus"],
            "drake-osprey simulate: error: argument --backend: invalid choice: 'bogus'",
        ),
        (
            ["scenario", "--no-such-flag"],
            "drake-osprey: error: unrecognized arguments: --no-such-flag",
        ),
    ],
    ids=["simulate-unknown-option", "simulate-bad-float", "simulate-bad-choice", "scenario"],
)
def test_parse_errors_are_the_full_parsers(argv, error, capsys):
    """The one-subcommand parser hands every error to the full parser: exit code 2 and the
    full parser's stderr, one line: argparse's message for that error and where the help
    is."""
    expected = _full_parser_error(argv, capsys)
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err == expected
    assert len(err.splitlines()) == 1 and err.startswith(error), err
    prog = error.split(": error:")[0]
    assert err.endswith(f" (see {prog} --help)\n"), err


def test_subcommand_help_is_the_full_parsers(capsys):
    """``simulate --help`` from the one-subcommand parser equals the full parser's."""
    with pytest.raises(SystemExit):
        build_parser().parse_args(["simulate", "--help"])
    expected = capsys.readouterr().out
    with pytest.raises(SystemExit) as info:
        main(["simulate", "--help"])
    assert info.value.code == 0
    assert capsys.readouterr().out == expected
