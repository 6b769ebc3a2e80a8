"""The reproduction's parameters (choices the paper leaves open) and the paper's tables."""

from __future__ import annotations

import importlib.resources
import math
from dataclasses import dataclass, field

from drake_osprey.loop.backends import BACKENDS
from drake_osprey.scenario import INTEGRATION_SCHEMES, Scenario
from drake_osprey.scenario.yaml_io import dump_yaml, load_yaml
from drake_osprey.scenario.yaml_strict import read_text_bounded

__all__ = [
    "ComparisonTable",
    "MonteCarloParameters",
    "OutputTable",
    "OutputValue",
    "PaperTables",
    "ReproductionParameters",
    "WeightTable",
    "WeightedValue",
    "load_parameters",
    "paper_tables",
    "parameters_yaml",
]

DISTRIBUTIONS = ("uniform", "normal")


# --------------------------------------------------------------------------------------
# Parameters (choices the paper leaves open)


@dataclass(frozen=True)
class MonteCarloParameters:
    """How the initial states of Tables 1-2 are drawn (the paper gives no distribution).

    Run i starts from x(0) + delta_i, x(0) the scenario's (the paper's) initial state and
    delta_i drawn from ``run_rng(seed, i)``: "uniform" on [-h, h] per state, or "normal"
    with standard deviation h, h = ``half_widths`` (state units: m/s, rad, rad/s; the
    default perturbs velocity by up to 1 m/s, angles by up to 0.1 rad, rates by up to
    0.2 rad/s, about the size of the paper's own x(0)). Draws are rounded to ``decimals``
    so the report lists them exactly. ``steady_state_window`` (s): max steady-state error
    is max |e_i| over the last window of the run.
    """

    runs: int = 5
    seed: int = 1
    distribution: str = "uniform"
    half_widths: tuple[float, ...] = (1.0, 0.1, 0.2, 0.1, 0.1, 0.2, 0.2, 0.1)
    steady_state_window: float = 5.0
    decimals: int = 6

    def validate(self, n: int, final_time: float, path: str = "monte_carlo") -> None:
        """Checks the Monte Carlo options against a state of n entries and a run of final_time s
        (runs >= 1, the distribution, n finite half-widths >= 0 in state units, 0 <
        steady_state_window <= final_time s, decimals); ValueError naming the field otherwise.
        """
        if not (isinstance(self.runs, int) and self.runs >= 1):
            raise ValueError(f"{path}.runs: must be a positive integer, got {self.runs!r}")
        if self.distribution not in DISTRIBUTIONS:
            raise ValueError(
                f"{path}.distribution: must be one of {', '.join(DISTRIBUTIONS)}, "
                f"got {self.distribution!r}"
            )
        if len(self.half_widths) != n:
            raise ValueError(
                f"{path}.half_widths: must have one entry per state ({n}), "
                f"got {len(self.half_widths)}"
            )
        for i, h in enumerate(self.half_widths):
            if not (math.isfinite(h) and h >= 0):
                raise ValueError(f"{path}.half_widths[{i}]: must be finite and >= 0, got {h}")
        w = self.steady_state_window
        if not (math.isfinite(w) and 0 < w <= final_time):
            raise ValueError(
                f"{path}.steady_state_window: must be in (0, final_time = {final_time}], got {w}"
            )
        if not (isinstance(self.decimals, int) and 0 <= self.decimals <= 15):
            raise ValueError(
                f"{path}.decimals: must be an integer in [0, 15], got {self.decimals}"
            )


