"""The score of a tuning candidate from its runs' records: mean objective, summed relative
constraint violation, failed runs and how far short of the horizon they stopped, and the
fitness CMA-ES minimises (:mod:`drake_osprey.studies.tuning.gain_search`'s docstring says
why it is shaped so)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drake_osprey.scenario.tuning import TuningParameters

__all__ = ["CONSTRAINTS", "CandidateScore", "score"]


@dataclass
class CandidateScore:
    """The score of one candidate over its draws: mean objective, summed relative
    constraint violation, failed runs and how far short of T they stopped, and the
    fitness CMA-ES minimises."""

    objective: float | None  # mean over the draws (None when a run failed)
    violation: float  # summed relative constraint violations (0: feasible)
    failed_runs: int
    worst: dict  # worst value over the draws per constrained quantity
    # sum over the failed runs of the fraction of [0, T] they did not reach (0..failed_runs)
    shortfall: float = 0.0

    @property
    def feasible(self) -> bool:
        """Every run finished and met every constraint."""
        return self.failed_runs == 0 and self.violation == 0.0

    @property
    def fitness(self) -> float:
        """log10(objective) when feasible, else 10 + violation + 100 (failed + shortfall)."""
        if self.feasible:
            return math.log10(max(self.objective, 1e-300))
        return 10.0 + self.violation + 100.0 * (self.failed_runs + self.shortfall)


def _objective(metrics: dict, params: TuningParameters) -> float:
    if params.objective == "settling_time":
        env = np.array(metrics["envelope"])
        t = np.array(metrics["envelope_t"])
        inside = np.flatnonzero(env <= params.settling_band)
        return float(t[inside[0]]) if inside.size else float(t[-1])
    return float(metrics[params.objective])


#: constraint field -> metric (max over channels)
CONSTRAINTS = {
    "max_rms": "rms_error",
    "max_steady_state": "max_steady_state_error",
    "max_abs_u": "peak_abs_u",
    "max_abs_du_dt": "peak_abs_du_dt",
}


def score(records, params: TuningParameters, final_time: float) -> CandidateScore:
    """Objective, constraint violation and failures of one candidate's run records;
    ``final_time`` (s) is the horizon a run must reach to count as finished."""
    failed, shortfall = 0, 0.0
    objectives, worst = [], dict.fromkeys(CONSTRAINTS.values(), 0.0)
    for record in records:
        metrics = record.metrics
        reached = float(metrics.get("final_time", 0.0) or 0.0)
        if not record.ok or reached < final_time * (1 - 1e-9):
            failed += 1
            shortfall += min(max(1.0 - reached / final_time, 0.0), 1.0)
            continue
        objectives.append(_objective(metrics, params))
        for metric in CONSTRAINTS.values():
            if metrics.get(metric) is None:  # not defined (peak du/dt, runs.du_dt_definition)
                worst[metric] = None
            elif worst[metric] is not None:
                worst[metric] = max(worst[metric], float(np.max(metrics[metric])))
    violation = 0.0
    for field, metric in CONSTRAINTS.items():
        limit = getattr(params, field)
        if limit is not None and not failed:
            if worst[metric] is None:
                raise ValueError(f"tuning.{field}: {metric} is not defined for this scenario")
            violation += max(0.0, worst[metric] / limit - 1.0)
    objective = float(np.mean(objectives)) if objectives and not failed else None
    if not objectives:  # no run finished: nothing to take a worst value of
        worst = dict.fromkeys(worst)
    return CandidateScore(objective, violation, failed, worst, shortfall)
