"""`drake-osprey aircraft-compare`: the linearized vs the nonlinear 6-DOF Aerosonde."""

from __future__ import annotations

import argparse
import math

from drake_osprey.cli import command_summary

DESCRIPTION = """\
Fly one reference command (the shipped 6-DOF scenario's, or --scenario FILE with
plant.kind fixed_wing_6dof) on (a) the linearized Aerosonde, (b) the nonlinear 6-DOF
Aerosonde in still air, (c) with the 1-cos gust of eq. (51) along the flight path, (d) with
moderate Dryden turbulence, (e) as (b) with ideal actuators, for the robust optimal
controller and the LQR baseline designed on the linearization; then each Dryden level
(light, moderate, severe), and by bisection the minimum sample rate, the maximum input
delay (a true delay: whole samples with the controller sampled at 200 Hz, and a transport
delay with the continuous one) and the maximum turbulence intensity
(plant.turbulence_intensity, a factor on the moderate Dryden sigmas) for which the tail
specification holds (drake_osprey.studies.aircraft.envelope). Writes into --out:
  comparison.md    the tables of docs/aircraft/comparison.md
  comparison.csv   one row per run
  outputs.png      the robust optimal controller's outputs per case

Example (about 15 minutes on one core):
  drake-osprey aircraft-compare --out docs/aircraft/comparison
"""


def add(sub) -> None:
    """Registers ``drake-osprey aircraft-compare`` (``--out``, ``--scenario``,
    ``--final-time`` in s) on the subparsers ``sub``."""
    p = sub.add_parser(
        "aircraft-compare",
        help=command_summary("aircraft-compare"),
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--out",
        default="aircraft_comparison",
        help="output folder, published whole when done; an existing one is replaced only if "
        "it holds a previous comparison's files",
    )
    p.add_argument(
        "--scenario",
        default=None,
        metavar="FILE",
        help="a 6-DOF scenario (default: the shipped aerosonde_6dof.yaml)",
    )
    p.add_argument(
        "--final-time", type=float, default=None, help="final time, s (default: the scenario's)"
    )
    p.add_argument(
        "--no-envelope",
        action="store_true",
        help="skip the minimum sample rate, maximum input delay and maximum turbulence "
        "intensity rows (bisection)",
    )
    p.set_defaults(run=_run)


def _run(args) -> int:
    from drake_osprey.cli.common import shipped_scenario
    from drake_osprey.loop.sixdof import SHIPPED_SCENARIO
    from drake_osprey.scenario import load_scenario
    from drake_osprey.studies.aircraft.comparison import check_comparison_dir, write_comparison

    base = shipped_scenario(args.scenario) or SHIPPED_SCENARIO
    if not load_scenario(base).plant.is_6dof:
        raise ValueError(f"--scenario: must have plant.kind fixed_wing_6dof, got {base}")
    if args.final_time is not None and not (
        math.isfinite(args.final_time) and args.final_time > 0
    ):
        raise ValueError(
            f"--final-time: must be a positive number of seconds, got {args.final_time}"
        )
    check_comparison_dir(args.out)  # before anything runs
    text = write_comparison(args.out, base, args.final_time, envelope=not args.no_envelope)
    print(text)
    print(f"wrote {args.out}/")
    return 0