@dataclass(frozen=True)
class ReproductionParameters:
    """Everything ``reproduce`` chooses on top of the paper scenario.

    ``accuracy``: integrator accuracy of every run (None: the scenario's, 1e-5). The
    default 1e-8 is where Table 1 has converged: at 1e-5 the roll rate's max steady-state
    error (1.6e-6) is integrator ripple; from 1e-8 on it is about 7e-8 (the report checks
    this against a tenfold tighter run). RMS, MSE and J barely change (< 0.01%).
    ``final_time`` (s): None keeps the scenario's 20 s.
    ``window_starts`` (s, whole seconds): the report also lists max |e| over
    [start, final_time] for these starts, to show how Table 1 depends on the window.
    ``tracking_tolerance``: a Monte Carlo run "tracks" when its max steady-state error is
    below this on every output (the report's check of the paper's claim).
    ``exact_sign_accuracy``: accuracy of one extra run of the paper scenario with the
    paper's exact signum (its chattering makes tighter accuracies costly: at 1e-5 it takes
    about 90,000 RK5 steps), compared in the report with the boundary-layer default.
    ``integration_scheme``: the scheme of every run of the study (None: the scenario's).
    RK5, not the scenario default RK3: at the study's tight accuracy (1e-8) the higher order
    takes far fewer steps for the same error, so the paper run and the exact-sign run
    finish sooner on RK5.
    """

    monte_carlo: MonteCarloParameters = field(default_factory=MonteCarloParameters)
    accuracy: float | None = 1e-8
    final_time: float | None = None
    backend: str = "fused"
    window_starts: tuple[float, ...] = (2.0, 6.0, 10.0, 15.0)
    tracking_tolerance: float = 1e-3
    exact_sign_accuracy: float = 1e-4
    integration_scheme: str | None = "runge_kutta5"

    def validate(self, scenario: Scenario) -> ReproductionParameters:
        """Checks the study's options against scenario (positive accuracy and final time in s, the
        backend, window starts whole seconds in [0, final_time), the exact-sign accuracy, the
        tracking tolerance, the Monte Carlo options) and returns them; ValueError naming the
        field otherwise.
        """
        if self.accuracy is not None and not (math.isfinite(self.accuracy) and self.accuracy > 0):
            raise ValueError(f"accuracy: must be positive, got {self.accuracy}")
        if self.final_time is not None and not (
            math.isfinite(self.final_time) and self.final_time > 0
        ):
            raise ValueError(f"final_time: must be positive and finite, got {self.final_time}")
        if self.backend not in BACKENDS:
            raise ValueError(
                f"backend: must be one of {', '.join(BACKENDS)}, got {self.backend!r}"
            )
        final_time = self.final_time or scenario.final_time
        for i, start in enumerate(self.window_starts):
            if not (float(start).is_integer() and 0 <= start < final_time):
                raise ValueError(
                    f"window_starts[{i}]: must be a whole number of seconds in "
                    f"[0, final_time = {final_time}), got {start}"
                )
        acc = self.exact_sign_accuracy
        if not (math.isfinite(acc) and acc > 0):
            raise ValueError(f"exact_sign_accuracy: must be positive, got {acc}")
        scheme = self.integration_scheme
        if scheme is not None and scheme not in INTEGRATION_SCHEMES:
            raise ValueError(
                f"integration_scheme: must be one of {', '.join(INTEGRATION_SCHEMES)}, "
                f"got {scheme!r}"
            )
        tol = self.tracking_tolerance
        if not (math.isfinite(tol) and tol > 0):
            raise ValueError(f"tracking_tolerance: must be positive, got {tol}")
        self.monte_carlo.validate(scenario.model.n, final_time)
        return self


def load_parameters(filename: str | None = None, *, data: str | None = None):
    """ReproductionParameters from a YAML file or string (missing keys keep defaults)."""
    if (filename is None) == (data is None):
        raise ValueError("load_parameters: give exactly one of filename= or data=")
    if filename is not None:
        data = read_text_bounded(filename, "parameters file")
        return load_yaml(ReproductionParameters, data=data, where=str(filename))
    return load_yaml(ReproductionParameters, data=data)


def parameters_yaml(params: ReproductionParameters) -> str:
    """The parameters as YAML (loadable with :func:`load_parameters`)."""
    return dump_yaml(params)


# --------------------------------------------------------------------------------------
# The paper's tables


@dataclass(frozen=True)
class OutputValue:
    """One published value per output (Tables 1-2): the output, the paper's label and the value
    (output units).
    """

    output: str  # an output name of the model (model.output_names)
    label: str  # as the paper writes it
    value: float


@dataclass(frozen=True)
class OutputTable:
    """A published table with one value per output (Tables 1-2): caption, quantity, the number of
    runs the paper averages, rows.
    """

    caption: str
    quantity: str
    runs: int
    rows: tuple[OutputValue, ...]


@dataclass(frozen=True)
class WeightedValue:
    """One published value for a (Q, R) = (Q I_m, R I_m) pair (Tables 3-4)."""

    Q: float  # Q = Q I_m
    R: float  # R = R I_m
    value: float


@dataclass(frozen=True)
class WeightTable:
    """A published table with one value per (Q, R) pair (Table 3): caption, quantity, rows."""

    caption: str
    quantity: str
    rows: tuple[WeightedValue, ...]


@dataclass(frozen=True)
class ComparisonTable:
    """The published robust-versus-robust-optimal table (Table 4): the robust controller's value
    and the optimal one per (Q, R) pair.
    """

    caption: str
    quantity: str
    robust: float
    optimal: tuple[WeightedValue, ...]


@dataclass(frozen=True)
class PaperTables:
    """The published values of Tables 1-4 (``data/paper_tables.yaml``)."""

    source: str
    table_1: OutputTable
    table_2: OutputTable
    table_3: WeightTable
    table_4: ComparisonTable


def paper_tables() -> PaperTables:
    """The published values, read from ``drake_osprey/scenario/data/paper_tables.yaml``."""
    text = (
        importlib.resources.files("drake_osprey.scenario")
        .joinpath("data/paper_tables.yaml")
        .read_text(encoding="utf-8")
    )
    return load_yaml(PaperTables, data=text)
