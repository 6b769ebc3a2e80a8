"""drake-osprey: simulate the robust optimal controller of the Osprey UAV paper.

Subcommands:
  simulate   run a scenario (default: the paper's), write Figures 1-6, trajectory.csv,
             summary.json; --scenario FILE and repeatable --set dotted.path=VALUE
  scenario   print the effective scenario (same --scenario/--set) as YAML
  diagram    write the closed loop's Graphviz source (and SVG when `dot` is installed)

Exit codes: 0 success, 1 a run failed (diverged, integrator failure), 2 bad input.
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["main"]


def _add_simulate(sub) -> None:
    from drake_osprey import simulation

    p = sub.add_parser(
        "simulate",
        help="run the paper scenario and write figures, CSV and summary",
        description=simulation.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", default="out", help="output folder (default: out)")
    p.add_argument(
        "--backend",
        choices=("cpp", "python"),
        default="cpp",
        help="cpp: block equations evaluated in Drake's C++ (default); "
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
    _add_scenario_flags(p)
    p.set_defaults(run=_run_simulate)


def _add_scenario_flags(p) -> None:
    """--scenario FILE and repeatable --set dotted.path=VALUE (simulate, scenario)."""
    p.add_argument(
        "--scenario",
        default=None,
        metavar="FILE",
        help="scenario YAML file (default: the paper scenario shipped with the package)",
    )
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="PATH=VALUE",
        help="override one field, VALUE parsed as YAML (repeatable, applied in order), "
        "e.g. --set controller.sign=exact --set final_time=30 --set controller.beta[0][0]=70",
    )


def _scenario_from_args(args):
    """The effective scenario: --scenario file (or the paper's), then each --set in order,
    then the shortcut flags (--sign, --controller, --final-time, --accuracy); validated."""
    from drake_osprey.scenario import load_scenario

    overrides = list(getattr(args, "overrides", None) or [])
    for flag, path in (
        ("sign", "controller.sign"),
        ("controller", "controller.kind"),
        ("final_time", "final_time"),
        ("accuracy", "simulator.accuracy"),
    ):
        value = getattr(args, flag, None)
        if value is not None:
            overrides.append((path, value))
    return load_scenario(getattr(args, "scenario", None), overrides=overrides)


def _add_scenario(sub) -> None:
    p = sub.add_parser(
        "scenario",
        help="print the effective scenario (after --scenario and --set) as YAML",
        description="Print the full effective scenario as YAML: save it, edit it, and pass "
        "it back with --scenario to repeat a run exactly.",
    )
    _add_scenario_flags(p)
    p.add_argument("--out", default=None, metavar="FILE", help="write to FILE, not stdout")
    p.set_defaults(run=_run_scenario)


def _run_scenario(args) -> int:
    from pathlib import Path

    from drake_osprey.outputs import atomic_write

    text = _scenario_from_args(args).to_yaml()
    if args.out:
        atomic_write(Path(args.out), lambda f: f.write(text.encode()))
    else:
        sys.stdout.write(text)
    return 0


def _run_simulate(args) -> int:
    from drake_osprey.outputs import format_summary, write_run
    from drake_osprey.simulation import SimulationError, simulate

    scenario = _scenario_from_args(args)
    try:
        result = simulate(scenario, backend=args.backend)
        code = 0
    except SimulationError as err:
        print(f"error: {' '.join(str(err).split())}", file=sys.stderr)
        result, code = err.result, 1
    summary = write_run(result, args.out, figures=not args.no_figures)
    print(format_summary(summary))
    print(f"wrote {args.out}/")
    return code


def _add_diagram(sub) -> None:
    from drake_osprey import diagrams

    p = sub.add_parser(
        "diagram",
        help="write the closed loop's Graphviz source and SVG",
        description=diagrams.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", default="diagrams", help="output folder (default: diagrams)")
    p.set_defaults(run=lambda args: diagrams.main(args.out))


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="drake-osprey",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True)
    _add_simulate(sub)
    _add_diagram(sub)
    _add_scenario(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except ValueError as err:
        print(f"error: {' '.join(str(err).split())}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
