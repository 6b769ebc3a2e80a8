"""Start-up of ``import drake_osprey`` and of a ``simulate`` process, source trees side by side.

``python -m benchmarks.startup --tree OLD --tree NEW [--rounds 5]`` times whole processes:

- ``python -c "import pydrake.systems.analysis"``, the floor (no tree);
- ``python -c "import drake_osprey"``, per tree;
- ``python -m drake_osprey.cli simulate --no-figures --out DIR`` (the paper scenario), per
  tree;

each tree alone on ``PYTHONPATH`` (:mod:`benchmarks.trees`), in an empty folder, bytecode
written by an untimed first round. Every round runs every command once, the order shifted by
one command per round (:func:`drake_osprey.bench.processes.time_processes`), so the load of a
shared machine reaches each alike. Prints a Markdown table: median and minimum wall time,
median CPU time (user + system), and the median's excess over and ratio to the floor's.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

from benchmarks.trees import (
    base_environment,
    check_tree,
    describe_tree,
    parse_tree,
    tree_environment,
)
from drake_osprey.bench.processes import Command, ProcessTimes, time_processes

FLOOR = 'python -c "import pydrake.systems.analysis"'
IMPORT = 'python -c "import drake_osprey"'
SIMULATE = "python -m drake_osprey.cli simulate --no-figures --out DIR"


def commands(trees: list[Path], folder: Path) -> list[tuple[str, str, Command]]:
    """(process, tree, Command) of the floor and of each tree's import and simulate; the
    subprocesses run in ``folder``'s empty ``cwd`` with their bytecode in its ``pycache``
    and the runs written to its ``run_<i>``."""
    prefix, cwd = folder / "pycache", str(folder / "cwd")
    os.makedirs(cwd, exist_ok=True)
    floor = (sys.executable, "-c", "import pydrake.systems.analysis")
    out = [(FLOOR, "-", Command("floor", floor, base_environment(prefix), cwd))]
    for i, tree in enumerate(trees):
        argv = (sys.executable, "-c", "import drake_osprey")
        out.append(
            (IMPORT, str(tree), Command(f"import {i}", argv, tree_environment(tree, prefix), cwd))
        )
    for i, tree in enumerate(trees):
        run = str(folder / f"run_{i}")
        argv = (sys.executable, "-m", "drake_osprey.cli", "simulate", "--no-figures", "--out", run)
        out.append(
            (
                SIMULATE,
                str(tree),
                Command(f"simulate {i}", argv, tree_environment(tree, prefix), cwd),
            )
        )
    return out


def table(rows: list[tuple[str, str, ProcessTimes]]) -> str:
    """The Markdown table of (process, tree, times) rows; the first row is the floor."""
    floor = rows[0][2].median_wall
    lines = [
        "| process | tree | median wall (s) | min wall (s) | median CPU (s) "
        "| median - floor (s) | median / floor |",
        "|---|---|---|---|---|---|---|",
    ]
    for process, tree, t in rows:
        lines.append(
            f"| `{process}` | {tree} | {t.median_wall:.3f} | {t.min_wall:.3f} | "
            f"{t.median_cpu:.3f} | {t.median_wall - floor:+.3f} | {t.median_wall / floor:.2f} |"
        )
    return "\n".join(lines)


def _load() -> str:
    try:
        return " ".join(f"{v:.2f}" for v in os.getloadavg())
    except OSError:
        return "unknown"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks.startup",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--tree",
        action="append",
        required=True,
        metavar="PATH",
        help="a folder holding drake_osprey/ (repeat the option for each tree)",
    )
    parser.add_argument("--rounds", type=int, default=5, help="timed rounds (default 5)")
    parser.add_argument(
        "--timeout", type=float, default=120.0, help="limit per process, s (default 120)"
    )
    args = parser.parse_args(argv)
    try:
        trees = [parse_tree(value) for value in args.tree]
        if args.rounds < 1:
            raise ValueError(f"--rounds: must be at least 1, got {args.rounds}")
        if not args.timeout > 0:
            raise ValueError(f"--timeout: must be positive, got {args.timeout}")
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory(prefix="osprey_startup_") as name:
        folder = Path(name)
        rows = commands(trees, folder)
        for tree in trees:
            check_tree(tree, tree_environment(tree, folder / "pycache"), name, args.timeout)
        timed = [command for _, _, command in rows]
        time_processes(timed, 1, timeout=args.timeout)  # untimed: writes the bytecode
        load_before = _load()
        times = time_processes(timed, args.rounds, timeout=args.timeout, rotate=True)
        load_after = _load()
    print(
        f"Whole processes, {args.rounds} rounds, the order shifted by one command per round; "
        f"Python {sys.version.split()[0]} ({sys.executable}); load average (1, 5, 15 min) "
        f"{load_before} before, {load_after} after."
    )
    print("")
    print(table([(process, tree, times[c.name]) for process, tree, c in rows]))
    print("")
    for tree in trees:
        print(f"- {tree}: {describe_tree(tree)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
