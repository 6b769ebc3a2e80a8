"""`drake-osprey bench` and `python -m benchmarks`: the benchmark against python-control and
SciPy, from the command line (the benchmark itself is :mod:`drake_osprey.bench`)."""

from __future__ import annotations

import argparse
import importlib.util
import math
import os
import sys

from drake_osprey.bench.options import DESCRIPTION, add_arguments

__all__ = ["add", "main", "run"]

#: the packages the benchmark's contenders need, as pip names them (the ``bench`` extra)
REQUIREMENTS = ["control>=0.10", "scipy"]


def add(sub) -> None:
    """Registers ``drake-osprey bench`` (the options of
    :func:`drake_osprey.bench.options.add_arguments`) on the subparsers ``sub``."""
    p = sub.add_parser(
        "bench",
        help="benchmark against python-control and SciPy (needs both installed)",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_arguments(p)
    p.set_defaults(run=lambda args: run(args, " ".join(["drake-osprey"] + sys.argv[1:])))


def run(args, command: str | None = None) -> int:
    """Runs the benchmark from parsed arguments and prints its report (and writes it with
    ``--write``). Exit 2 when python-control or SciPy is missing, 1 when a contender
    disagrees, or with ``--check`` when a target is missed, else 0."""
    missing = [name for name in ("control", "scipy") if importlib.util.find_spec(name) is None]
    if missing:
        from drake_osprey.cli.common import install_hint

        hint = install_hint("bench", REQUIREMENTS)
        print(f"error: the benchmark needs {', '.join(missing)}: {hint}", file=sys.stderr)
        return 2
    if args.repeats < 1:
        raise ValueError(f"--repeats: must be at least 1, got {args.repeats}")
    if args.monte_carlo_runs < 0:
        raise ValueError(f"--monte-carlo-runs: must be >= 0, got {args.monte_carlo_runs}")
    times = [("--final-time", args.final_time)] if args.final_time is not None else []
    for flag, value in times + [("--scaling-times", T) for T in args.scaling_times]:
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{flag}: must be a positive number of seconds, got {value}")
    from drake_osprey.bench.report import format_report, machine_info, results_markdown
    from drake_osprey.bench.runner import check_exit_code, run_benchmark

    report = run_benchmark(
        args.repeats,
        final_time=args.final_time,
        scaling_times=args.scaling_times,
        study=not args.skip_study,
        warmup=not args.no_warmup,
        monte_carlo_runs=args.monte_carlo_runs,
        process=not args.skip_process,
        progress=None
        if getattr(args, "quiet", False)
        else (lambda message: print(message, file=sys.stderr, flush=True)),
    )
    report.command = command or "python -m benchmarks"
    report.machine = machine_info()
    print(format_report(report))
    if args.write:
        directory = os.path.dirname(args.write)
        if directory:
            os.makedirs(directory, exist_ok=True)
        with open(args.write, "w", encoding="utf-8") as handle:
            handle.write(results_markdown(report))
        print(f"wrote {args.write}")
    if not report.all_agree:
        failing = [name for name in report.summaries if not report.agrees(name)]
        print(f"FAIL: RMS disagreement for {', '.join(failing)}", file=sys.stderr)
        return 1
    return check_exit_code(report, getattr(args, "check", False))


def main(argv=None) -> int:
    """``python -m benchmarks``: parses ``argv`` (default ``sys.argv[1:]``) and runs the
    benchmark; returns the exit code (0, 1 on a disagreement or a missed ``--check``
    target, 2 on an invalid argument)."""
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_arguments(parser)
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(argv)
    try:
        return run(args, " ".join(["python -m benchmarks"] + argv))
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
