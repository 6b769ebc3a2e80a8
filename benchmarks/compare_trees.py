"""The main benchmark (``python -m benchmarks``) for several source trees, side by side.

``python -m benchmarks.compare_trees --tree OLD --tree NEW [--rounds R] [benchmark options]``
runs :func:`drake_osprey.bench.runner.run_benchmark` once per round and tree, each in its own
process with that tree alone on ``PYTHONPATH`` (:mod:`benchmarks.trees`), the trees taking
turns (round r starts at tree r), and prints the key figures next to each other: per figure
the median over the rounds per tree, and the last tree's over the first's. The benchmark
options are those of ``python -m benchmarks`` (:mod:`drake_osprey.bench.options`, the same
defaults, but no ``--write``; ``--quiet`` drops the per-round lines; exit code 1 when a
tree's contenders disagree in a round or, with ``--check``, it misses a target). The
quickest run is
``--rounds 1 --repeats 1 --final-time 1 --scaling-times 1 --skip-study --no-warmup
--monte-carlo-runs 0 --skip-process``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks.trees import check_tree, describe_tree, parse_tree, tree_environment
from drake_osprey.bench.options import add_arguments

#: marks the line of the child's stdout that holds its figures (JSON)
MARKER = "FIGURES "

#: the program each child runs: one benchmark, then its key figures as one JSON line. It
#: reads only run_benchmark, check_targets and the report's public fields, which every tree
#: compared has.
CHILD = r"""
import json, sys
from drake_osprey.bench.runner import check_targets, run_benchmark

report = run_benchmark(**json.loads(sys.argv[1]))
figures = {}
for name, s in report.summaries.items():
    figures[f"{name}: median wall (s)"] = s.wall_s
    figures[f"{name}: median sim (s)"] = s.sim_wall_s
    figures[f"{name}: RHS evaluations"] = s.evaluations
    figures[f"{name}: steps"] = s.first.steps
    figures[f"{name}: largest RMS difference to ours (%)"] = 100 * max(
        report.agreement(name).values()
    )
for T, cost in report.scaling_costs().items():
    figures[f"sim s per simulated s, T = {T:g} s"] = cost
for engine, c in report.engine.get("callbacks", {}).items():
    figures[f"Python callbacks per step ({engine})"] = c["per_step"]
study = report.study or {}
if study.get("available"):
    for workers, wall in study["wall_s"].items():
        figures[f"study runner, {workers} worker(s) (s)"] = wall
    figures["study runner speedup"] = study["speedup"]
mc = report.engine.get("monte_carlo")
if mc:
    figures["Monte Carlo plain loop (s)"] = mc["plain_loop_s"]
    for engine in ("compiled", "drake"):
        for workers, wall in mc.get(f"{engine}_s", {}).items():
            figures[f"Monte Carlo run_study {engine}, {workers} worker(s) (s)"] = wall
    if "max_rms_difference" in mc:
        figures["Monte Carlo largest RMS difference (%)"] = 100 * mc["max_rms_difference"]
process = report.engine.get("process")
if process:
    figures["simulate process (s)"] = process["simulate"]
    figures["import pydrake.systems.analysis (s)"] = process["import pydrake.systems.analysis"]
    figures["simulate process / pydrake import"] = process["ratio"]
