"""`drake-osprey margins`: stability margins of the linearized loop (drake_osprey.analysis)."""

from __future__ import annotations

import argparse

from drake_osprey.cli import command_summary
from drake_osprey.cli.common import add_scenario_flags

DESCRIPTION = """\
Linearize the closed loop broken at the plant input and at the plant output at several
operating points (by default just before each switch of the reference command, and at the
end of the run), for the robust optimal, robust and LQR controllers, and compute every
channel's loop-at-a-time gain, phase and delay margins, its disk margin, and the
multi-loop disk margin (skew 0). Writes margins.md, margins.csv and Bode and Nyquist
figures (bode_<controller>_<break>.png, nyquist_<controller>_<break>.png, at the last
operating point) into --out. Needs python-control and SciPy (pip install
"drake-osprey[margins]").

example:
  drake-osprey margins --out margins --times 20 --controllers robust_optimal
"""


def add(sub) -> None:
    """Adds the ``margins`` subcommand to the argparse subparsers ``sub``."""
    p = sub.add_parser(
        "margins",
        help=command_summary("margins"),
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", required=True, help="output folder")
    add_scenario_flags(p)
    p.add_argument(
        "--controllers",
        default=None,
        help="comma-separated controller kinds (default: robust_optimal,robust,lqr)",
    )
    p.add_argument(
        "--times",
        default=None,
        help="comma-separated operating times in s, or 'end' (default: 0.01 s before each "
        "switch of the reference command, and the end of the run)",
    )
    p.add_argument(
        "--backend",
        choices=("fused", "python"),
        default="fused",
        help="the backend that runs the trajectory to the operating points (default: fused)",
    )
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.set_defaults(run=_run)


def _times(text, scenario):
    from drake_osprey.analysis.operating_point import resolve_time

    if text is None:
        return None
    items = [v.strip() for v in text.split(",") if v.strip()]
    if not items:
        raise ValueError("--times: give at least one time in s or 'end'")
    times = []
    for item in items:
        try:
            value = item if item == "end" else float(item)
        except ValueError:
            raise ValueError(f"--times: {item!r} is not a time in s or 'end'") from None
        try:
            times.append(resolve_time(scenario, value))
        except ValueError as err:
            raise ValueError(f"--times: {str(err).removeprefix('at: ')}") from None
    return tuple(times)


def _run(args) -> int:
    import sys

    from drake_osprey.analysis.control_bridge import require_control
    from drake_osprey.analysis.linearization import check_linearizable
    from drake_osprey.analysis.report import check_margins_dir, write_margins
    from drake_osprey.analysis.study import DEFAULT_KINDS, margins_study, with_kind
    from drake_osprey.cli.common import scenario_from_args

    check_margins_dir(args.out)
    try:
        require_control()
    except ImportError as err:
        raise ValueError(f"margins: {err}") from None
    scenario = scenario_from_args(args)
    kinds = DEFAULT_KINDS
    if args.controllers is not None:
        kinds = tuple(v.strip() for v in args.controllers.split(",") if v.strip())
        if not kinds:
            raise ValueError("--controllers: give at least one controller kind")
    from drake_osprey.scenario.controllers import CONTROLLER_KINDS

    known = [k for k, v in CONTROLLER_KINDS.items() if not v.adapts_gains]
    for kind in kinds:
        if kind not in known:
            raise ValueError(
                f"--controllers: unknown or gain-adapting controller {kind!r}; known: "
                f"{', '.join(known)}"
            )
        try:
            check_linearizable(with_kind(scenario, kind))
        except ValueError as err:
            raise ValueError(f"--controllers {kind}: {err}") from None
    times = _times(args.times, scenario)

    def progress(done, total):
        print(f"\rlinearized {done}/{total}", end="", file=sys.stderr, flush=True)

    study = margins_study(
        scenario, kinds=kinds, times=times, backend=args.backend, progress=progress
    )
    print(file=sys.stderr)
    names = write_margins(study, args.out, figures=not args.no_figures)
    with open(f"{args.out}/margins.md", encoding="utf-8") as f:
        print(f.read(), end="")
    print(f"wrote {len(names)} files to {args.out}/")
    return 0
