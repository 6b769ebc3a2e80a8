"""`drake-osprey robustness`: where the specification stops holding, per imperfection and
controller, found by bisection (:mod:`.search`) with a seeded Monte Carlo over x(0) at
every point, plus two 2-D maps (sample rate x input delay, noise x saturation), on the
study runner (parallel, resumable, failures recorded, engine "auto")."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from drake_osprey.scenario import Scenario, paper_scenario
from drake_osprey.scenario.controllers import discrete_time_kinds
from drake_osprey.studies.pool import worker_count
from drake_osprey.studies.progress import announce, command_progress
from drake_osprey.studies.robustness.parameters import (
    IMPERFECTIONS,
    MAPS,
    NOT_APPLICABLE,
    RATE_BASE,
    SATURATION_BASE,
    RobustnessParameters,
    check_sixdof,
)
from drake_osprey.studies.robustness.report import draw_figures, write_envelope, write_maps
from drake_osprey.studies.robustness.search import Sweep, find_boundaries
from drake_osprey.studies.runner import Variation, run_rng, run_study

__all__ = ["robustness_metrics", "run_robustness", "check_parameters"]


def robustness_metrics(result) -> dict:
    """What a worker returns: RMS_i and max |e_i| over the steady-state window (e the
    true y - y_m), and whether the parameter draw changed Lemma 1's D."""
    return {
        "rms": list(result.rms_error().values()),
        "max_tail": list(result.max_steady_state_error().values()),
        "sign_pattern_changed": bool(
            result.extras.get("imperfections", {}).get("sign_pattern_changed", False)
        ),
    }


robustness_metrics.version = 1


def check_parameters(p: RobustnessParameters, labels: dict | None = None) -> RobustnessParameters:
    """One-line ValueErrors for bad study parameters, each naming the field as
    ``robustness.<field>`` or as ``labels[field]`` (the command line's flag that set it)."""
    from drake_osprey.scenario.budget import check_study_size

    def label(name: str) -> str:
        return (labels or {}).get(name, f"robustness.{name}")

    for c in p.controllers:
        if c not in discrete_time_kinds():
            raise ValueError(f"{label('controllers')}: unknown controller {c!r}")
    for i in p.imperfections:
        if i not in IMPERFECTIONS:
            raise ValueError(
                f"{label('imperfections')}: unknown {i!r}; known: {', '.join(IMPERFECTIONS)}"
            )
    for name in ("controllers", "imperfections"):
        if not getattr(p, name):
            raise ValueError(f"{label(name)}: must name at least one, got none")
    check_study_size(p.draws, "draws", label("draws"))
    check_study_size(p.iterations, "iterations", label("iterations"), 0)
    if not p.initial_state_spread >= 0:
        raise ValueError("robustness.initial_state_spread: must be >= 0")
    if not p.final_time > p.specification.window:
        raise ValueError("robustness.final_time: must exceed specification.window")
    for name in p.maps:
        if p.grid(name) is None:
            raise ValueError(f"{label('maps')}: unknown map {name!r}; known: {', '.join(MAPS)}")
    check_sixdof(p)
    if not (isinstance(p.map_draws, int) and 1 <= p.map_draws <= p.draws):
        raise ValueError(
            f"robustness.map_draws: must be an integer in [1, draws = {p.draws}], "
            f"got {p.map_draws!r}"
        )
    return p


def _base(p: RobustnessParameters) -> Scenario:
    from drake_osprey.scenario import load_scenario

    base = load_scenario(p.scenario) if p.scenario else paper_scenario()
    return base.shortened(p.final_time, p.specification.window)


def _initial_states(base: Scenario, p: RobustnessParameters) -> list[tuple[float, ...]]:
    x0 = base.initial_state_vector
    return [
        tuple((x0 + run_rng(p.seed, k).uniform(-1, 1, x0.size) * p.initial_state_spread).tolist())
        for k in range(p.draws)
    ]


def _scenario(base, controller, changes, x0, draw, p) -> Scenario:
    """The scenario of one run: ``controller``, the (imperfection, magnitude) ``changes``
    (:data:`IMPERFECTIONS` names, or ``delay_samples``: an input delay of that many samples
    at the run's sample rate), x(0) = ``x0``, noise and parameter draws seeded with
    ``draw``."""
    c = dataclasses.replace(base.controller, kind=controller)
    imp = base.imperfections
    for imperfection, value in changes:
        if imperfection == "sample_rate":
            c = dataclasses.replace(c, sample_rate=float(value))
        elif imperfection == "input_delay":
            imp = dataclasses.replace(imp, input_delay=float(value))
        elif imperfection == "noise":
            imp = dataclasses.replace(
                imp, noise_std=(float(value),) * 4, noise_rate=p.noise_rate, noise_seed=draw
            )
        elif imperfection == "saturation":
            imp = dataclasses.replace(imp, saturation=tuple(value * v for v in SATURATION_BASE))
        elif imperfection == "rate_limit":
            imp = dataclasses.replace(imp, rate_limit=tuple(value * v for v in RATE_BASE))
        elif imperfection == "actuator_lag":
            imp = dataclasses.replace(imp, actuator_time_constant=float(value))
        elif imperfection == "parameter_uncertainty":
            imp = dataclasses.replace(imp, parameter_uncertainty=float(value), parameter_seed=draw)
        elif imperfection == "gust_factor":
            imp = dataclasses.replace(imp, gust_factor=float(value))
    for imperfection, value in changes:
        if imperfection == "delay_samples" and value:
            imp = dataclasses.replace(imp, input_delay=float(value) / c.sample_rate)
    return base.replace(controller=c, imperfections=imp, initial_state=x0)