targets = check_targets(report)
figures["targets met"] = sum(bool(met) for met in targets.values())
figures["targets"] = len(targets)
figures["all contenders agree (1 yes, 0 no)"] = int(report.all_agree)
print("FIGURES " + json.dumps(figures), flush=True)
"""


def benchmark_options(args) -> dict:
    """The keyword arguments of ``run_benchmark`` from the parsed options."""
    return {
        "repeats": args.repeats,
        "final_time": args.final_time,
        "scaling_times": list(args.scaling_times),
        "study": not args.skip_study,
        "warmup": not args.no_warmup,
        "monte_carlo_runs": args.monte_carlo_runs,
        "process": not args.skip_process,
    }


def run_child(tree: Path, options: dict, folder: Path, timeout: float) -> dict:
    """One benchmark of ``tree`` in its own process; its figures by name."""
    env = tree_environment(tree, folder / "pycache")
    proc = subprocess.run(
        [sys.executable, "-c", CHILD, json.dumps(options)],
        capture_output=True,
        text=True,
        env=env,
        cwd=folder / "cwd",
        timeout=timeout,
    )
    lines = [line for line in proc.stdout.splitlines() if line.startswith(MARKER)]
    if proc.returncode != 0 or not lines:
        tail = (proc.stderr.strip().splitlines() or ["(no output)"])[-1]
        raise RuntimeError(f"--tree {tree}: the benchmark exited {proc.returncode}: {tail}")
    return json.loads(lines[-1][len(MARKER) :])


def _format(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, float) and not value.is_integer():
        return f"{value:.4g}"
    return f"{value:g}" if isinstance(value, float) else str(value)


def table(trees: list[Path], figures: list[dict[str, list]]) -> str:
    """Markdown: one row per figure, the median over the rounds per tree, last over first."""
    names = list(dict.fromkeys(name for per_tree in figures for name in per_tree))
    head = ["figure"] + [f"tree {i + 1}" for i in range(len(trees))]
    if len(trees) > 1:
        head.append(f"tree {len(trees)} / tree 1")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for name in names:
        values = []
        for per_tree in figures:
            rounds = [v for v in per_tree.get(name, []) if v is not None]
            values.append(statistics.median(rounds) if rounds else None)
        row = [name] + [_format(v) for v in values]
        if len(trees) > 1:
            first, last = values[0], values[-1]
            row.append(f"{last / first:.3f}" if first and last is not None else "-")
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    benchmark = argparse.ArgumentParser(add_help=False)
    add_arguments(benchmark.add_argument_group("the benchmark's options (python -m benchmarks)"))
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks.compare_trees",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        parents=[benchmark],
    )
    parser.add_argument(
        "--tree",
        action="append",
        required=True,
        metavar="PATH",
        help="a folder holding drake_osprey/ (repeat the option for each tree)",
    )
    parser.add_argument(
        "--rounds", type=int, default=1, help="benchmarks per tree, taking turns (default 1)"
    )
    parser.add_argument(
        "--timeout", type=float, default=3600.0, help="limit per benchmark, s (default 3600)"
    )
    args = parser.parse_args(argv)
    try:
        if args.write:
            raise ValueError("--write: not for compare_trees, which prints its table only")
        trees = [parse_tree(value) for value in args.tree]
        if args.rounds < 1:
            raise ValueError(f"--rounds: must be at least 1, got {args.rounds}")
        if args.repeats < 1:
            raise ValueError(f"--repeats: must be at least 1, got {args.repeats}")
        if args.monte_carlo_runs < 0:
            raise ValueError(f"--monte-carlo-runs: must be >= 0, got {args.monte_carlo_runs}")
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    options = benchmark_options(args)
    figures: list[dict[str, list]] = [{} for _ in trees]
    with tempfile.TemporaryDirectory(prefix="osprey_compare_") as name:
        folder = Path(name)
        (folder / "cwd").mkdir()
        for tree in trees:
            check_tree(tree, tree_environment(tree, folder / "pycache"), name, 120.0)
        for r in range(args.rounds):
            order = list(range(len(trees)))
            order = order[r % len(trees) :] + order[: r % len(trees)]
            for i in order:
                start = time.perf_counter()
                result = run_child(trees[i], options, folder, args.timeout)
                for key, value in result.items():
                    figures[i].setdefault(key, []).append(value)
                wall = time.perf_counter() - start
                if not args.quiet:
                    print(
                        f"[round {r + 1}/{args.rounds}] tree {i + 1}: {wall:.0f} s",
                        file=sys.stderr,
                    )
    print(
        f"python -m benchmarks for {len(trees)} trees, {args.rounds} round(s), options "
        f"{json.dumps(options)}; medians over the rounds."
    )
    print("")
    for i, tree in enumerate(trees):
        print(f"- tree {i + 1}: {tree} ({describe_tree(tree)})")
    print("")
    print(table(trees, figures))
    return exit_code(figures, args.check)


def exit_code(figures: list[dict[str, list]], check: bool) -> int:
    """1 when a tree's contenders disagreed with ours in a round, or with ``check`` when a
    tree missed a target in a round (as ``python -m benchmarks`` per run), else 0."""
    for per_tree in figures:
        if not all(per_tree["all contenders agree (1 yes, 0 no)"]):
            return 1
        if check and any(m < n for m, n in zip(per_tree["targets met"], per_tree["targets"])):
            return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
