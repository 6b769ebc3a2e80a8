"""`drake-osprey tune`: search diagonal gains for a target with CMA-ES (offline)."""

from __future__ import annotations

import argparse
import shlex
import sys

from drake_osprey.cli import command_summary
from drake_osprey.cli.common import add_parallel_flags, add_scenario_flags
from drake_osprey.cli.study_timeout import (
    StudyTimeout,
    add_study_timeout_flag,
    check_timeout,
    study_deadline,
    timed_out,
)

DESCRIPTION = """\
Search the diagonal gains K, beta, Lambda and the boundary-layer width of eq. (23)-(24)
with CMA-ES (the cma package), minimising an objective over seeded Monte Carlo draws of
x(0) subject to constraints, then re-check the best gains on held-out draws on the Drake
path (the fused loop, as the search's Drake runs; --validation-backend python: the Python
LeafSystems, an implementation independent of it). Writes into --out: tuned_gains.yaml
(a controller: fragment), tuned_scenario.yaml (use with --scenario), tuning.md,
objective_history.png, tuning.json, and every run under evaluations/ and validation/ (a
re-run on the same folder reuses them).

Tuning fields (README, "Offline tuning"), from --tuning FILE and --set tuning.FIELD=VALUE:
  K_bounds, beta_bounds, Lambda_bounds, width_bounds   search box [lower, upper] (log scale)
  per_channel        one value per channel (true) or one per gain (false, default)
  objective          ise (default), J_u, settling_time (settling_band)
  max_rms, max_steady_state, max_abs_u, max_abs_du_dt  constraints on every draw (null: none)
                     du/dt: exact (eq. 23-24 differentiated) for the continuous controller,
                     f_s x the largest sample-to-sample jump of u with controller.sample_rate
  spread, search_draws, validation_draws, seed         the Monte Carlo draws of x(0)
  max_evaluations, population, sigma0                  the CMA-ES budget
  final_time         horizon of each run (null: the scenario's)

Examples (a peak |du/dt| limit that eq. (54)'s gains violate; a 200 Hz flight computer,
where eq. (54)'s gains diverge):
  drake-osprey tune --out tuned --set tuning.max_abs_du_dt=300 --set tuning.final_time=5
  drake-osprey tune --out tuned200 --set controller.sample_rate=200 \\
    --set tuning.max_steady_state=0.005 --set tuning.max_rms=0.2
"""

#: --quick: a tiny budget for tests and smoke runs (applied before --set)
QUICK = {
    "final_time": 2.0,
    "search_draws": 2,
    "validation_draws": 2,
    "max_evaluations": 8,
    "population": 4,
}


def add(sub) -> None:
    """Adds the ``tune`` subcommand to the ``sub`` parsers (argparse subparsers)."""
    from drake_osprey.loop.backends import BACKENDS

    p = sub.add_parser(
        "tune",
        help=command_summary("tune"),
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", default="tuning", help="output folder (default: tuning)")
    p.add_argument(
        "--tuning", default=None, metavar="FILE", help="YAML file of tuning fields (optional)"
    )
    p.add_argument("--quick", action="store_true", help="tiny budget (tests, smoke runs)")
    add_study_timeout_flag(p)
    p.add_argument(
        "--backend", choices=BACKENDS, default="fused", help="backend of the search runs"
    )
    p.add_argument(
        "--validation-backend",
        choices=BACKENDS,
        default="fused",
        help="backend of the held-out Drake runs (default fused: the loop as one C++ "
        "system; python: the Python LeafSystems, slower, independent of the search's form)",
    )
    add_parallel_flags(p, dask=False)
    add_scenario_flags(p)
    p.set_defaults(run=_run)


def tuning_from_args(args):
    """TuningParameters from --quick, --tuning FILE and the --set tuning.* overrides."""
    from drake_osprey.scenario.overrides import apply_overrides, parse_override
    from drake_osprey.scenario.tuning import TuningParameters
    from drake_osprey.scenario.yaml_io import from_data
    from drake_osprey.scenario.yaml_strict import parse_yaml

    data = dict(QUICK) if args.quick else {}
    if args.tuning is not None:
        loaded = parse_yaml(filename=args.tuning, what="tuning file")
        if loaded is not None and not isinstance(loaded, dict):
            raise ValueError(f"{args.tuning}: must be a mapping of tuning fields")
        data.update(loaded or {})
    overrides = []
    for text in args.tuning_overrides:
        path, value = parse_override(text)
        overrides.append((path[len("tuning.") :], value))
    data = apply_overrides(data, overrides)
    return from_data(TuningParameters, data, "tuning")


def _split_overrides(args) -> None:
    args.tuning_overrides = [o for o in args.overrides if o.startswith("tuning.")]
    args.overrides = [o for o in args.overrides if not o.startswith("tuning.")]


def _run(args) -> int:
    from drake_osprey.cli.common import scenario_from_args
    from drake_osprey.io.files import check_study_dir

    check_study_dir(args.out)
    _split_overrides(args)
    params = tuning_from_args(args)
    scenario = scenario_from_args(args)
    from drake_osprey.studies.tuning.gain_search import check_implementation

    check_implementation(scenario, params)
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers: must be a positive integer, got {args.workers}")
    try:
        import cma  # noqa: F401
    except ImportError:
        raise ValueError(
            "tune: needs the cma package (pip install 'drake-osprey[tune]')"
        ) from None
    from drake_osprey.io.study_folder import open_study
    from drake_osprey.studies.tuning.gain_search import tune
    from drake_osprey.studies.tuning.report import write_tune

    check_timeout(args.study_timeout)
    folder = open_study(args.out, "tune")  # refused before anything runs
    try:
        with study_deadline(args.study_timeout):
            result = tune(
                scenario,
                params,
                args.out,
                backend=args.backend,
                validation_backend=args.validation_backend,
                max_workers=args.workers,
            )
    except StudyTimeout:
        return timed_out(args.study_timeout, args.out)
    command = "drake-osprey " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    report = write_tune(result, args.out, command)
    folder.publish()
    v = result.validation_tuned
    print(
        f"best objective (search draws) {result.best_score.objective}, feasible "
        f"{result.found_feasible}; held-out: tuned {v.objective}, eq. (54) "
        f"{result.validation_base.objective}"
    )
    print(f"wrote {report}")
    return 0 if result.found_feasible else 1