def _passes(record, nominal, spec) -> bool:
    if not record.ok:
        return False
    m = record.metrics
    tail_ok = all(v is not None and v <= spec.max_error for v in m["max_tail"])
    rms_ok = all(
        v is not None and v <= spec.rms_factor * n
        for v, n in zip(m["rms"], nominal.metrics["rms"])
    )
    return tail_ok and rms_ok


def run_robustness(
    out_dir,
    parameters: RobustnessParameters,
    *,
    executor=None,
    max_workers=None,
    progress=None,
    figures: bool = True,
) -> dict:
    """Runs the study into ``out_dir`` (runs/ holds one record per run, reused on resume)
    and writes envelope.csv, envelope.md, report.md, maps.csv, curves_<imperfection>.png and
    map_<name>.png. ``executor``: any concurrent.futures Executor (a Dask client's for a
    cluster), else a process pool of ``max_workers``. Returns {"rows": envelope rows,
    "records": every run record, "cells": map cells}. ``progress``: None picks a bar
    (terminal) or lines, False shows nothing; one display for the whole study, whose ETA
    is that of :func:`planned_runs`."""
    if not isinstance(parameters, RobustnessParameters):
        raise TypeError(
            f"parameters: must be a RobustnessParameters, got {type(parameters).__name__}"
        )
    p = check_parameters(parameters)
    if progress is False:
        return _run(out_dir, p, executor, max_workers, False, figures)
    with command_progress("robustness", planned_runs(p), enabled=progress):
        return _run(out_dir, p, executor, max_workers, progress, figures)


def planned_runs(p: RobustnessParameters) -> int:
    """The most runs the study can take: the nominal runs, both ends and every bisection
    level of every sweep with all draws, and the maps' cells (fewer when a bracket closes
    or a point fails its first draw)."""
    sweeps = sum(
        (c, name) not in NOT_APPLICABLE for c in p.controllers for name in p.imperfections
    )
    cells = sum(len(p.grid(m).x_values) * len(p.grid(m).y_values) for m in p.maps)
    return (
        len(p.controllers) * p.draws
        + sweeps * (2 + p.iterations) * p.draws
        + cells * len(p.controllers) * p.map_draws
    )


