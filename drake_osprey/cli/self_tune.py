"""`drake-osprey self-tune`: the paper's workflow, adapt the gains online, freeze, re-run."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from drake_osprey.cli import command_summary
from drake_osprey.cli.common import add_scenario_flags
from drake_osprey.cli.study_timeout import (
    StudyTimeout,
    add_study_timeout_flag,
    check_timeout,
    study_deadline,
    timed_out,
)

DESCRIPTION = """\
The paper's workflow (section 5): run the scenario with self-tuning gains
(controller.self_tuning, defaults unless set) starting from K = initial-K I and
beta = initial-beta I, repeat the run from the gains reached until they converge
(max_i |g_dot_i| / g_i < convergence_tolerance over the last convergence_window s),
freeze them, re-run the scenario with the frozen gains, and compare with the scenario's
own gains (eq. 54). Writes into --out: self_tuning.md, gains.png (K(t), beta(t)),
tuned_gains.yaml (a controller: fragment), tuned_scenario.yaml (use with --scenario),
self_tuning.json. Each finished episode is kept in self_tuning_partial.json until the
study ends, so that rerunning a stopped study (Ctrl-C, --timeout) continues from its last
finished episode. Exit code 1 when the gains did not converge.

Example: drake-osprey self-tune --out st --set controller.self_tuning.gamma_K=5000
"""


def add(sub) -> None:
    """Adds the ``self-tune`` subcommand to the ``sub`` parsers (argparse subparsers)."""
    from drake_osprey.loop.backends import BACKENDS, DEFAULT_BACKEND

    p = sub.add_parser(
        "self-tune",
        help=command_summary("self-tune"),
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", default="self_tuning", help="output folder (default: self_tuning)")
    p.add_argument("--initial-K", type=float, default=50.0, help="starting K_ii (default 50)")
    p.add_argument(
        "--initial-beta", type=float, default=10.0, help="starting beta_ii (default 10)"
    )
    p.add_argument(
        "--max-episodes", type=int, default=4, help="runs until convergence (default 4)"
    )
    p.add_argument("--backend", choices=BACKENDS, default=DEFAULT_BACKEND)
    add_study_timeout_flag(p)
    add_scenario_flags(p)
    p.set_defaults(run=_run)


def _run(args) -> int:
    from drake_osprey.cli.common import scenario_from_args
    from drake_osprey.io.files import check_study_dir
    from drake_osprey.scenario.tuning import SelfTuningParameters

    check_study_dir(args.out)

    scenario = scenario_from_args(args)
    for flag in ("initial_K", "initial_beta"):
        value = getattr(args, flag)
        if not value > 0:
            raise ValueError(f"--{flag.replace('_', '-')}: must be positive, got {value}")
    from drake_osprey.studies.tuning.self_tune import check_self_tune

    check_self_tune(scenario, args.max_episodes, "--max-episodes")
    params = scenario.controller.self_tuning or SelfTuningParameters()
    for flag, name in (("initial_K", "K_bounds"), ("initial_beta", "beta_bounds")):
        lower, upper = getattr(params, name)
        if not lower <= getattr(args, flag) <= upper:
            raise ValueError(
                f"--{flag.replace('_', '-')}: must lie in controller.self_tuning.{name} "
                f"[{lower:g}, {upper:g}], "
                f"got {getattr(args, flag):g}"
            )
    from drake_osprey.io.study_folder import open_study
    from drake_osprey.loop.limits import INTERRUPTED
    from drake_osprey.result import SimulationError
    from drake_osprey.studies.tuning.self_tune import (
        SelfTuneInterrupted,
        self_tune,
        write_self_tune,
    )
    from drake_osprey.studies.tuning.self_tune_record import PARTIAL, discard_episodes

    check_timeout(args.study_timeout)
    folder = open_study(args.out, "self-tune")  # refused before anything runs
    try:
        with study_deadline(args.study_timeout):
            result = self_tune(
                scenario,
                initial_K=args.initial_K,
                initial_beta=args.initial_beta,
                max_episodes=args.max_episodes,
                backend=args.backend,
                out_dir=args.out,  # each finished episode saved; a rerun continues
            )
    except SelfTuneInterrupted as stopped:
        kept = ""
        if stopped.episodes:
            folder.publish()
            kept = (
                f"; its {len(stopped.episodes)} finished episode(s) are in "
                f"{Path(args.out) / PARTIAL} (rerun the same command to resume)"
            )
        if isinstance(stopped.cause, StudyTimeout):
            what = f"--timeout of {args.study_timeout:g} s reached: the study stopped"
        else:
            what = "interrupted"
        print(f"error: {what}{kept or ' before its first episode finished'}", file=sys.stderr)
        return 1 if isinstance(stopped.cause, StudyTimeout) else 130
    except StudyTimeout:  # during the runs after the episodes
        return timed_out(args.study_timeout, args.out)
    except SimulationError as err:
        print(f"error: {' '.join(str(err).split())}", file=sys.stderr)
        return 130 if err.signal == INTERRUPTED else 1
    command = "drake-osprey " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    report = write_self_tune(result, args.out, command, params)
    discard_episodes(args.out)  # the study is done: nothing left to resume
    folder.publish()
    print(f"converged: {result.converged} after {len(result.episodes)} episode(s)")
    print(f"wrote {report}")
    return 0 if result.converged else 1
