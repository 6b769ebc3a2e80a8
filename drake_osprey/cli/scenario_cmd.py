"""`drake-osprey scenario`: print the effective scenario as YAML."""

from __future__ import annotations

import sys

from drake_osprey.cli import command_summary
from drake_osprey.cli.common import add_scenario_flags, scenario_from_args


def add(sub) -> None:
    """Adds the scenario subcommand to the subparsers ``sub``."""
    p = sub.add_parser(
        "scenario",
        help=command_summary("scenario"),
        description="Print the full effective scenario as YAML: save it, edit it, and pass\n"
        "it back with --scenario to repeat a run exactly.",
    )
    add_scenario_flags(p)
    p.add_argument(
        "--out",
        default=None,
        metavar="FILE",
        help="write to FILE (a new or regular file; '-' or no --out: stdout)",
    )
    p.set_defaults(run=_run_scenario)


def _run_scenario(args) -> int:
    from pathlib import Path

    from drake_osprey.io.files import atomic_write, check_output_file

    if args.out and args.out != "-":
        check_output_file(args.out, "--out")
    text = scenario_from_args(args).to_yaml()
    if args.out and args.out != "-":
        atomic_write(Path(args.out), lambda f: f.write(text.encode()))
    else:
        sys.stdout.write(text)
    return 0
