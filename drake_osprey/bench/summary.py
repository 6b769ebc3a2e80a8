"""The benchmark's results: medians per contender, agreement with ours, scaling costs."""

from __future__ import annotations

import statistics
from dataclasses import dataclass, field

from drake_osprey.bench.contenders import ContenderRun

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
]

#: contenders must agree with ours (default) on every output's RMS error within this.
AGREEMENT_RTOL = 0.005
#: the scaling study's flatness target: cost per simulated second within 20% of the first.
FLATNESS_RTOL = 0.20

DEFAULT = "drake_osprey (default)"
EXACT = "drake_osprey (exact sign, accuracy 1e-4)"
COMPILED = "drake_osprey (compiled engine)"
PYTHON_CONTROL = "python-control"
SCIPY = "scipy solve_ivp"


@dataclass
class Summary:
    """Medians over repetitions of one contender."""

    name: str
    runs: list[ContenderRun]

    @property
    def first(self) -> ContenderRun:
        """The first repetition (its RMS errors and evaluation counts are deterministic)."""
        return self.runs[0]

    @property
    def wall_s(self) -> float:
        """Median total wall time over the repetitions, s (building + simulating)."""
        return statistics.median(r.wall_s for r in self.runs)

    @property
    def sim_wall_s(self) -> float:
        """Median simulation-only wall time over the repetitions, s."""
        return statistics.median(r.sim_wall_s for r in self.runs)

    @property
    def min_wall_s(self) -> float:
        """Best of the repetitions (the least disturbed by other load on the machine)."""
        return min(r.wall_s for r in self.runs)

    @property
    def evaluations(self) -> int:
        """Closed-loop right-hand-side evaluations of the first repetition (a count)."""
        return self.first.evaluations

    @property
    def us_per_evaluation(self) -> float:
        """Median simulation wall time per RHS evaluation, microseconds (1e-6 s)."""
        return 1e6 * self.sim_wall_s / max(self.evaluations, 1)


@dataclass
class BenchmarkReport:
    """Every contender's summary, the scaling study, the study runner's speedup."""

    repeats: int
    final_time: float
    summaries: dict[str, Summary]
    scaling: dict[float, Summary]
    study: dict | None = None
    engine: dict = field(default_factory=dict)  # callbacks, monte_carlo, process
    command: str = ""
    machine: dict = field(default_factory=dict)

    @property
    def ours(self) -> Summary:
        """The summary of our default contender, the reference of every agreement check."""
        return self.summaries[DEFAULT]

    def agreement(self, name: str) -> dict[str, float]:
        """Per output: |RMS_contender - RMS_ours| / RMS_ours."""
        ours = self.ours.first.rms
        theirs = self.summaries[name].first.rms
        return {k: abs(theirs[k] - ours[k]) / abs(ours[k]) for k in ours}

    def agrees(self, name: str) -> bool:
        """Whether contender ``name``'s RMS errors are within AGREEMENT_RTOL of ours
        (relative, dimensionless) on every output."""
        return all(v <= AGREEMENT_RTOL for v in self.agreement(name).values())

    @property
    def all_agree(self) -> bool:
        """Whether every contender :meth:`agrees` with ours."""
        return all(self.agrees(name) for name in self.summaries)

    def scaling_costs(self) -> dict[float, float]:
        """Final time -> median simulation wall time per simulated second."""
        return {T: s.sim_wall_s / T for T, s in self.scaling.items()}

    def scaling_evaluation_rates(self) -> dict[float, float]:
        """Final time -> RHS evaluations per simulated second (load-independent)."""
        return {T: s.evaluations / T for T, s in self.scaling.items()}

    def scaling_flat(self) -> bool:
        """Whether the cost per simulated second (wall s per simulated s) of every scaling
        time is within FLATNESS_RTOL of the first's."""
        costs = list(self.scaling_costs().values())
        return all(abs(c / costs[0] - 1.0) <= FLATNESS_RTOL for c in costs)
