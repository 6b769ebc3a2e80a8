"""drake-osprey: simulate the robust optimal controller of the Osprey UAV paper.

Subcommands:
  simulate   run a scenario (default: the paper's), write Figures 1-6, trajectory.csv,
             summary.json; --scenario FILE and repeatable --set dotted.path=VALUE
  scenario   print the effective scenario (same --scenario/--set) as YAML
  diagram    write the closed loop's Graphviz source (and SVG when `dot` is installed)
  bench      benchmark against python-control and SciPy (needs the `bench` extra)
  reproduce  regenerate the paper's Figures 1-6 and Tables 1-4 with a report
  self-tune  adapt the gains online until they converge, freeze them, re-run (section 5)
  tune       search gains with CMA-ES over Monte Carlo draws for objective and constraints

Exit codes: 0 success, 1 a run failed (diverged, integrator failure), 2 bad input.
"""

from __future__ import annotations

import argparse
import importlib
import sys

__all__ = ["main", "build_parser"]

#: subcommand modules, in --help order; each has add(subparsers)
COMMANDS = ("simulate", "diagram", "bench", "reproduce", "scenario_cmd", "self_tune", "tune")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="drake-osprey",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        importlib.import_module(f"drake_osprey.cli.{command}").add(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except ValueError as err:
        print(f"error: {' '.join(str(err).split())}", file=sys.stderr)
        return 2
