"""The help texts of ``drake-osprey``: the subcommands they list and the examples they show."""

from __future__ import annotations

import re
import shlex

import pytest

from drake_osprey.cli import FAST_EXIT_COMMANDS, SUBCOMMANDS, build_parser, main
from drake_osprey.cli.common import scenario_from_args

#: the subcommands, written out (not read from the registry)
NAMES = [
    "simulate",
    "diagram",
    "bench",
    "reproduce",
    "scenario",
    "robustness",
    "margins",
    "self-tune",
    "tune",
    "aircraft-compare",
]


def _help(argv, capsys) -> str:
    with pytest.raises(SystemExit) as info:
        main([*argv, "--help"])
    assert info.value.code == 0
    return capsys.readouterr().out


def test_top_level_help_lists_exactly_the_registered_subcommands(capsys):
    text = _help([], capsys)
    section = text.split("\nsubcommands:\n", 1)[1].split("\nExit codes:", 1)[0]
    listed = re.findall(r"^    (\S+)  ", section, re.M)
    assert listed == NAMES
    assert [c.name for c in SUBCOMMANDS] == NAMES
    braces = re.search(r"\{([a-z,-]+)\}", text).group(1)
    assert braces.split(",") == NAMES
    for command in SUBCOMMANDS:  # each with its registry summary (argparse wraps it)
        assert " ".join(command.summary.split()[:4]) in " ".join(section.split())


def test_only_simulate_exits_fast():
    assert FAST_EXIT_COMMANDS == {"simulate"}


def _examples(text: str) -> list[list[str]]:
    """Each ``drake-osprey ...`` command shown in a help text (a trailing backslash
    continues it on the next line), as an argument list."""
    examples, pending = [], None
    for line in text.splitlines():
        stripped = line.strip()
        if pending is None:
            at = stripped.find("drake-osprey ")
            if at < 0 or stripped.startswith("usage:"):
                continue
            stripped = stripped[at:]
            pending = ""
        pending += stripped.rstrip("\\").strip() + " "
        if not stripped.endswith("\\"):
            examples.append(shlex.split(pending))
            pending = None
    return examples


def test_every_example_in_a_subcommand_help_parses(capsys):
    shown = {}
    for name in NAMES:
        text = _help([name], capsys)
        assert max(len(line) for line in text.splitlines()) <= 95, name  # a terminal's width
        examples = _examples(text)
        shown[name] = len(examples)
        for argv in examples:
            assert argv[0] == "drake-osprey" and argv[1] == name, argv
            args = build_parser().parse_args(argv[1:])  # exits (code 2) on a bad example
            assert args.command == name
            _check_values(args)
    assert shown["tune"] == 2 and shown["self-tune"] == 1


def _check_values(args) -> None:
    """The scenario (and for tune the tuning fields) an example's flags give: a ValueError
    if any --set of the example names a bad field or value."""
    if args.command == "tune":
        from drake_osprey.cli.tune import _split_overrides, tuning_from_args
        from drake_osprey.studies.tuning.gain_search import check_implementation

        _split_overrides(args)
        check_implementation(scenario_from_args(args), tuning_from_args(args))
    elif hasattr(args, "overrides"):
        scenario_from_args(args)


def test_the_tune_examples_set_what_they_say(capsys):
    text = _help(["tune"], capsys)
    first, second = _examples(text)
    assert first[first.index("--set") + 1] == "tuning.max_abs_du_dt=300"
    assert "controller.sample_rate=200" in second and "tuning.max_rms=0.2" in second
    assert "--set controller.sample_rate=200 \\\n    --set tuning.max_steady_state" in text
    assert second[second.index("--out") + 1] == "tuned200"


def test_robustness_quick_help_counts_what_quick_sweeps(capsys):
    from drake_osprey.studies.robustness.parameters import QUICK

    text = " ".join(_help(["robustness"], capsys).split())
    counts = re.search(
        r"--quick coarse: (\d+) controllers, (\d+) imperfections, (\d+) draws", text
    )
    assert counts, text
    assert tuple(map(int, counts.groups())) == (
        len(QUICK.controllers),
        len(QUICK.imperfections),
        QUICK.draws,
    )
    assert len(QUICK.maps) == 1 and "one 2 x 2 map" in text
    grid = QUICK.grid(QUICK.maps[0])
    assert (len(grid.x_values), len(grid.y_values)) == (2, 2)
