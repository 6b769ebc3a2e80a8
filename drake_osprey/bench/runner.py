"""Runs the benchmark: repetitions alternating the contenders, medians, checks, tables.

One repetition runs, in this order: ours (default), ours on the compiled engine, ours
(exact signum, accuracy 1e-4), python-control, SciPy, then ours at the longer final times
of the scaling study. Wall
times are medians over the repetitions; RMS errors are deterministic and taken from the
first repetition. One untimed warm-up (1 s of simulated time per contender) runs first so
imports and first-call costs do not land in repetition 1.
"""

from __future__ import annotations

import sys
import time

from drake_osprey.bench.contenders import (
    PYTHON_TOLERANCES,
    ContenderRun,
    exact_sign_scenario,
    run_drake,
)
from drake_osprey.bench.python_control_contender import run_python_control
from drake_osprey.bench.report import format_report, machine_info, results_markdown
from drake_osprey.bench.scipy_contender import run_scipy
from drake_osprey.bench.summary import (
    AGREEMENT_RTOL,
    COMPILED,
    DEFAULT,
    EXACT,
    FLATNESS_RTOL,
    PYTHON_CONTROL,
    SCIPY,
    BenchmarkReport,
    Summary,
)
from drake_osprey.scenario import Scenario, paper_scenario

__all__ = [
    "AGREEMENT_RTOL",
    "COMPILED",
    "DEFAULT",
    "EXACT",
    "FLATNESS_RTOL",
    "PYTHON_CONTROL",
    "SCIPY",
    "BenchmarkReport",
    "Summary",
    "check_targets",
    "format_report",
    "machine_info",
    "results_markdown",
    "run_benchmark",
    "study_scaling",
]


def with_final_time(scenario: Scenario, final_time: float) -> Scenario:
    """The scenario with another final time [s] (steady-state window clipped to fit)."""
    return scenario.shortened(final_time)


def _contenders(scenario: Scenario, exact_accuracy: float):
    """(name, zero-argument function) per contender, in the alternation order."""
    exact = exact_sign_scenario(scenario, exact_accuracy)
    return [
        (DEFAULT, lambda: run_drake(scenario, DEFAULT)),
        (COMPILED, lambda: run_drake(scenario, COMPILED, engine="compiled")),
        (EXACT, lambda: run_drake(exact, EXACT)),
        (PYTHON_CONTROL, lambda: run_python_control(scenario, tolerances={"rtol": 1e-6})),
        (SCIPY, lambda: run_scipy(scenario, tolerances=PYTHON_TOLERANCES)),
    ]


def run_benchmark(
    repeats: int = 5,
    *,
    final_time: float | None = None,
    scaling_times=(20.0, 40.0, 80.0),
    exact_accuracy: float = 1e-4,
    study: bool = True,
    warmup: bool = True,
    progress=None,
    monte_carlo_runs: int = 200,
    process: bool = True,
) -> BenchmarkReport:
    """Runs every contender ``repeats`` times, alternating, and returns the report.

    ``final_time`` [s] replaces the paper scenario's (None keeps it); ``scaling_times`` [s]
    are the final times of the cost-growth study; ``exact_accuracy`` (dimensionless) is the
    exact-signum contender's integrator accuracy. ``study``, ``monte_carlo_runs`` and
    ``process`` add the study-runner, Monte Carlo and whole-process rows; ``progress``
    (a function of one string) receives the progress messages.
    """
    if repeats < 1:
        raise ValueError(f"repeats: must be at least 1, got {repeats}")
    scenario = paper_scenario()
    if final_time is not None:
        scenario = with_final_time(scenario, final_time)
    scaling_times = tuple(float(T) for T in scaling_times)
    for T in scaling_times:
        if not T > 0:
            raise ValueError(f"scaling_times: must be positive, got {T}")
    say = progress or (lambda message: None)
    contenders = _contenders(scenario, exact_accuracy)
    # The scaling study reuses contender 1 when its final time is the scenario's.
    extra_times = [T for T in scaling_times if T != scenario.final_time]
    scaling_runs = [
        (T, (lambda T=T: run_drake(with_final_time(scenario, T), f"drake_osprey T={T:g}s")))
        for T in extra_times
    ]
    if warmup:
        short = with_final_time(scenario, min(1.0, scenario.final_time))
        say("warm-up (1 s of simulated time per contender, untimed)")
        for _, function in _contenders(short, exact_accuracy):
            function()
    runs: dict[str, list[ContenderRun]] = {name: [] for name, _ in contenders}
    scaled: dict[float, list[ContenderRun]] = {T: [] for T, _ in scaling_runs}
    for rep in range(repeats):
        for name, function in contenders:
            result = function()
            runs[name].append(result)
            say(f"[{rep + 1}/{repeats}] {name}: {result.wall_s:.3f} s")
        for T, function in scaling_runs:
            result = function()
            scaled[T].append(result)
            say(f"[{rep + 1}/{repeats}] {result.name}: {result.wall_s:.3f} s")
    summaries = {name: Summary(name, r) for name, r in runs.items()}
    scaling = {}
    for T in scaling_times:
        if T == scenario.final_time:
            scaling[T] = summaries[DEFAULT]
        else:
            scaling[T] = Summary(f"drake_osprey T={T:g}s", scaled[T])
    report = BenchmarkReport(repeats, scenario.final_time, summaries, scaling)
    if study:
        say("study runner scaling (20 runs, 1 and 2 workers)")
        report.study = study_scaling(scenario)
    from drake_osprey.bench import engine_bench

    say("Python callbacks per run (untimed, profiled)")
    report.engine["callbacks"] = engine_bench.callbacks_per_run(scenario)
    if monte_carlo_runs:
        say(f"Monte Carlo: {monte_carlo_runs} random x(0), compiled and Drake, 1 and 2 workers")
        report.engine["monte_carlo"] = engine_bench.monte_carlo(scenario, monte_carlo_runs)
    if process:
        import tempfile

        say("whole process: drake-osprey simulate --no-figures vs import pydrake")
        with tempfile.TemporaryDirectory() as folder:
            report.engine["process"] = engine_bench.process_times(folder)
    return report


