"""`drake-osprey robustness`: the robustness envelope (see drake_osprey.studies.robustness)."""

from __future__ import annotations

import argparse


def add(sub) -> None:
    p = sub.add_parser(
        "robustness",
        help="find where the tracking specification stops holding, per imperfection",
        description=(
            "Sweep each imperfection (sample rate, input delay, noise, saturation, rate\n"
            "limit, actuator lag, parametric uncertainty, gust factor) for each controller\n"
            "and bracket the boundary of the specification by bisection, with a seeded Monte\n"
            "Carlo over x(0) at every point. Writes envelope.csv, envelope.md, report.md,\n"
            "curves.png and runs/ (one record per run; rerunning resumes)."
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument(
        "--quick", action="store_true", help="coarse: 2 controllers, 4 imperfections, 2 draws"
    )
    p.add_argument("--draws", type=int, default=None, help="Monte Carlo draws per point")
    p.add_argument("--iterations", type=int, default=None, help="bisection levels")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    p.add_argument("--no-figures", action="store_true", help="skip curves.png")
    p.set_defaults(run=_run)


def _run(args) -> int:
    import dataclasses

    from drake_osprey.io.files import check_study_dir
    from drake_osprey.studies.robustness import FULL, QUICK, run_robustness

    check_study_dir(args.out)

    params = QUICK if args.quick else FULL
    changes = {
        k: v for k, v in (("draws", args.draws), ("iterations", args.iterations)) if v is not None
    }
    params = dataclasses.replace(params, **changes)
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"workers: must be a positive integer, got {args.workers}")
    result = run_robustness(
        args.out, params, max_workers=args.workers, figures=not args.no_figures
    )
    with open(f"{args.out}/envelope.md", encoding="utf-8") as f:
        print(f.read(), end="")
    failed = sum(not r.ok for r in result["records"])
    print(f"{len(result['records'])} runs ({failed} failed runs recorded); wrote {args.out}/")
    return 0
