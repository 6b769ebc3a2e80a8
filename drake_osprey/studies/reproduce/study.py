"""The study's runs (Monte Carlo, the (Q, R) pairs, exact signum, robust) and their metrics."""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_osprey.scenario import Scenario, Weights
from drake_osprey.studies.reproduce.parameters import (
    MonteCarloParameters,
    PaperTables,
    ReproductionParameters,
)
from drake_osprey.studies.runner import Variation, default_metrics, run_rng

__all__ = [
    "base_scenario",
    "build_variations",
    "monte_carlo_initial_states",
    "qr_name",
    "reproduction_metrics",
]


def monte_carlo_initial_states(x0, mc: MonteCarloParameters) -> list[tuple[float, ...]]:
    """x(0) of every Monte Carlo run (n entries each, state units, around ``x0`` [state units]):
    run i uses only ``run_rng(mc.seed, i)``.
    """
    x0 = np.asarray(x0, dtype=float)
    h = np.asarray(mc.half_widths, dtype=float)
    states = []
    for i in range(mc.runs):
        rng = run_rng(mc.seed, i)
        if mc.distribution == "uniform":
            delta = rng.uniform(-1.0, 1.0, size=x0.shape) * h
        else:
            delta = rng.standard_normal(size=x0.shape) * h
        states.append(tuple(float(v) for v in np.round(x0 + delta, mc.decimals)))
    return states


def _weights(q: float, r: float, m: int) -> Weights:
    eye = np.eye(m)
    return Weights(
        Q=tuple(tuple(float(v) for v in row) for row in q * eye),
        R=tuple(tuple(float(v) for v in row) for row in r * eye),
    )


def qr_name(q: float, r: float) -> str:
    """The run name of the (Q, R) = (q I, r I) pair, e.g. ``weights_Q10_R0.1``."""
    return f"weights_Q{q:g}_R{r:g}"


def base_scenario(scenario: Scenario, params: ReproductionParameters) -> Scenario:
    """The scenario every run starts from: final time, accuracy, integration scheme and the
    steady-state window of the parameters applied."""
    window = params.monte_carlo.steady_state_window
    metrics = dataclasses.replace(scenario.metrics, steady_state_window=window)
    scenario = scenario.replace(metrics=metrics)
    if params.final_time is not None:
        scenario = scenario.replace(final_time=params.final_time)
    if params.accuracy is not None:
        scenario = scenario.with_simulator(accuracy=params.accuracy)
    if params.integration_scheme is not None:
        scenario = scenario.with_simulator(integration_scheme=params.integration_scheme)
    return scenario


def build_variations(
    scenario: Scenario, params: ReproductionParameters, tables: PaperTables
) -> list[Variation]:
    """The study's runs: Monte Carlo, every (Q, R) pair of Tables 3-4, the robust run."""
    base = base_scenario(scenario, params)
    m = base.model.m
    mc = params.monte_carlo
    variations = [
        Variation(
            name=f"monte_carlo_{i}",
            scenario=base.replace(initial_state=x),
            backend=params.backend,
            labels=(("table", "1-2"), ("run", str(i))),
        )
        for i, x in enumerate(monte_carlo_initial_states(base.initial_state, mc))
    ]
    pairs = [(row.Q, row.R) for row in tables.table_3.rows]
    pairs += [(row.Q, row.R) for row in tables.table_4.optimal if (row.Q, row.R) not in pairs]
    for q, r in pairs:
        variations.append(
            Variation(
                name=qr_name(q, r),
                scenario=base.replace(weights=_weights(q, r, m)),
                backend=params.backend,
                labels=(("table", "3-4"), ("Q", f"{q:g}"), ("R", f"{r:g}")),
            )
        )
    exact = dataclasses.replace(base.controller, sign="exact")
    variations.append(
        Variation(
            name="exact_sign",
            scenario=base.replace(controller=exact).with_simulator(
                accuracy=params.exact_sign_accuracy
            ),
            backend=params.backend,
            labels=(("table", "1"), ("sign", "exact")),
        )
    )
    robust = dataclasses.replace(base.controller, kind="robust")
    variations.append(
        Variation(
            name="robust",
            scenario=base.replace(controller=robust),
            backend=params.backend,
            labels=(("table", "4"), ("controller", "robust")),
        )
    )
    return variations


def reproduction_metrics(result) -> dict:
    """Worker-side summary: ``default_metrics`` plus what the report's analysis needs.

    ``J_error_term`` = 1/2 int e^T Q e dt and ``J_effort_term`` = 1/2 int u^T R u dt (their
    sum is J with u); ``initial_error`` = e(0); ``max_error_after[name][k]`` = max |e| over
    [k, final_time] for k = 0, 1, 2, ... whole seconds; ``squared_error_integral_to[name]
    [k - 1]`` = int_0^k e^2 dt for k = 1, 2, ... (the last entry: up to final_time).
    """
    summary = default_metrics(result)
    weights = result.scenario.weights
    Q, R = weights.Q_matrix, weights.R_matrix
    summary["J_error_term"] = 0.5 * result.quadratic_integral("e", Q)
    summary["J_effort_term"] = 0.5 * result.quadratic_integral("u", R)
    names = result.output_names
    summary["initial_state"] = [float(v) for v in result.scenario.initial_state]
    summary["initial_error"] = dict(zip(names, map(float, result.e[0])))
    t_end = float(result.t[-1])
    starts = np.arange(0.0, t_end, 1.0)
    abs_e = np.abs(result.e)
    summary["max_error_after"] = {
        name: [float(np.max(abs_e[result.t >= k, i])) for k in starts]
        for i, name in enumerate(names)
    }
    summary["squared_error_integral_to"] = {
        name: [float(_integral_to(result.t, result.e[:, i] ** 2, k)) for k in starts[1:]]
        + [float(np.trapezoid(result.e[:, i] ** 2, result.t))]
        for i, name in enumerate(names)
    }
    return summary


#: part of the variation hash: bump when reproduction_metrics' output changes
reproduction_metrics.version = 4  # 4: the lean paper loop integrates its RMS, MSE and J


def _integral_to(t, values, end: float) -> float:
    """Trapezoidal integral of ``values`` over [t[0], end] (samples up to end)."""
    mask = t <= end
    return np.trapezoid(values[mask], t[mask])
