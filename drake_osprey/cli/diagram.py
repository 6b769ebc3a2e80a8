"""`drake-osprey diagram`: the closed loop as Graphviz source and SVG."""

from __future__ import annotations

import argparse


def add(sub) -> None:
    from drake_osprey.io import graphviz as diagrams

    p = sub.add_parser(
        "diagram",
        help="write the closed loop's Graphviz source and SVG",
        description=diagrams.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", default="diagrams", help="output folder (default: diagrams)")
    p.set_defaults(run=lambda args: diagrams.main(args.out))
