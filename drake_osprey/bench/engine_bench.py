"""Benchmark parts of the compiled engine: the Monte Carlo row, Python callbacks per run,
the whole-process cost of ``drake-osprey simulate``.

:func:`monte_carlo` runs ``runs`` random initial states (uniform +- ``spread`` around the
paper's x(0), drawn from :func:`~drake_osprey.studies.runner.run_rng`) through
:func:`~drake_osprey.studies.runner.run_study` on the compiled engine and on Drake with the
same numbers of workers, and through a plain loop calling the compiled ``integrate``
directly (the floor: no scenario loading, no result, no metrics); it also reports the
largest RMS difference between the engines over the runs. The compile cost is paid (or
loaded from numba's cache) before the clock starts and reported separately; every compiled
study pays its own first-run cross-check (the checks are forgotten before each), so the
1- and 2-worker walls carry the same one-off costs.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

import drake_osprey
from drake_osprey.bench.processes import Command, compile_bytecode, time_processes
from drake_osprey.scenario import Scenario

__all__ = ["MONTE_CARLO_SPREAD", "callbacks_per_run", "monte_carlo", "process_times"]

#: half-width of the uniform x(0) draw around the paper's x(0), per state (state units)
MONTE_CARLO_SPREAD = 0.05


def random_variations(scenario: Scenario, runs: int, seed: int = 0, spread=MONTE_CARLO_SPREAD):
    """``runs`` variations ``mc_0000``, ... of ``scenario`` whose x(0) is drawn uniformly in
    +- ``spread`` (state units) around the scenario's x(0), run i from ``run_rng(seed, i)``."""
    from drake_osprey.studies.runner import Variation, run_rng

    x0 = scenario.initial_state_vector
    variations = []
    for i in range(runs):
        draw = x0 + run_rng(seed, i).uniform(-spread, spread, size=x0.size)
        variations.append(Variation(f"mc_{i:04d}", scenario.replace(initial_state=tuple(draw))))
    return variations


def _plain_loop(variations) -> float:
    from drake_osprey.engine.events import stop_times
    from drake_osprey.engine.run import EngineParameters
    from drake_osprey.engine.structure import compiled_loop

    loop = compiled_loop(variations[0].scenario)
    module, source = loop.module, loop.source
    sc = variations[0].scenario
    config = sc.simulator
    stops = stop_times(sc)
    first = np.empty(module.N_SIGNALS)
    start = time.perf_counter()
    for v in variations:
        z0 = source.z0.copy()
        z0[source.state_slices["plant"]] = v.scenario.initial_state_vector
        module.signals(0.0, z0, np.zeros(source.m), first)
        e0 = (
            first[source.signal_slices["output"]] - first[source.signal_slices["reference_output"]]
        )
        acc = float(config.accuracy)
        module.integrate(
            z0,
            e0,
            stops,
            float(config.max_step_size),
            1e-14 * sc.final_time,
            acc,
            acc,
            float(sc.divergence_bound),
            True,
            0.01 * acc,
            10_000_000,
            0.9,
            0.2,
            10.0,
            0.04,
            EngineParameters().sample_spacing,  # the same samples as the engine's runs
            0.0,  # no wall-clock deadline
        )
    return time.perf_counter() - start


def monte_carlo(scenario: Scenario, runs: int = 200, workers=(1, 2), drake: bool = True) -> dict:
    """The Monte Carlo row (see module docstring)."""
    from drake_osprey.engine.structure import compiled_loop
    from drake_osprey.studies.engines import forget_checks
    from drake_osprey.studies.runner import run_study

    variations = random_variations(scenario, runs)
    loop = compiled_loop(scenario)
    out = {
        "runs": runs,
        "final_time": scenario.final_time,
        "compile_time_s": loop.compile_time_s,
        "compiled_from_cache": loop.from_cache,
        "plain_loop_s": _plain_loop(variations),
        "compiled_s": {},
        "drake_s": {},
    }
    rms = {}
    for engine in ("compiled", "drake") if drake else ("compiled",):
        for count in workers:
            forget_checks()  # every study pays its own first-run cross-check: fair ratios
            start = time.perf_counter()
            study = run_study(variations, max_workers=count, progress=False, engine=engine)
            out[f"{engine}_s"][count] = time.perf_counter() - start
            if study.failed:
                out[f"{engine}_failed"] = len(study.failed)
            rms[engine] = [r.metrics.get("rms_error") for r in study.records]
    if drake:
        worst = 0.0
        for a, b in zip(rms["drake"], rms["compiled"]):
            for k, value in a.items():
                worst = max(worst, abs(b[k] - value) / max(abs(value), 1e-300))
        out["max_rms_difference"] = worst
    return out


def callbacks_per_run(scenario: Scenario) -> dict:
    """Python callbacks of one run during the integration (untimed), per engine."""
    from drake_osprey.bench.callbacks import count_python_callbacks
    from drake_osprey.simulation import simulate

    out = {}
    for engine in ("drake", "compiled"):
        result, callbacks, counts = count_python_callbacks(simulate, scenario, engine=engine)
        out[engine] = {
            "callbacks": callbacks,
            "steps": result.steps,
            "per_step": callbacks / max(result.steps, 1),
            "rejected_steps": result.rejected_steps,
            "evaluations": result.derivative_evaluations,
            "by_callee": counts,
        }
    return out


#: whole-process timings per command: one process's wall time varies by tens of percent
#: from run to run on a shared machine, so the ratio of two medians needs many rounds
PROCESS_REPEATS = 11


def process_times(out_dir: str, repeats: int = PROCESS_REPEATS, timeout: float = 120.0) -> dict:
    """Median wall time in s of ``drake-osprey simulate --out DIR --no-figures`` and of
    ``python -c "import pydrake.systems.analysis"`` as whole processes, alternating
    (``repeats`` of each; ``timeout`` per process, s), ``ratio``, simulate over import
    (dimensionless), and ``repeats``; our bytecode is written first
    (:func:`drake_osprey.bench.processes.compile_bytecode`), as an installed package has it."""
    simulate = ("-m", "drake_osprey.cli", "simulate", "--out", out_dir, "--no-figures")
    commands = [
        Command("simulate", (sys.executable, *simulate)),
        Command(
            "import pydrake.systems.analysis",
            (sys.executable, "-c", "import pydrake.systems.analysis"),
        ),
    ]
    compile_bytecode(Path(drake_osprey.__file__).parent)
    times = time_processes(commands, repeats, timeout=timeout)
    medians: dict = {name: t.median_wall for name, t in times.items()}
    medians["ratio"] = medians["simulate"] / medians["import pydrake.systems.analysis"]
    medians["repeats"] = repeats
    return medians
