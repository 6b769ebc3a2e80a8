"""Offline gain tuning: CMA-ES over diagonal gains, evaluated on seeded Monte Carlo draws
of x(0) with the study runner (parallel, resumable), then held-out validation.

Why CMA-ES (``cma``, N. Hansen's reference implementation): the objective is a mean of
simulation outcomes, non-smooth in the gains (constraint switches, the boundary layer),
with no gradients; CMA-ES is derivative-free, invariant to the gains' scaling, handles box
bounds, works with a small population per generation (one generation = one parallel
batch), and is deterministic for a fixed seed. SciPy's Nelder-Mead is sequential (one
candidate at a time, no batch to parallelise) and differential evolution needs far more
evaluations for the same dimension.

Coordinates: each gain (one per channel with ``per_channel``, else one shared by all
channels) and the boundary-layer width, mapped from [0, 1] to [lower, upper] on a log
scale; coordinates whose bounds are equal are fixed. Fitness of a candidate: log10 of the
objective when every draw finishes and meets every constraint, else 10 + the summed
relative constraint violations, + 100 per run that did not finish and + 100 x the
fraction of [0, T] it did not reach (so a candidate whose runs diverge later ranks above
one whose runs diverge at once: CMA-ES still has a slope to follow when a whole generation
diverges, as eq. 54's gains do at a 200 Hz sample rate), so every feasible candidate
ranks above every infeasible one.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drake_osprey.scenario import Scenario
from drake_osprey.scenario.tuning import TuningParameters
from drake_osprey.studies.progress import announce, command_progress
from drake_osprey.studies.runner import Variation, run_rng, run_study
from drake_osprey.studies.tuning.common import fixed_gain_scenario
from drake_osprey.studies.tuning.scoring import CandidateScore, score

__all__ = [
    "TuneResult",
    "decode",
    "draws",
    "tune",
    "tuning_metrics",
]

VALIDATION_SEED_OFFSET = 7919  # held-out draws use run_rng(seed + this, i)
ENVELOPE_POINTS = 400  # samples of the settling envelope (settling time to T / 400)


def tuning_metrics(result) -> dict:
    """The worker's summary (module-level, picklable): :func:`runs.run_metrics` plus the
    envelope max_{s >= t} max_i |e_i(s)| at ENVELOPE_POINTS uniform times (settling time)."""
    from drake_osprey.studies.tuning.runs import run_metrics

    out = run_metrics(result)
    t, e = result.t, np.max(np.abs(result.e), axis=1)
    future_max = np.maximum.accumulate(e[::-1])[::-1]
    grid = np.linspace(0.0, float(t[-1]), ENVELOPE_POINTS + 1)
    idx = np.clip(np.searchsorted(t, grid, side="left"), 0, t.size - 1)
    out["envelope_t"] = grid.tolist()
    out["envelope"] = future_max[idx].tolist()
    return out


tuning_metrics.version = 3  # 2: peak du/dt of the discrete-time controller; 3: engine


def default_spread(scenario: Scenario) -> np.ndarray:
    """0.5 |x(0)| + 0.05 per state (the paper's x(0) as the centre)."""
    return 0.5 * np.abs(scenario.initial_state_vector) + 0.05


def draws(scenario: Scenario, params: TuningParameters, held_out: bool) -> list[np.ndarray]:
    """x(0) draws, uniform in x(0) +- spread: the search's or the held-out ones."""
    spread = np.array(params.spread, dtype=float) if params.spread else default_spread(scenario)
    n = scenario.model.n
    if spread.shape != (n,):
        raise ValueError(f"tuning.spread: must have {n} entries, got {spread.size}")
    seed = params.seed + (VALIDATION_SEED_OFFSET if held_out else 0)
    count = params.validation_draws if held_out else params.search_draws
    x0 = scenario.initial_state_vector
    return [x0 + spread * (2.0 * run_rng(seed, i).random(n) - 1.0) for i in range(count)]


def _free(params: TuningParameters, m: int):
    return [c for c in params.box(m) if c[2] < c[3]]


def decode(z, scenario: Scenario, params: TuningParameters) -> Scenario:
    """The scenario with the gains of normalised coordinates ``z`` (in [0, 1])."""
    m = scenario.model.m
    c = scenario.controller
    gains = {
        g: np.diag(np.array(getattr(c, g), dtype=float)).copy() for g in ("K", "beta", "Lambda")
    }
    width = c.boundary_layer_width
    values = {}
    for gain, channel, lower, _upper in params.box(m):
        values[(gain, channel)] = lower  # fixed (lower == upper) unless searched
    for (gain, channel, lower, upper), zi in zip(_free(params, m), z):
        zi = min(max(float(zi), 0.0), 1.0)
        values[(gain, channel)] = 10.0 ** (
            math.log10(lower) + zi * (math.log10(upper) - math.log10(lower))
        )
    for (gain, channel), v in values.items():
        if gain == "width":
            width = v
        elif channel < 0:
            gains[gain][:] = v
        else:
            gains[gain][channel] = v
    vector = np.concatenate([gains["K"], gains["beta"], gains["Lambda"]])
    return fixed_gain_scenario(scenario, vector, width)


def encode(scenario: Scenario, params: TuningParameters) -> np.ndarray:
    """Normalised coordinates of the scenario's own gains (clipped into the box): CMA-ES's
    starting point."""
    m = scenario.model.m
    c = scenario.controller
    z = []
    for gain, channel, lower, upper in _free(params, m):
        if gain == "width":
            v = c.boundary_layer_width
        else:
            d = np.diag(np.array(getattr(c, gain), dtype=float))
            v = float(np.exp(np.mean(np.log(d)))) if channel < 0 else d[channel]
        v = min(max(v, lower), upper)
        z.append((math.log10(v) - math.log10(lower)) / (math.log10(upper) - math.log10(lower)))
    return np.array(z)


def _variations(prefix, scenarios_x0, backend):
    out = []
    for k, (scenario, x0s) in enumerate(scenarios_x0):
        for d, x0 in enumerate(x0s):
            s = scenario.replace(initial_state=tuple(float(v) for v in x0))
            out.append(Variation(f"{prefix}{k:04d}_draw{d:02d}", s, backend))
    return out


def _evaluate(
    candidates, x0s, params, folder, prefix, backend, max_workers, final_time, engine="auto"
):
    """``engine``: run_study's ("auto": the compiled study engine where it supports the
    scenario; "drake": the Drake simulation)."""
    variations = _variations(prefix, [(c, x0s) for c in candidates], backend)
    labels = {"base": "the starting gains", "held_out_": "held-out validation"}
    first = int(prefix[1:5]) if prefix.startswith("e") else 0
    study = run_study(
        variations,
        folder,
        metrics=tuning_metrics,
        max_workers=max_workers,
        label=labels.get(prefix, f"candidates {first + 1}-{first + len(candidates)}"),
        engine=engine,
    )
    per = len(x0s)
    scores = [
        score(study.records[i * per : (i + 1) * per], params, final_time)
        for i in range(len(candidates))
    ]
    engines = _engine_counts(study.records)
    return scores, len(study.resumed), engines, study.records


def _engine_counts(records) -> dict:
    """{engine: runs} of run records ("not recorded": records from before the field)."""
    counts: dict = {}
    for record in records:
        engine = (record.metrics or {}).get("engine") or "not recorded"
        counts[engine] = counts.get(engine, 0) + 1
    return counts


def _add_counts(total: dict, more: dict) -> None:
    for key, value in more.items():
        total[key] = total.get(key, 0) + value


def check_implementation(scenario: Scenario, params: TuningParameters) -> None:
    """Refuses constraints the scenario's implementation cannot evaluate (ValueError, one
    line): a controller kind without the gains it searches, a ``tuning.final_time`` the
    scenario refuses, a peak |du/dt| limit on the continuous controller with
    imperfections, where neither the exact formula nor the sampled one holds
    (``runs.du_dt_definition``)."""
    from drake_osprey.scenario.controllers import CONTROLLER_KINDS
    from drake_osprey.studies.tuning.runs import du_dt_definition

    tunable = tuple(dict.fromkeys(k.kind for k in CONTROLLER_KINDS.values() if not k.model_based))
    if scenario.controller.kind not in tunable:
        raise ValueError(
            "controller.kind: tune searches the gains K, beta, Lambda and the boundary layer "
            f"of the {', '.join(tunable)} controllers, got {scenario.controller.kind!r}"
        )
    if params.final_time is not None:
        try:
            search_scenario(scenario, params)
        except ValueError as err:
            raise ValueError(
                f"tuning.{err}" if str(err).startswith("final_time") else str(err)
            ) from None
    if params.max_abs_du_dt is not None and du_dt_definition(scenario) is None:
        raise ValueError(
            "tuning.max_abs_du_dt: peak |du/dt| is defined for the continuous controller "
            "without imperfections (exact, eq. 23-24 differentiated) or the discrete-time "
            "one (controller.sample_rate); this scenario has imperfections on the "
            "continuous controller"
        )


def search_scenario(scenario: Scenario, params: TuningParameters) -> Scenario:
    """The scenario the search runs: ``tuning.final_time``, fixed gains; the steady-state
    window becomes the last quarter of the run when it is longer than half of it."""
    final_time = scenario.final_time if params.final_time is None else params.final_time
    window = scenario.metrics.window(final_time)
    if window > 0.5 * final_time:
        window = 0.25 * final_time
    return scenario.replace(
        final_time=final_time,
        metrics=dataclasses.replace(scenario.metrics, steady_state_window=window),
        controller=dataclasses.replace(scenario.controller, self_tuning=None),
    )


@dataclass
class TuneResult:
    """What :func:`tune` found: the tuned and the starting scenario, the search history,
    the scores on the search and held-out draws, the held-out records, the runs reused,
    the wall time (s) and the engines that ran."""

    params: TuningParameters
    base: Scenario  # the scenario the search started from (eq. 54's gains)
    best: Scenario  # tuned gains (the best feasible candidate, or the least infeasible)
    best_score: CandidateScore
    history: list  # per evaluation: {objective, feasible, fitness, best, gains}
    baseline_search: CandidateScore
    validation_tuned: CandidateScore
    validation_base: CandidateScore
    validation_records: dict  # "tuned"/"base" -> [RunRecord]
    resumed_runs: int
    wall_time_s: float
    found_feasible: bool
    validation_backend: str = "fused"  # the held-out runs' backend (engine drake)
    engines: dict = dataclasses.field(default_factory=dict)  # search/held_out -> {engine: runs}


def tune(
    scenario: Scenario,
    params: TuningParameters,
    out_dir,
    *,
    backend: str = "fused",
    validation_backend: str = "fused",
    max_workers: int | None = None,
    progress=True,
) -> TuneResult:
    """Searches the gains (module docstring); evaluations are saved under
    ``out_dir/evaluations`` (a re-run on the same folder reuses them). ``progress``: the
    stream of the one progress display of the search; True (default): standard error as it
    is when the search starts; None or False: nothing shown."""
    from drake_osprey.studies.tuning.common import check_arguments

    backends = {"backend": backend, "validation_backend": validation_backend}
    check_arguments(scenario, backends, params=(params, TuningParameters))
    check_implementation(scenario, params)
    searched = search_scenario(scenario, params)
    planned = (1 + params.max_evaluations) * len(draws(searched, params, held_out=False))
    planned += 2 * len(draws(searched, params, held_out=True))
    enabled = False if progress is None or progress is False else None
    shown_on_stderr = progress is True or enabled is False
    stream = sys.stderr if shown_on_stderr else progress
    with command_progress("tune", planned, enabled=enabled, stream=stream):
        return _tune(scenario, params, out_dir, backend, validation_backend, max_workers)


def _tune(scenario, params, out_dir, backend, validation_backend, max_workers) -> TuneResult:
    """The search of :func:`tune`."""
    import cma

    start = time.perf_counter()
    scenario = search_scenario(scenario, params)
    final_time = scenario.final_time
    m = scenario.model.m
    out = Path(out_dir)
    folder = out / "evaluations"
    search_x0 = draws(scenario, params, held_out=False)
    held_out_x0 = draws(scenario, params, held_out=True)
    free = _free(params, m)
    z0 = encode(scenario, params)
    pad = len(free) < 2  # cma needs at least two coordinates
    if pad:
        z0 = np.concatenate([z0, [0.5]])
    options = {
        "bounds": [0.0, 1.0],
        "seed": params.seed + 1,  # cma treats seed 0 as "random"
        "popsize": params.population,
        "maxfevals": params.max_evaluations,
        "verbose": -9,
        "verb_log": 0,
        "verb_disp": 0,
    }
    es = cma.CMAEvolutionStrategy(list(z0), params.sigma0, options)
    engines = {"search": {}, "held_out": {}}
    (baseline_score,), resumed, used, _ = _evaluate(
        [scenario], search_x0, params, folder, "base", backend, max_workers, final_time
    )
    _add_counts(engines["search"], used)
    history, best_z, best = [], None, None
    evaluations = 0
    while not es.stop() and evaluations < params.max_evaluations:
        zs = es.ask()
        zs = zs[: params.max_evaluations - evaluations]
        candidates = [decode(z[: len(free)], scenario, params) for z in zs]
        scores, reused, used, _ = _evaluate(
            candidates,
            search_x0,
            params,
            folder,
            f"e{evaluations:04d}_",
            backend,
            max_workers,
            final_time,
        )
        resumed += reused
        _add_counts(engines["search"], used)
        for z, s, c in zip(zs, scores, candidates):
            evaluations += 1
            if best is None or s.fitness < best.fitness:
                best, best_z = s, z
            history.append(
                {
                    "evaluation": evaluations,
                    "objective": s.objective,
                    "feasible": s.feasible,
                    "fitness": s.fitness,
                    "best": best.objective if best.feasible else None,
                    "gains": _gain_summary(c),
                }
            )
        if len(zs) == params.population:
            es.tell(zs, [s.fitness for s in scores])
        best_text = f"{best.objective:.4g}" if best.feasible else "none feasible yet"
        announce(
            f"{evaluations} of {params.max_evaluations} candidates evaluated, best objective "
            f"{best_text}"
        )
    tuned = decode(best_z[: len(free)], scenario, params)
    # held-out validation on the Drake path (engine drake), on ``validation_backend``
    scores, reused, used, records = _evaluate(
        [tuned, scenario],
        held_out_x0,
        params,
        out / "validation",
        "held_out_",
        validation_backend,
        max_workers,
        final_time,
        engine="drake",
    )
    resumed += reused
    _add_counts(engines["held_out"], used)
    n = len(held_out_x0)
    return TuneResult(
        params=params,
        base=scenario,
        best=tuned,
        best_score=best,
        history=history,
        baseline_search=baseline_score,
        validation_tuned=scores[0],
        validation_base=scores[1],
        validation_records={"tuned": records[:n], "base": records[n:]},
        resumed_runs=resumed,
        wall_time_s=time.perf_counter() - start,
        found_feasible=best.feasible,
        validation_backend=validation_backend,
        engines=engines,
    )


def _gain_summary(scenario: Scenario) -> dict:
    c = scenario.controller
    return {
        "K": np.diag(np.array(c.K)).tolist(),
        "beta": np.diag(np.array(c.beta)).tolist(),
        "Lambda": np.diag(np.array(c.Lambda)).tolist(),
        "boundary_layer_width": c.boundary_layer_width,
    }
