"""`drake-osprey robustness`: the robustness envelope (see drake_osprey.studies.robustness)."""

from __future__ import annotations

import argparse

from drake_osprey.cli import command_summary
from drake_osprey.cli.common import add_parallel_flags
from drake_osprey.cli.study_timeout import (
    StudyTimeout,
    add_study_timeout_flag,
    check_timeout,
    study_deadline,
    timed_out,
)


def add(sub) -> None:
    """Adds the ``robustness`` subcommand to the argparse subparsers ``sub``."""
    p = sub.add_parser(
        "robustness",
        help=command_summary("robustness"),
        description=(
            "Sweep each imperfection (sample rate, input delay, noise, saturation, rate\n"
            "limit, actuator lag, parametric uncertainty, gust factor) for each controller\n"
            "and bracket the boundary of the specification by bisection, with a seeded Monte\n"
            "Carlo over x(0) at every point, and two 2-D maps (sample rate x input delay,\n"
            "noise x saturation). Writes envelope.csv, envelope.md, report.md, maps.csv,\n"
            "curves_*.png, map_*.png and runs/ (one record per run; rerunning resumes)."
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument(
        "--quick",
        action="store_true",
        help="coarse: 2 controllers, 3 imperfections, 2 draws, one 2 x 2 map",
    )
    p.add_argument("--draws", type=int, default=None, help="Monte Carlo draws per point")
    p.add_argument("--iterations", type=int, default=None, help="bisection levels")
    add_parallel_flags(p)
    p.add_argument(
        "--controllers",
        default=None,
        help="comma-separated subset of the controllers with a discrete-time version (the "
        f"sweep includes the sample rate): {','.join(_swept_controllers())}",
    )
    p.add_argument("--imperfections", default=None, help="comma-separated subset to sweep")
    p.add_argument("--maps", default=None, help="comma-separated 2-D maps to draw ('' for none)")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument(
        "--scenario",
        default=None,
        metavar="FILE",
        help="the scenario swept (default: the paper's); aerosonde_6dof: the nonlinear 6-DOF "
        "Aerosonde (sweeps sample_rate, input_delay, noise, gust_factor)",
    )
    add_study_timeout_flag(p)
    p.set_defaults(run=_run)


def _swept_controllers() -> tuple[str, ...]:
    """The ``controller.kind`` values that have a discrete-time version (registry order)."""
    from drake_osprey.scenario.controllers import discrete_time_kinds

    return discrete_time_kinds()


def _run(args) -> int:
    import dataclasses

    from drake_osprey.io.files import check_study_dir
    from drake_osprey.studies.robustness import FULL, QUICK, run_robustness

    check_study_dir(args.out)

    params = QUICK if args.quick else FULL
    changes = {
        k: v for k, v in (("draws", args.draws), ("iterations", args.iterations)) if v is not None
    }
    for name in ("controllers", "imperfections", "maps"):
        value = getattr(args, name)
        if value is not None:
            changes[name] = tuple(v.strip() for v in value.split(",") if v.strip())
    if args.scenario is not None:
        from drake_osprey.cli.common import shipped_scenario

        changes["scenario"] = shipped_scenario(args.scenario)
    if args.draws is not None and "map_draws" not in changes:
        changes["map_draws"] = min(params.map_draws, max(args.draws, 1))
    params = dataclasses.replace(params, **changes)
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers: must be a positive integer, got {args.workers}")
    from drake_osprey.studies.robustness.study import check_parameters

    flags = ("draws", "iterations", "controllers", "imperfections", "maps")
    given = {name: f"--{name}" for name in flags if getattr(args, name) is not None}
    check_parameters(params, given)  # before connecting to anything
    check_timeout(args.study_timeout)
    from drake_osprey.io.study_folder import open_study

    folder = open_study(args.out, "robustness")  # refused before anything runs
    client = None
    executor = None
    try:
        with study_deadline(args.study_timeout):
            if args.dask is not None:
                from drake_osprey.cli.dask_client import dask_executor

                executor, client = dask_executor(args.dask)
            result = run_robustness(
                args.out,
                params,
                executor=executor,
                max_workers=args.workers,
                figures=not args.no_figures,
            )
    except StudyTimeout:
        return timed_out(args.study_timeout, args.out)
    finally:
        if client is not None:
            client.close()
    folder.publish()
    with open(f"{args.out}/envelope.md", encoding="utf-8") as f:
        print(f.read(), end="")
    failed = sum(not r.ok for r in result["records"])
    print(f"{len(result['records'])} runs ({failed} failed runs recorded); wrote {args.out}/")
    return 0
