"""`drake-osprey simulate`: run a scenario and write figures, CSV and summary."""

from __future__ import annotations

import argparse
import sys

from drake_osprey.cli.common import (
    add_html_flag,
    add_scenario_flags,
    add_timeout_flag,
    check_outputs,
    scenario_from_args,
    write_html,
)


def add(sub) -> None:
    from drake_osprey.loop import simulate as simulation
    from drake_osprey.loop.backends import BACKENDS, DEFAULT_BACKEND

    p = sub.add_parser(
        "simulate",
        help="run the paper scenario and write figures, CSV and summary",
        description=simulation.__doc__,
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
        "--sign",
        choices=("boundary_layer", "exact"),
        default=None,
        help="Sgn of eq. (24): boundary layer tanh(e/eps) (default) or exact",
    )
    p.add_argument(
        "--controller",
        choices=("robust_optimal", "robust", "analytic"),
        default=None,
        help="controller driving the plant (default robust_optimal)",
    )
    p.add_argument("--final-time", type=float, default=None, help="final time, s (default 20)")
    p.add_argument(
        "--accuracy",
        type=float,
        default=None,
        help="integrator accuracy (default: the scenario's, 1e-5)",
    )
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    add_scenario_flags(p)
    add_html_flag(p)
    add_timeout_flag(p)
    p.set_defaults(run=_run_simulate)


def _run_simulate(args) -> int:
    from drake_osprey.io.files import format_summary, write_run
    from drake_osprey.loop.limits import INTERRUPTED
    from drake_osprey.loop.simulate import SimulationError, simulate

    scenario = scenario_from_args(args)
    check_outputs(args, args.out)
    try:
        result = simulate(scenario, backend=args.backend)
        code = 0
    except SimulationError as err:
        print(f"error: {' '.join(str(err).split())}", file=sys.stderr)
        result, code = err.result, 130 if err.signal == INTERRUPTED else 1
    summary = write_run(result, args.out, figures=not args.no_figures)
    print(format_summary(summary))
    print(f"wrote {args.out}/")
    if code != 130:
        write_html(args, result)
    return code
