"""The committed block diagram (diagrams/) matches what the code builds today."""

import subprocess
import sys
from pathlib import Path

import pytest

from drake_osprey.io import graphviz as diagrams
from drake_osprey.loop import SIGNALS, build_closed_loop
from drake_osprey.scenario import paper_scenario

ROOT = Path(__file__).resolve().parents[1]
COMMITTED_DOT = ROOT / "diagrams" / "closed_loop.dot"
COMMITTED_SVG = ROOT / "diagrams" / "closed_loop.svg"

# Builds other systems first (shifting Drake's system ids and the memory layout), then
# prints the normalized diagram: the text must not depend on either.
_OTHER_PROCESS = """
import sys
from pydrake.systems.primitives import ConstantVectorSource
from drake_osprey.loop import build_closed_loop
from drake_osprey.scenario import paper_scenario
junk = [bytearray(1000 * i) for i in range(40)]
keep = [ConstantVectorSource([1.0]) for _ in range(5)]
build_closed_loop(paper_scenario(), backend="fused")
from drake_osprey.io.graphviz import closed_loop_graphviz
sys.stdout.write(closed_loop_graphviz())
"""


def test_committed_dot_matches_the_code():
    assert COMMITTED_DOT.read_text(encoding="utf-8") == diagrams.closed_loop_graphviz(), (
        "diagrams/closed_loop.dot is stale: run `drake-osprey diagram --out diagrams/`"
    )


def test_graphviz_is_reproducible_across_processes():
    other = subprocess.run(
        [sys.executable, "-c", _OTHER_PROCESS],
        capture_output=True,
        text=True,
        check=True,
        timeout=300,
    ).stdout
    assert other == diagrams.closed_loop_graphviz()


def test_dot_shows_every_block_and_every_connection():
    """Independent of the normalizer: map each edge back to (system name, port name)."""
    text = COMMITTED_DOT.read_text(encoding="utf-8")
    diagram, _ = build_closed_loop(paper_scenario(), backend="python")
    systems = diagram.GetSystems()
    for system in systems:
        assert f"name={system.get_name()}\n" in text
    for port in SIGNALS:
        assert f">{port}</TD>" in text
    # node id -> system name, read from the .dot itself
    node_names = {}
    current = None
    for line in text.splitlines():
        if line.startswith("s") and "[shape=none, border=0" in line:
            current = line.split(" ")[0]
        elif line.startswith("name=") and current is not None:
            node_names[current] = line[len("name=") :]
            current = None
    edges = set()
    for line in text.splitlines():
        if " -> " in line and "out:" not in line:
            src, dst = line.split(" -> ")
            s_node, s_port, _ = src.split(":")
            d_node, d_port, _ = dst.split(":")
            edges.add((node_names[s_node], int(s_port[1:]), node_names[d_node], int(d_port[1:])))
    expected = set()
    for (dst_system, dst_port), (src_system, src_port) in diagram.connection_map().items():
        expected.add((src_system.get_name(), int(src_port), dst_system.get_name(), int(dst_port)))
    assert edges == expected
    assert len(expected) == 11


def test_normalize_renumbers_by_rank_and_sorts_edges():
    raw = (
        "digraph _40 {\nsubgraph cluster40diagram {\ns33 [label=a];\ns7 [label=b];\n"
        "s33:y0:e -> s7:u0:w\ns7:y0:e -> s33:u0:w\ns7:y0:e -> s40out:0:w [color=green];\n"
        "}\n}\n"
    )
    expected = (
        "digraph _3 {\nsubgraph cluster3diagram {\ns2 [label=a];\ns1 [label=b];\n"
        "s1:y0:e -> s2:u0:w\ns1:y0:e -> s3out:0:w [color=green];\ns2:y0:e -> s1:u0:w\n"
        "}\n}\n"
    )
    assert diagrams.normalize_graphviz(raw) == expected


def test_diagram_command_writes_dot_and_svg(tmp_path, capsys):
    assert diagrams.main(str(tmp_path)) == 0
    assert (tmp_path / "closed_loop.dot").read_text() == COMMITTED_DOT.read_text()
    if diagrams.shutil.which("dot") is None:
        assert "not installed" in capsys.readouterr().err
        pytest.skip("graphviz `dot` not installed (apt-get install graphviz): SVG not checked")
    svg = (tmp_path / "closed_loop.svg").read_text()
    assert svg.lstrip().startswith("<?xml") and "</svg>" in svg


def test_diagram_command_without_dot_says_so(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(diagrams.shutil, "which", lambda name: None)
    assert diagrams.main(str(tmp_path)) == 0
    err = capsys.readouterr().err
    assert "graphviz `dot` is not installed" in err and "apt-get install graphviz" in err
    assert not (tmp_path / "closed_loop.svg").exists()


def test_committed_svg_shows_every_block():
    svg = COMMITTED_SVG.read_text(encoding="utf-8")
    diagram, _ = build_closed_loop(paper_scenario(), backend="python")
    for system in diagram.GetSystems():
        assert f"name={system.get_name()}" in svg
