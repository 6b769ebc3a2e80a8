"""`drake-osprey diagram`: the closed loop as Graphviz source and SVG."""

from __future__ import annotations

import argparse

from drake_osprey.cli import command_summary

DESCRIPTION = """\
Write the closed loop's block diagram into --out: closed_loop.dot (Drake's
Diagram.GetGraphvizString of the Python-block closed loop of the paper scenario, with
system ids renumbered by creation order and edges sorted, so every run gives the same
file) and closed_loop.svg rendered by Graphviz's dot. Without dot (apt-get install
graphviz) it says so and writes only the .dot file.
"""


def add(sub) -> None:
    """Adds the diagram subcommand to the subparsers ``sub``."""

    p = sub.add_parser(
        "diagram",
        help=command_summary("diagram"),
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", default="diagrams", help="output folder (default: diagrams)")
    p.set_defaults(run=_run_diagram)


def _run_diagram(args) -> int:
    """Refuses a --out that is not a folder, or whose .dot/.svg is not a regular file."""
    from drake_osprey.io import graphviz as diagrams
    from drake_osprey.io.files import check_output_file, check_study_dir

    out = check_study_dir(args.out)
    for name in ("closed_loop.dot", "closed_loop.svg"):
        check_output_file(out / name, "--out")
    return diagrams.main(args.out)
