"""Write the closed loop's block diagram: Graphviz source, and SVG when `dot` is installed.

`drake-osprey diagram --out diagrams/` writes ``closed_loop.dot`` (from
``Diagram.GetGraphvizString`` of the Python-block closed loop, with Drake's per-process
system ids renumbered so the file is reproducible) and ``closed_loop.svg`` rendered by
graphviz's ``dot`` (``apt-get install graphviz``); without ``dot`` it says so and writes
only the source.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

from drake_osprey.closed_loop import build_closed_loop
from drake_osprey.scenario import paper_scenario

__all__ = ["closed_loop_graphviz", "normalize_graphviz", "main"]

_ID = re.compile(r"(?<![A-Za-z0-9])(_|s|cluster|clusters)(\d+)(?=[^0-9]|$)")


def normalize_graphviz(text: str) -> str:
    """Renumbers Drake's system ids (``s12``, ``cluster12diagram``, ``digraph _12``) in order
    of first appearance, so two builds of the same diagram give the same text."""
    mapping: dict[str, str] = {}

    def renumber(match):
        number = match.group(2)
        mapping.setdefault(number, str(len(mapping) + 1))
        return match.group(1) + mapping[number]

    return _ID.sub(renumber, text)


def closed_loop_graphviz(max_depth: int = 1) -> str:
    """Graphviz source of the paper's closed loop built from the Python blocks."""
    diagram, _ = build_closed_loop(paper_scenario(), backend="python")
    return normalize_graphviz(diagram.GetGraphvizString(max_depth=max_depth))


def main(out_dir: str = "diagrams") -> int:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    dot_path = out / "closed_loop.dot"
    dot_path.write_text(closed_loop_graphviz(), encoding="utf-8")
    print(f"wrote {dot_path}")
    dot = shutil.which("dot")
    if dot is None:
        print(
            "graphviz `dot` is not installed (apt-get install graphviz): SVG not rendered",
            file=sys.stderr,
        )
        return 0
    svg_path = out / "closed_loop.svg"
    subprocess.run([dot, "-Tsvg", str(dot_path), "-o", str(svg_path)], check=True)
    print(f"wrote {svg_path}")
    return 0