def _run(out_dir, p, executor, max_workers, progress, figures) -> dict:
    """The study of :func:`run_robustness`, with checked parameters ``p``."""
    out = Path(out_dir)
    runs_dir = out / "runs"
    base = _base(p)
    states = _initial_states(base, p)
    records: list = []

    def study(variations, label):
        result = run_study(
            variations,
            runs_dir,
            executor=executor,
            max_workers=max_workers,
            metrics=robustness_metrics,
            progress=progress,
            label=label,
            engine="auto",  # compiled where the engine supports the run, else Drake
        )
        records.extend(result.records)
        return {r.name: r for r in result.records}

    if executor is None:  # a local pool: its processes can share the engine cache
        from drake_osprey.studies.precompile import precompile

        representatives = _representatives(base, states, p)
        precompile(representatives, worker_count(max_workers, len(representatives)))
    nominal = study(
        [
            Variation(f"nominal__{c}__d{k}", _scenario(base, c, (), x0, k, p))
            for c in p.controllers
            for k, x0 in enumerate(states)
        ],
        "nominal runs",
    )
    sweeps = []
    for c in p.controllers:
        for name in p.imperfections:
            if (c, name) in NOT_APPLICABLE:
                continue
            good, bad, log, _, _ = IMPERFECTIONS[name]
            sweeps.append(Sweep((c, name), good, bad, log))
    point_runs: dict = {}
    level = [0]

    def evaluate(points):
        """Pass flags of ``points``; in the ``screened`` sweeps draw 0 of every point runs
        first and the other draws only where it passed (one failing draw fails a point)."""
        level[0] += 1

        def draws(sweep, stage):
            if p.first_draw_screens and sweep.key[1] in p.screened:
                return range(1) if stage == 0 else range(1, p.draws)
            return range(p.draws) if stage == 0 else range(0)  # all in the first stage

        runs = {point: [] for point in points}
        open_points = list(points)
        for stage in (0, 1):
            variations, index = [], []
            for sweep, value in open_points:
                c, name = sweep.key
                names = []
                for k in draws(sweep, stage):
                    run = f"{c}__{name}__{value:.9g}__d{k}"
                    names.append(run)
                    scenario = _scenario(base, c, ((name, value),), states[k], k, p)
                    variations.append(Variation(run, scenario))
                index.append(names)
            if not variations:
                break
            label = f"bisection step {level[0]} of {p.iterations + 1}"
            label += ", the other draws" if stage == 1 else ""
            done = study(variations, label)
            still_open = []
            for point, names in zip(open_points, index):
                c = point[0].key[0]
                runs[point].extend(done[n] for n in names)
                if all(
                    _passes(r, nominal[f"nominal__{c}__d{k}"], p.specification)
                    for k, r in enumerate(runs[point])
                ):
                    still_open.append(point)
            open_points = still_open
        flags = []
        for sweep, value in points:
            point_runs[(sweep.key, value)] = runs[(sweep, value)]
            flags.append((sweep, value) in open_points and len(runs[(sweep, value)]) == p.draws)
        return flags

    boundaries = find_boundaries(sweeps, evaluate, p.iterations)
    cells = _maps(base, states, p, study, nominal)
    rows = []
    for b in boundaries:
        c, name = b.sweep.key
        runs = sum(len(point_runs[(b.sweep.key, v)]) for v in b.evaluated)
        flips = sum(
            r.ok and r.metrics.get("sign_pattern_changed", False)
            for v in b.evaluated
            for r in point_runs[(b.sweep.key, v)]
        )
        rows.append(
            {
                "controller": c,
                "imperfection": name,
                "unit": IMPERFECTIONS[name][3],
                "status": b.status,
                "boundary": b.boundary,
                "passing": b.passing,
                "failing": b.failing,
                "runs": runs,
                "good_end": b.sweep.good,
                "sign_pattern_changes": flips,
                "evaluated": dict(sorted(b.evaluated.items())),
            }
        )
    nominal_ok = all(r.ok for r in nominal.values())
    announce("writing the envelope, the report and the figures")
    jobs = write_envelope(
        out, p, rows, point_runs, nominal_ok, len(records), figures, nominal, cells
    )
    jobs += write_maps(out, p, cells, figures)
    draw_figures(jobs, worker_count(max_workers, len(jobs)))
    return {"rows": rows, "records": records, "cells": cells}


def _representatives(base, states, p) -> list[Scenario]:
    """A scenario of every structure the study can run: each controller's nominal run,
    both ends of each of its sweeps and every map cell (draw 0; the magnitudes between the
    ends are run-time inputs of the same code)."""
    scenarios = []
    for c in p.controllers:
        scenarios.append(_scenario(base, c, (), states[0], 0, p))
        for name in p.imperfections:
            if (c, name) in NOT_APPLICABLE:
                continue
            good, bad, _, _, _ = IMPERFECTIONS[name]
            for value in (good, bad):
                scenarios.append(_scenario(base, c, ((name, value),), states[0], 0, p))
        for map_name in p.maps:
            grid = p.grid(map_name)
            for xv in grid.x_values:
                for yv in grid.y_values:
                    changes = ((grid.x, xv), (grid.y, yv))
                    scenarios.append(_scenario(base, c, changes, states[0], 0, p))
    return scenarios


def _maps(base, states, p, study, nominal) -> list[dict]:
    """Every cell of every map of ``p.maps`` for every controller, ``p.map_draws`` draws
    each (one batch on the study runner); a cell passes when all its runs pass."""
    variations, index = [], []
    for name in p.maps:
        grid = p.grid(name)
        for c in p.controllers:
            for xv in grid.x_values:
                for yv in grid.y_values:
                    names = []
                    for k, x0 in enumerate(states[: p.map_draws]):
                        run = f"map__{name}__{c}__{xv:.9g}__{yv:.9g}__d{k}"
                        changes = ((grid.x, xv), (grid.y, yv))
                        variations.append(Variation(run, _scenario(base, c, changes, x0, k, p)))
                        names.append(run)
                    index.append((name, c, xv, yv, names))
    if not variations:
        return []
    done = study(variations, "2-D maps")
    cells = []
    for name, c, xv, yv, names in index:
        runs = [done[n] for n in names]
        oks = [
            _passes(r, nominal[f"nominal__{c}__d{k}"], p.specification) for k, r in enumerate(runs)
        ]
        cells.append(
            {
                "map": name,
                "controller": c,
                "x": xv,
                "y": yv,
                "passed": all(oks),
                "worst_max_tail": worst_tail(runs),
                "failed_runs": sum(not r.ok for r in runs),
                "runs": len(runs),
            }
        )
    return cells


def worst_tail(runs) -> float:
    """max over runs and outputs of max |e_i| over the window (inf for a failed run)."""
    values = [
        max(v for v in r.metrics["max_tail"] if v is not None) if r.ok else np.inf for r in runs
    ]
    return float(max(values))