def study_scaling(scenario: Scenario, runs: int = 20, workers=(1, 2)) -> dict:
    """Target: 2 workers at least 1.7 times faster than 1 worker on ``runs`` runs.

    Each count runs the same ``runs`` variations (the paper scenario with different
    seeds) through :func:`drake_osprey.studies.runner.run_study` on the Drake engine, without a
    study folder; the wall time includes starting the worker processes.
    """
    from drake_osprey.studies.runner import Variation, run_study

    variations = [
        Variation(name=f"run_{i:02d}", scenario=scenario.replace(seed=i)) for i in range(runs)
    ]
    walls = {}
    for count in workers:
        start = time.perf_counter()
        result = run_study(variations, max_workers=count, progress=False, engine="drake")
        walls[count] = time.perf_counter() - start
        if result.failed:
            return {"available": False, "reason": f"{len(result.failed)} runs failed"}
    speedup = walls[workers[0]] / walls[workers[-1]]
    return {
        "available": True,
        "runs": runs,
        "wall_s": walls,
        "speedup": speedup,
        "target_met": speedup >= 1.7,
    }


def check_targets(report: BenchmarkReport) -> dict[str, bool]:
    """Target name -> met, for the targets the report holds (those format_report prints).

    Default run at least 10x faster than python-control by median wall time, with every RMS
    error within 0.1% of python-control's; exact signum at accuracy 1e-4 within 3 s of median
    wall time; cost per simulated second flat within FLATNESS_RTOL over the scaling times;
    the study runner's 2-worker speedup at least 1.7x; and the engine's targets
    (:func:`drake_osprey.bench.report.engine_targets`): Drake path within 50x of the
    compiled engine, about one Python callback per step, the Monte Carlo ratios, engine
    agreement, the whole ``simulate`` process within 2.5x of the pydrake import.
    """
    targets = {}
    ours = report.ours
    pc = report.summaries.get(PYTHON_CONTROL)
    if pc is not None:
        targets["speedup vs python-control >= 10x"] = pc.wall_s / ours.wall_s >= 10
        diff = max(report.agreement(PYTHON_CONTROL).values())
        targets["RMS within 0.1% of python-control"] = diff <= 1e-3
    exact = report.summaries.get(EXACT)
    if exact is not None:
        targets["exact signum at accuracy 1e-4 <= 3 s"] = exact.wall_s <= 3.0
    if len(report.scaling) > 1:
        targets[f"cost per simulated second within {100 * FLATNESS_RTOL:g}%"] = (
            report.scaling_flat()
        )
    study = report.study
    if study is not None and study.get("available"):
        targets["study runner speedup >= 1.7x"] = bool(study["target_met"])
    from drake_osprey.bench.report import engine_targets

    for name, met, _ in engine_targets(report):
        targets[name] = bool(met)
    return targets


def check_exit_code(report: BenchmarkReport, check: bool, stream=None) -> int:
    """0, or 1 (naming each on ``stream``) when ``check`` and a target is missed."""
    if not check:
        return 0
    missed = [name for name, met in check_targets(report).items() if not met]
    for name in missed:
        print(f"FAIL: target not met: {name}", file=stream or sys.stderr)
    return 1 if missed else 0
