"""`drake-osprey simulate`: run a scenario and write figures, CSV and summary."""

from __future__ import annotations

import argparse
import math
import sys

from drake_osprey.cli import command_summary
from drake_osprey.cli.common import (
    add_figure_style_flag,
    add_html_flag,
    add_scenario_flags,
    add_timeout_flag,
    check_outputs,
    scenario_from_args,
    write_html,
)

DESCRIPTION = """\
Run one closed-loop simulation (default: the paper scenario) with Drake's error-controlled
integrator and write into --out:
  figure_1_velocity.png ... figure_6_control_input.png   Figures 1-6 of the paper
  trajectory.csv   one row per integrator step (or per --sample-period), columns t, the
                   outputs, *_ref, e_*, u_*, w_hat_*, w_*, u_star_*
  summary.json     RMS and steady-state errors, J, integrator statistics, the scenario
and print the summary as a table.

Controllers (--controller NAME; default: the scenario's, robust_optimal in the paper's):
{controllers}

Exit codes: 0 success, 1 the run failed (diverged or the integrator failed; files up to
that time are still written), 2 bad input (one line: error: <parameter>: <what is wrong>).
"""


def add(sub) -> None:
    """Registers ``drake-osprey simulate`` (``--out``, ``--backend``, ``--engine``,
    ``--final-time`` in s, ``--sample-period`` in s, the scenario flags, ...) on the
    subparsers ``sub``."""
    from drake_osprey.loop.backends import BACKENDS, DEFAULT_BACKEND
    from drake_osprey.scenario import SIGN_MODES
    from drake_osprey.scenario.controllers import CONTROLLER_KINDS, kinds_help
    from drake_osprey.simulation import ENGINES

    p = sub.add_parser(
        "simulate",
        help=command_summary("simulate"),
        description=DESCRIPTION.format(controllers=kinds_help()),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--out",
        default="out",
        help="output folder (default: out), published whole when the run ends; an existing "
        "one is replaced only if it holds a previous run's files",
    )
    p.add_argument(
        "--backend",
        choices=BACKENDS,
        default=DEFAULT_BACKEND,
        help="fused: the closed loop's symbolic form as one C++ system (default); "
        "python: the Python LeafSystems",
    )
    p.add_argument(
        "--engine",
        choices=ENGINES,
        default="drake",
        help="drake: Drake's Simulator (default); compiled: the same loop compiled with "
        "numba (drake_osprey.engine), falls back to Drake with a note when unsupported",
    )
    p.add_argument(
        "--sign",
        choices=SIGN_MODES,
        default=None,
        help="Sgn of eq. (24): boundary layer tanh(e/eps) (default) or exact",
    )
    p.add_argument(
        "--controller",
        choices=tuple(CONTROLLER_KINDS),
        default=None,
        help="controller driving the plant (see Controllers above; default: the scenario's)",
    )
    p.add_argument("--final-time", type=float, default=None, help="final time, s (default 20)")
    p.add_argument(
        "--accuracy",
        type=float,
        default=None,
        help="integrator accuracy (default: the scenario's, 1e-5)",
    )
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    add_figure_style_flag(p)
    p.add_argument(
        "--sample-period",
        type=float,
        default=None,
        metavar="SECONDS",
        help="write trajectory.csv on a uniform grid of this period, linearly interpolated "
        "between integrator steps (default: one row per integrator step)",
    )
    add_scenario_flags(p)
    add_html_flag(p)
    add_timeout_flag(p)
    p.set_defaults(run=_run_simulate)


def _run_simulate(args) -> int:
    from drake_osprey.io.files import format_summary, write_run
    from drake_osprey.loop.limits import INTERRUPTED
    from drake_osprey.simulation import SimulationError, simulate

    if args.sample_period is not None and not (
        math.isfinite(args.sample_period) and args.sample_period > 0
    ):
        raise ValueError(
            f"--sample-period: must be a positive number of seconds, got {args.sample_period}"
        )
    scenario = scenario_from_args(args)
    if args.sample_period is not None:
        from drake_osprey.result_access import check_resample_size, signal_groups

        # the CSV's columns: a lower bound of the resampled result's width
        width = 1 + len(signal_groups()) * scenario.model.m
        try:
            check_resample_size(scenario.final_time, args.sample_period, width)
        except ValueError as error:
            raise ValueError(f"--{str(error).replace('_', '-', 1)}") from None
    check_outputs(args, args.out)
    try:
        result = simulate(scenario, backend=args.backend, engine=args.engine)
        code = 0
    except SimulationError as err:
        print(f"error: {' '.join(str(err).split())}", file=sys.stderr)
        result, code = err.result, 130 if err.signal == INTERRUPTED else 1
    summary = write_run(
        result,
        args.out,
        figures=not args.no_figures,
        sample_period=args.sample_period,
        figure_style=args.figure_style,
    )
    print(format_summary(summary))
    print(f"wrote {args.out}/")
    if code != 130:
        write_html(args, result)
    return code
