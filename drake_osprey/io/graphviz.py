"""Write the closed loop's block diagram: Graphviz source, and SVG when `dot` is installed.

`drake-osprey diagram --out diagrams/` writes ``closed_loop.dot`` (from
``Diagram.GetGraphvizString`` of the Python-block closed loop of the paper scenario) and
``closed_loop.svg`` rendered by graphviz's ``dot`` (``apt-get install graphviz``); without
``dot`` it says so and writes only the source.

Drake's Graphviz text is not reproducible as it stands: node names carry per-process system
ids (``s12``, ``cluster12diagram``), and the edges come out in the order of the systems'
memory addresses. :func:`normalize_graphviz` renumbers the ids by rank (creation order)
and sorts each run of edge lines, so every process and build gives the same file.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

from drake_osprey.loop import build_closed_loop
from drake_osprey.scenario import paper_scenario

__all__ = ["closed_loop_graphviz", "normalize_graphviz", "render_svg", "main"]

_ID = re.compile(r"(?<![A-Za-z0-9])(_|s|cluster|clusters)(\d+)(?=[^0-9]|$)")
_NUMBER = re.compile(r"(\d+)")


def _natural_key(line: str):
    return [int(part) if part.isdigit() else part for part in _NUMBER.split(line)]


def normalize_graphviz(text: str) -> str:
    """Drake Graphviz text made reproducible (see module docstring).

    System ids (``s12``, ``cluster12diagram``, ``digraph _12``) become their rank among the
    ids in the text (1, 2, ...; ids grow in creation order), and every run of consecutive
    edge lines (``a -> b``) is sorted, since Drake emits edges in pointer order.
    """
    ids = sorted({int(match.group(2)) for match in _ID.finditer(text)})
    rank = {str(value): str(i + 1) for i, value in enumerate(ids)}
    text = _ID.sub(lambda match: match.group(1) + rank[str(int(match.group(2)))], text)
    lines = text.split("\n")
    out: list[str] = []
    run: list[str] = []
    for line in lines:
        if " -> " in line:
            run.append(line)
            continue
        out.extend(sorted(run, key=_natural_key))
        run = []
        out.append(line)
    out.extend(sorted(run, key=_natural_key))
    return "\n".join(out)


def closed_loop_graphviz(max_depth: int = 1) -> str:
    """Normalized Graphviz source of the paper's closed loop built from the Python blocks."""
    diagram, _ = build_closed_loop(paper_scenario(), backend="python")
    return normalize_graphviz(diagram.GetGraphvizString(max_depth=max_depth))


def render_svg(dot_path: Path, svg_path: Path) -> bool:
    """Renders ``dot_path`` to ``svg_path`` with graphviz ``dot``; False when not installed."""
    dot = shutil.which("dot")
    if dot is None:
        return False
    subprocess.run([dot, "-Tsvg", str(dot_path), "-o", str(svg_path)], check=True)
    return True


def main(out_dir: str = "diagrams") -> int:
    """Writes ``closed_loop.dot`` (and ``closed_loop.svg`` when ``dot`` exists) to ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    dot_path = out / "closed_loop.dot"
    dot_path.write_text(closed_loop_graphviz(), encoding="utf-8")
    print(f"wrote {dot_path}")
    svg_path = out / "closed_loop.svg"
    if not render_svg(dot_path, svg_path):
        print(
            f"graphviz `dot` is not installed (apt-get install graphviz): {svg_path} not rendered",
            file=sys.stderr,
        )
        return 0
    print(f"wrote {svg_path}")
    return 0
