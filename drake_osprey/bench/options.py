"""The benchmark's command line: its description and options, shared by its two entry
points, ``drake-osprey bench`` and ``python -m benchmarks`` (both in
:mod:`drake_osprey.cli.bench`).
"""

from __future__ import annotations

import argparse

__all__ = ["DESCRIPTION", "add_arguments"]

#: the --help text of both entry points (plain text for a terminal)
DESCRIPTION = """\
Benchmark our closed loop against the same closed loop written for python-control and for
SciPy, on the paper scenario, in one process, alternating the contenders:
  1. our default settings (fused backend, RK3, accuracy 1e-5, boundary layer);
  2. the same with the exact signum of eq. (24) at accuracy 1e-4;
  3. python-control blocks joined by control.interconnect (solve_ivp RK45, rtol 1e-6);
  4. one SciPy solve_ivp right-hand side (RK45, rtol 1e-6, atol 1e-9);
  5. ours at the final times of --scaling-times (cost per simulated second);
plus the study runner on 20 runs with 1 and 2 workers (unless --skip-study).

Prints median wall times, RHS evaluations, cost per evaluation, RMS errors and the targets.
Needs python-control and SciPy.

Exit codes: 0 success, 1 a contender's RMS errors disagree with ours by more than 0.5% (or,
with --check, a target is missed), 2 bad input or missing packages.
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Adds the benchmark's options (``--repeats``, ``--final-time`` in s,
    ``--scaling-times`` in s, ``--write``, ``--check``, ...) to ``parser``."""
    parser.add_argument(
        "--repeats", type=int, default=5, help="repetitions per contender (default 5)"
    )
    parser.add_argument(
        "--final-time",
        type=float,
        default=None,
        help="final time of contenders 1-4, s (default: the scenario's, 20)",
    )
    parser.add_argument(
        "--scaling-times",
        type=float,
        nargs="+",
        default=[20.0, 40.0, 80.0],
        help="final times of the cost-growth study, s (default 20 40 80)",
    )
    parser.add_argument(
        "--write",
        nargs="?",
        const="benchmarks/results.md",
        default=None,
        metavar="PATH",
        help="write the results as Markdown (default path: benchmarks/results.md)",
    )
    parser.add_argument(
        "--skip-study", action="store_true", help="skip the study-runner scaling test"
    )
    parser.add_argument("--no-warmup", action="store_true", help="skip the untimed warm-up")
    parser.add_argument(
        "--check",
        action="store_true",
        help="exit with code 1 when a speed target is missed (always when a contender's "
        "RMS errors disagree); the targets include the engine's: Drake path within 50x of "
        "the compiled engine, about one Python callback per step, the Monte Carlo ratios, "
        "engine agreement, the whole simulate process within 2.5x of the pydrake import",
    )
    parser.add_argument(
        "--quiet", action="store_true", help="no progress messages (the report is printed)"
    )
    parser.add_argument(
        "--monte-carlo-runs",
        type=int,
        default=200,
        help="runs of the Monte Carlo row (compiled vs Drake study runner; 0 skips it)",
    )
    parser.add_argument(
        "--skip-process", action="store_true", help="skip the whole-process timing"
    )
