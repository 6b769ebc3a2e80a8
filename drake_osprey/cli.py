"""drake-osprey: simulate the robust optimal controller of the Osprey UAV paper.

Subcommands:
  simulate   run a scenario (default: the paper's), write Figures 1-6, trajectory.csv,
             summary.json; --scenario FILE and repeatable --set dotted.path=VALUE
  scenario   print the effective scenario (same --scenario/--set) as YAML
  diagram    write the closed loop's Graphviz source (and SVG when `dot` is installed)
  bench      benchmark against python-control and SciPy (needs the `bench` extra)
  reproduce  regenerate the paper's Figures 1-6 and Tables 1-4 with a report

Exit codes: 0 success, 1 a run failed (diverged, integrator failure), 2 bad input.
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["main"]


def _add_simulate(sub) -> None:
    from drake_osprey.loop import simulate as simulation
    from drake_osprey.loop.backends import BACKENDS, DEFAULT_BACKEND

    p = sub.add_parser(
        "simulate",
        help="run the paper scenario and write figures, CSV and summary",
        description=simulation.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", default="out", help="output folder (default: out)")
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
    _add_scenario_flags(p)
    _add_html_flag(p)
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


def _add_html_flag(p) -> None:
    p.add_argument(
        "--html",
        default=None,
        metavar="FILE",
        help="also write a self-contained 3D replay page (Meshcat recording) to FILE",
    )


def _write_html(args, result) -> None:
    if getattr(args, "html", None) and result is not None:
        from drake_osprey.io.replay import write_replay_html

        print(f"wrote {write_replay_html(result, args.html)}")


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

    from drake_osprey.io.files import atomic_write

    text = _scenario_from_args(args).to_yaml()
    if args.out:
        atomic_write(Path(args.out), lambda f: f.write(text.encode()))
    else:
        sys.stdout.write(text)
    return 0


def _run_simulate(args) -> int:
    from drake_osprey.io.files import format_summary, write_run
    from drake_osprey.loop.simulate import SimulationError, simulate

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
    _write_html(args, result)
    return code


def _add_diagram(sub) -> None:
    from drake_osprey.io import graphviz as diagrams

    p = sub.add_parser(
        "diagram",
        help="write the closed loop's Graphviz source and SVG",
        description=diagrams.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", default="diagrams", help="output folder (default: diagrams)")
    p.set_defaults(run=lambda args: diagrams.main(args.out))


def _add_bench(sub) -> None:
    from drake_osprey import bench

    p = sub.add_parser(
        "bench",
        help="benchmark against python-control and SciPy (pip install -e '.[bench]')",
        description=bench.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    bench.runner.add_arguments(p)
    p.set_defaults(
        run=lambda args: bench.runner.run(args, " ".join(["drake-osprey"] + sys.argv[1:]))
    )


def _add_reproduce(sub) -> None:
    from drake_osprey.studies import reproduce

    p = sub.add_parser(
        "reproduce",
        help="regenerate the paper's Figures 1-6 and Tables 1-4 and write report.md",
        description=reproduce.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", default="reproduction", help="output folder (default: reproduction)")
    p.add_argument("--params", default=None, help="ReproductionParameters YAML file")
    p.add_argument(
        "--workers", type=int, default=None, help="worker processes (default: all cores)"
    )
    p.add_argument(
        "--dask",
        default=None,
        metavar="ADDRESS",
        help="run the study on a Dask scheduler at ADDRESS (needs the 'dask' extra)",
    )
    p.add_argument("--fresh", action="store_true", help="re-run every run (no resume)")
    p.add_argument("--no-progress", action="store_true", help="never show a progress bar")
    p.add_argument(
        "--docs-copy",
        default=None,
        metavar="FILE",
        help="also copy the report to FILE (e.g. docs/reproduction.md), figures beside it",
    )
    p.set_defaults(run=_run_reproduce)


def _run_reproduce(args) -> int:
    from drake_osprey.studies.reproduce import (
        ReproductionParameters,
        load_parameters,
        reproduce,
        write_docs_copy,
    )

    params = load_parameters(args.params) if args.params else ReproductionParameters()
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers: must be at least 1, got {args.workers}")
    client = None
    executor = None
    if args.dask:
        try:
            from distributed import Client
        except ImportError:
            message = "--dask: needs the 'distributed' package (pip install '.[dask]')"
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
            progress=False if args.no_progress else None,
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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="drake-osprey",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True)
    _add_simulate(sub)
    _add_diagram(sub)
    _add_bench(sub)
    _add_reproduce(sub)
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
