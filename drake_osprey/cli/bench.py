"""`drake-osprey bench`: the benchmark against python-control and SciPy."""

from __future__ import annotations

import argparse
import sys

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


def add(sub) -> None:
    """Registers ``drake-osprey bench`` (options of
    :func:`drake_osprey.bench.runner.add_arguments`) on the subparsers ``sub``."""
    from drake_osprey import bench

    p = sub.add_parser(
        "bench",
        help="benchmark against python-control and SciPy (needs both installed)",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    bench.runner.add_arguments(p)
    p.set_defaults(
        run=lambda args: bench.runner.run(args, " ".join(["drake-osprey"] + sys.argv[1:]))
    )
