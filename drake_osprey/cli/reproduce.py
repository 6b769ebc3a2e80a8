"""`drake-osprey reproduce`: the paper's Figures 1-6 and Tables 1-4 with a report."""

from __future__ import annotations

import argparse
import sys

from drake_osprey.cli import command_summary
from drake_osprey.cli.common import add_figure_style_flag, add_parallel_flags

DESCRIPTION = """\
Regenerate the paper's Figures 1-6 and Tables 1-4 (section 5) and write a report that puts
the paper's numbers and ours side by side. Writes into --out:
  paper_run/        Figures 1-6 (--figure-style), trajectory.csv and summary.json of the
                    paper scenario
  tables/           table_*.md and .csv: the paper's value, ours, and their ratio
  runs/             one JSON record per simulation of the study (resumed on a rerun)
  report.md         figures, tables, every assumption, where and why the numbers differ
Tables 1-2 come from Monte Carlo runs around the paper's x(0), Table 3 from the paper's
five (Q, R) pairs, Table 4 from the robust and the robust optimal controller. Progress
goes to stderr: a bar on a terminal, one line per finished run otherwise.

Exit codes: 0 success, 1 a run of the study failed, 2 bad input.
"""


def add(sub) -> None:
    """Adds the reproduce subcommand to the subparsers ``sub``."""

    p = sub.add_parser(
        "reproduce",
        help=command_summary("reproduce"),
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", default="reproduction", help="output folder (default: reproduction)")
    p.add_argument("--params", default=None, help="ReproductionParameters YAML file")
    add_parallel_flags(p)
    p.add_argument("--fresh", action="store_true", help="re-run every run (no resume)")
    add_figure_style_flag(p)
    p.add_argument("--no-progress", action="store_true", help="never show a progress bar")
    p.add_argument(
        "--quiet", action="store_true", help="no progress output (same as --no-progress)"
    )
    p.add_argument(
        "--docs-copy",
        default=None,
        metavar="FILE",
        help="also copy the report to FILE (e.g. docs/reproduction.md), figures beside it",
    )
    p.set_defaults(run=_run_reproduce)


def _run_reproduce(args) -> int:
    from drake_osprey.io.files import check_output_file, check_study_dir
    from drake_osprey.studies.reproduce import (
        ReproductionParameters,
        load_parameters,
        reproduce,
        write_docs_copy,
    )

    params = load_parameters(args.params) if args.params else ReproductionParameters()
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers: must be at least 1, got {args.workers}")
    check_study_dir(args.out)
    if args.docs_copy:
        check_output_file(args.docs_copy, "--docs-copy")
    client = None
    executor = None
    if args.dask:
        try:
            from distributed import Client
        except ImportError:
            from drake_osprey.cli.common import install_hint

            hint = install_hint("dask", ["distributed"])
            message = f"--dask: needs the 'distributed' package ({hint})"
            raise ValueError(message) from None
        client = Client(args.dask)
        executor = client.get_executor()
    try:
        result = reproduce(
            args.out,
            params,
            executor=executor,
            max_workers=args.workers,
            resume=not args.fresh,
            progress=False if args.no_progress or args.quiet else None,
            figure_style=args.figure_style,
        )
    finally:
        if client is not None:
            client.close()
    if args.docs_copy:
        write_docs_copy(args.out, args.docs_copy)
        print(f"wrote {args.docs_copy}")
    for name, ok in result.trends.items():
        if isinstance(ok, bool):
            print(f"{name}: {'yes' if ok else 'NO'}")
    for record in result.study.failed:
        print(f"failed run {record.name}: {record.error.splitlines()[0]}", file=sys.stderr)
    print(f"wrote {result.report}")
    print(f"wall time: {result.wall_time_s:.1f} s")
    return 1 if result.study.failed else 0
