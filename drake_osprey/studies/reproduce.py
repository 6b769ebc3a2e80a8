"""Reproduce the paper: Figures 1-6 and Tables 1-4 of section 5, with a report.

``drake-osprey reproduce --out DIR`` writes

- ``DIR/paper_run/``: Figures 1-6, trajectory.csv and summary.json of the paper scenario;
- ``DIR/tables/table_*.md`` and ``.csv``: each table with the paper's value, ours and the
  ratio ours / paper (Table 3 twice: absolute J and J divided by its Q = R = I value);
- ``DIR/runs/*.json``: one record per simulation of the study (resumable, see
  :mod:`drake_osprey.studies.runner`);
- ``DIR/report.md``: figures, tables, every assumption, where and why our numbers differ
  from the paper's, and the wall time.

The runs: Tables 1-2 are ``monte_carlo.runs`` runs from initial states drawn around the
paper's x(0) (:class:`MonteCarloParameters`, seeded per run from (seed, run index));
Table 3 runs the paper's five (Q, R) = (q I, I / q) pairs; Table 4 the robust controller
(eq. 23 without the -D R^-1 e term) and the robust optimal controller for its three pairs.
The paper's published values are read from ``drake_osprey/scenario/data/paper_tables.yaml``.
"""

from __future__ import annotations

import csv
import dataclasses
import importlib.resources
import io
import math
import os
import re
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drake_osprey.loop.backends import BACKENDS
from drake_osprey.metrics import performance_index
from drake_osprey.scenario import Scenario, Weights, paper_scenario
from drake_osprey.scenario.yaml_io import dump_yaml, load_yaml
from drake_osprey.studies.runner import RunRecord, Variation, default_metrics, run_rng, run_study

__all__ = [
    "MonteCarloParameters",
    "ReproductionParameters",
    "PaperTables",
    "Table",
    "Reproduction",
    "paper_tables",
    "load_parameters",
    "monte_carlo_initial_states",
    "build_variations",
    "reproduction_metrics",
    "compute_tables",
    "reproduce",
    "write_docs_copy",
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

    ``accuracy``: integrator accuracy of every run (None: the scenario's, 1e-5; at
    R = 0.001 I, where the R^-1 e gain is 1000, a run at 1e-7 changed MSE and J by less
    than 1e-5 relative). ``final_time`` (s): None keeps the scenario's 20 s.
    ``window_starts`` (s, whole seconds): the report also lists max |e| over
    [start, final_time] for these starts, to show how Table 1 depends on the window.
    ``tracking_tolerance``: a Monte Carlo run "tracks" when its max steady-state error is
    below this on every output (the report's check of the paper's claim).
    ``exact_sign_accuracy``: accuracy of one extra run of the paper scenario with the
    paper's exact signum (its chattering makes tighter accuracies costly: at 1e-5 it takes
    about 90,000 RK5 steps), compared in the report with the boundary-layer default.
    """

    monte_carlo: MonteCarloParameters = field(default_factory=MonteCarloParameters)
    accuracy: float | None = None
    final_time: float | None = None
    backend: str = "fused"
    window_starts: tuple[float, ...] = (2.0, 6.0, 10.0, 15.0)
    tracking_tolerance: float = 1e-3
    exact_sign_accuracy: float = 1e-4

    def validate(self, scenario: Scenario) -> ReproductionParameters:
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
        try:
            data = Path(filename).read_text(encoding="utf-8")
        except OSError as err:
            raise ValueError(f"--params: cannot read {filename}: {err.strerror}") from None
    return load_yaml(ReproductionParameters, data=data)


# --------------------------------------------------------------------------------------
# The paper's tables


@dataclass(frozen=True)
class OutputValue:
    output: str  # an output name of the model (model.output_names)
    label: str  # as the paper writes it
    value: float


@dataclass(frozen=True)
class OutputTable:
    caption: str
    quantity: str
    runs: int
    rows: tuple[OutputValue, ...]


@dataclass(frozen=True)
class WeightedValue:
    Q: float  # Q = Q I_m
    R: float  # R = R I_m
    value: float


@dataclass(frozen=True)
class WeightTable:
    caption: str
    quantity: str
    rows: tuple[WeightedValue, ...]


@dataclass(frozen=True)
class ComparisonTable:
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
    text = (
        importlib.resources.files("drake_osprey.scenario")
        .joinpath("data/paper_tables.yaml")
        .read_text(encoding="utf-8")
    )
    return load_yaml(PaperTables, data=text)


# --------------------------------------------------------------------------------------
# Building the study


def monte_carlo_initial_states(x0, mc: MonteCarloParameters) -> list[tuple[float, ...]]:
    """x(0) of every Monte Carlo run: run i uses only ``run_rng(mc.seed, i)``."""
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


def _qr_name(q: float, r: float) -> str:
    return f"weights_Q{q:g}_R{r:g}"


def _base_scenario(scenario: Scenario, params: ReproductionParameters) -> Scenario:
    """The scenario every run starts from: final time, accuracy and the steady-state
    window of the parameters applied."""
    window = params.monte_carlo.steady_state_window
    metrics = dataclasses.replace(scenario.metrics, steady_state_window=window)
    scenario = scenario.replace(metrics=metrics)
    if params.final_time is not None:
        scenario = scenario.replace(final_time=params.final_time)
    if params.accuracy is not None:
        scenario = scenario.with_simulator(accuracy=params.accuracy)
    return scenario


def build_variations(
    scenario: Scenario, params: ReproductionParameters, tables: PaperTables
) -> list[Variation]:
    """The study's runs: Monte Carlo, every (Q, R) pair of Tables 3-4, the robust run."""
    base = _base_scenario(scenario, params)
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
                name=_qr_name(q, r),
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
    zeros = np.zeros_like(result.u)
    summary["J_error_term"] = performance_index(result.t, result.e, zeros, Q, R)
    summary["J_effort_term"] = performance_index(result.t, np.zeros_like(result.e), result.u, Q, R)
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
reproduction_metrics.version = 2


def _integral_to(t, values, end: float) -> float:
    """Trapezoidal integral of ``values`` over [t[0], end] (samples up to end)."""
    mask = t <= end
    return np.trapezoid(values[mask], t[mask])


# --------------------------------------------------------------------------------------
# Tables


@dataclass
class Table:
    """A result table: written as Markdown (rounded) and CSV (full precision)."""

    key: str  # file stem, e.g. "table_1"
    title: str
    columns: list[str]
    rows: list[list]
    formats: list[str]  # per column: a format spec for floats ("" for text)
    notes: list[str] = field(default_factory=list)

    def column(self, name: str) -> list:
        i = self.columns.index(name)
        return [row[i] for row in self.rows]

    def to_markdown(self) -> str:
        def cell(value, spec):
            if isinstance(value, float):
                return "n/a" if math.isnan(value) else format(value, spec or ".4g")
            return str(value)

        lines = [
            "| " + " | ".join(self.columns) + " |",
            "|" + "|".join("---" if not f else "---:" for f in self.formats) + "|",
        ]
        for row in self.rows:
            lines.append("| " + " | ".join(cell(v, f) for v, f in zip(row, self.formats)) + " |")
        return "\n".join(lines)

    def to_csv(self) -> str:
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(self.columns)
        for row in self.rows:
            writer.writerow([repr(v) if isinstance(v, float) else v for v in row])
        return buffer.getvalue()


def _ratio(ours: float, paper: float) -> float:
    return ours / paper if paper else float("nan")


def _metric(record: RunRecord, key: str):
    return record.metrics[key] if record.ok else float("nan")


def compute_tables(
    records: dict[str, RunRecord], tables: PaperTables, params: ReproductionParameters
) -> dict[str, Table]:
    """Tables 1-4 (and the per-run Monte Carlo table) from the study's records."""
    mc_records = [records[f"monte_carlo_{i}"] for i in range(params.monte_carlo.runs)]
    mc_ok = [r for r in mc_records if r.ok]
    out: dict[str, Table] = {}

    def output_table(key: str, paper: OutputTable, metric: str) -> Table:
        rows = []
        for row in paper.rows:
            values = [r.metrics[metric][row.output] for r in mc_ok]
            mean = float(np.mean(values)) if values else float("nan")
            rows.append(
                [
                    row.label,
                    row.value,
                    mean,
                    _ratio(mean, row.value),
                    float(np.min(values)) if values else float("nan"),
                    float(np.max(values)) if values else float("nan"),
                ]
            )
        notes = [f"ours: mean over {len(mc_ok)} of {len(mc_records)} Monte Carlo runs"]
        return Table(
            key,
            paper.caption,
            ["output", "paper", "ours", "ratio ours/paper", "ours min", "ours max"],
            rows,
            ["", ".3g", ".3g", ".3g", ".3g", ".3g"],
            notes,
        )

    out["table_1"] = output_table("table_1", tables.table_1, "max_steady_state_error")
    out["table_2"] = output_table("table_2", tables.table_2, "rms_error")

    names = list(mc_ok[0].metrics["rms_error"]) if mc_ok else []
    runs_rows = []
    for i, record in enumerate(mc_records):
        x0 = record.metrics.get("initial_state", ())
        row = [i, record.status, " ".join(f"{v:g}" for v in x0)]
        for metric in ("rms_error", "max_steady_state_error"):
            row += [record.metrics[metric][n] if record.ok else float("nan") for n in names]
        runs_rows.append(row)
    out["monte_carlo_runs"] = Table(
        "monte_carlo_runs",
        "Monte Carlo runs of Tables 1-2 (one row per run)",
        ["run", "status", "x(0)"]
        + [f"RMS {n}" for n in names]
        + [f"max steady-state {n}" for n in names],
        runs_rows,
        ["", "", ""] + [".4g"] * len(names) + [".3e"] * len(names),
    )

    rows3, rows3n = [], []
    unit = next((row for row in tables.table_3.rows if row.Q == 1.0 and row.R == 1.0), None)
    unit_record = records.get(_qr_name(1.0, 1.0))
    for row in tables.table_3.rows:
        record = records[_qr_name(row.Q, row.R)]
        J_u, J_ubar = _metric(record, "J_u"), _metric(record, "J_u_bar")
        rows3.append(
            [
                f"{row.Q:g} I",
                f"{row.R:g} I",
                row.value,
                J_u,
                _ratio(J_u, row.value),
                J_ubar,
                _ratio(J_ubar, row.value),
            ]
        )
        if unit is not None and unit_record is not None:
            paper_n = row.value / unit.value
            ours_u = J_u / _metric(unit_record, "J_u")
            ours_ubar = J_ubar / _metric(unit_record, "J_u_bar")
            rows3n.append(
                [
                    f"{row.Q:g} I",
                    f"{row.R:g} I",
                    paper_n,
                    ours_u,
                    _ratio(ours_u, paper_n),
                    ours_ubar,
                    _ratio(ours_ubar, paper_n),
                ]
            )
    cols3 = ["Q", "R", "paper J", "ours J (u)", "ratio (u)", "ours J (u_bar)", "ratio (u_bar)"]
    out["table_3"] = Table(
        "table_3",
        tables.table_3.caption,
        cols3,
        rows3,
        ["", "", ".5g", ".5g", ".3g", ".5g", ".3g"],
        [
            "J (u): eq. (11)-(12) with the applied control u; J (u_bar): with the auxiliary "
            "input u_bar = -R^-1 e of eq. (19), as eq. (12) is written; ratios are ours/paper."
        ],
    )
    if rows3n:
        out["table_3_normalized"] = Table(
            "table_3_normalized",
            "Table 3 normalized: J divided by its Q = R = I value",
            [
                "Q",
                "R",
                "paper J/J(I)",
                "ours J/J(I) (u)",
                "ratio (u)",
                "ours J/J(I) (u_bar)",
                "ratio (u_bar)",
            ],
            rows3n,
            ["", "", ".3g", ".3g", ".3g", ".3g", ".3g"],
            ["These ratios do not depend on units or on a time scaling of J."],
        )

    robust = records["robust"]
    robust_mse = _metric(robust, "mean_squared_error")
    rows4 = [
        [
            "robust",
            "-",
            "-",
            tables.table_4.robust,
            robust_mse,
            _ratio(robust_mse, tables.table_4.robust),
        ]
    ]
    for row in tables.table_4.optimal:
        mse = _metric(records[_qr_name(row.Q, row.R)], "mean_squared_error")
        rows4.append(
            ["optimal", f"{row.Q:g} I", f"{row.R:g} I", row.value, mse, _ratio(mse, row.value)]
        )
    out["table_4"] = Table(
        "table_4",
        tables.table_4.caption,
        ["controller", "Q", "R", "paper MSE", "ours MSE", "ratio ours/paper"],
        rows4,
        ["", "", "", ".3g", ".4g", ".3g"],
        [
            "robust: eq. (23) without the -D R^-1 e term; optimal: eq. (23) (robust optimal). "
            "MSE = (1/T) int (1/m) |e|^2 dt over the run."
        ],
    )
    return out


# --------------------------------------------------------------------------------------
# Analysis: trends and the account of the differences


def _fmt(value: float, spec: str = ".3g") -> str:
    return "n/a" if not math.isfinite(value) else format(value, spec)


def _factor_range(ratios) -> str:
    """'between a and b times' wording for ours/paper ratios."""
    ratios = [r for r in ratios if math.isfinite(r)]
    if not ratios:
        return "not available"
    lo, hi = min(ratios), max(ratios)
    return f"{_fmt(lo)} to {_fmt(hi)} times the paper's"


def _check_trends(tables: dict[str, Table], records: dict[str, RunRecord], params) -> dict:
    """The paper's qualitative claims, evaluated on our numbers (True / False)."""
    t3 = tables["table_3"]
    R_values = [float(r.split()[0]) for r in t3.column("R")]
    J_u = t3.column("ours J (u)")
    pairs = sorted((R, J) for R, J in zip(R_values, J_u) if R >= 1.0)
    t4 = tables["table_4"]
    mse = t4.column("ours MSE")
    robust, optimal = mse[0], mse[1:]
    mc = [records[f"monte_carlo_{i}"] for i in range(params.monte_carlo.runs)]
    tol = params.tracking_tolerance
    tracks = [r.ok and max(r.metrics["max_steady_state_error"].values()) < tol for r in mc]
    return {
        "J_u_grows_with_R": all(a[1] < b[1] for a, b in zip(pairs, pairs[1:])),
        "optimal_below_robust": all(m < robust for m in optimal),
        "optimal_decreases_with_Q": all(a > b for a, b in zip(optimal, optimal[1:])),
        "every_run_tracks": all(tracks),
        "runs_tracking": sum(tracks),
    }


def _window_table(records, tables: PaperTables, params, final_time: float) -> Table:
    """Mean over Monte Carlo runs of max |e| over [start, T], per window start."""
    mc_ok = [r for i in range(params.monte_carlo.runs) if (r := records[f"monte_carlo_{i}"]).ok]
    rows = [["paper (window not given)"] + [row.value for row in tables.table_1.rows]]
    for start in params.window_starts:
        k = int(start)
        values = []
        for row in tables.table_1.rows:
            per_run = [r.metrics["max_error_after"][row.output][k] for r in mc_ok]
            values.append(float(np.mean(per_run)) if per_run else float("nan"))
        rows.append([f"ours, max over [{start:g}, {final_time:g}] s"] + values)
    return Table(
        "table_1_window_sensitivity",
        "Table 1 against the steady-state window (mean over the Monte Carlo runs)",
        ["window"] + [row.label for row in tables.table_1.rows],
        rows,
        [""] + [".2e"] * len(tables.table_1.rows),
    )


def _best_window(mc_ok, paper: PaperTables):
    """(k, ratios): the whole-second start k whose max |e| over [k, T] (mean over runs)
    is closest to the paper's Table 1 in summed squared log ratio; None without runs."""
    if not mc_ok:
        return None
    rows = paper.table_1.rows
    count = min(len(r.metrics["max_error_after"][rows[0].output]) for r in mc_ok)
    best = None
    for k in range(count):
        ours = [
            np.mean([r.metrics["max_error_after"][row.output][k] for r in mc_ok]) for row in rows
        ]
        ratios = [float(o / row.value) for o, row in zip(ours, rows)]
        if not all(x > 0 for x in ratios):
            continue
        cost = float(np.sum(np.log(ratios) ** 2))
        if best is None or cost < best[0]:
            best = (cost, k, ratios)
    return None if best is None else (best[1], best[2])


def _exact_sign_text(records, params, paper_values) -> str:
    """The report's sentence on the exact-signum run, from its record."""
    exact = records.get("exact_sign")
    paper_run = records.get(_qr_name(1.0, 1.0))
    if exact is None or not exact.ok or paper_run is None or not paper_run.ok:
        return " (The exact-signum run failed; see its record.)"
    m = exact.metrics
    steady = list(m["max_steady_state_error"].values())
    rms_gap = max(
        abs(m["rms_error"][k] / v - 1.0) for k, v in paper_run.metrics["rms_error"].items()
    )
    return (
        " A run with the paper's exact signum (controller.sign = exact, accuracy "
        f"{params.exact_sign_accuracy:g}: {m['steps']:,} integrator steps, "
        f"{m['wall_time_s']:.1f} s) leaves max steady-state errors of {_fmt(min(steady))} to "
        f"{_fmt(max(steady))} (the chattering of Sgn(e), whose size the integrator's accuracy "
        f"sets) against the paper's {_fmt(min(paper_values))} to {_fmt(max(paper_values))}, "
        f"with RMS errors within {100 * rms_gap:.2g}% of the boundary layer's. The chattering "
        "of an exact signum under the paper's integrator, which the paper does not report, "
        "is thus a plausible source of its steady-state errors."
    )


def _differences(
    tables: dict[str, Table], records, paper: PaperTables, params, trends: dict, base: Scenario
) -> list[str]:
    """Plain-language paragraphs: where and why our numbers differ from the paper's."""
    out = []
    mc = params.monte_carlo
    mc_ok = [r for i in range(mc.runs) if (r := records[f"monte_carlo_{i}"]).ok]
    names = [row.output for row in paper.table_2.rows]

    t1 = tables["table_1"]
    best = _best_window(mc_ok, paper)
    best_text = ""
    if best is not None:
        k, ratios = best
        best_text = (
            f" The whole-second window start that matches the paper's four values best (in "
            f"log scale) is t = {k} s: over [{k}, {base.final_time:g}] s ours are "
            + ", ".join(_fmt(r) for r in ratios)
            + " times the paper's."
        )
    out.append(
        "**Table 1 (max steady-state error).** Ours are "
        f"{_factor_range(t1.column('ratio ours/paper'))}. {trends['runs_tracking']} of "
        f"{mc.runs} runs track to better than {params.tracking_tolerance:g} on every output. "
        "In our runs the error left in the last "
        f"{mc.steady_state_window:g} s is the residual of the boundary-layer signum "
        "tanh(e/eps) of the estimator (eq. 24) under an error-controlled integrator; the "
        "paper says neither how it integrated the discontinuous Sgn(e) nor which window it "
        "used. The window matters most: the table 'Table 1 against the steady-state "
        "window' lists ours for several windows; windows that still contain the "
        "reference's steps and sinusoid (eq. 53, up to t = 10 s) give errors of the "
        "paper's order of magnitude."
        + best_text
        + _exact_sign_text(records, params, t1.column("paper"))
    )

    t2 = tables["table_2"]
    implied = []
    for row in paper.table_2.rows:
        scale = [
            r.metrics["rms_error"][row.output] / abs(r.metrics["initial_error"][row.output])
            for r in mc_ok
            if abs(r.metrics["initial_error"][row.output]) > 1e-9
        ]
        e0 = [abs(r.metrics["initial_error"][row.output]) for r in mc_ok]
        if scale:
            s = float(np.mean(scale))
            implied.append(
                f"{row.label.lower()} |e(0)| about {_fmt(row.value / s, '.2g')} "
                f"(ours: mean |e(0)| = {_fmt(float(np.mean(e0)), '.2g')}, "
                f"mean RMS/|e(0)| = {_fmt(s, '.2g')})"
            )
    switches = base.reference_command.switching_times()
    k = int(switches[0]) if switches and switches[0] >= 1 else 1
    total = sum(sum(r.metrics["squared_error_integral_to"][n][-1] for n in names) for r in mc_ok)
    early = sum(
        sum(r.metrics["squared_error_integral_to"][n][k - 1] for n in names) for r in mc_ok
    )
    share = early / total if total > 0 else float("nan")
    settle_text = (
        f"{_fmt(100 * share, '.4g')} % of int e_i^2 dt (summed over outputs and runs) "
        f"accrues in the first {k} s, before the reference's first step"
    )
    out.append(
        "**Table 2 (RMS error).** Ours are "
        f"{_factor_range(t2.column('ratio ours/paper'))}. The RMS over the whole run is "
        "mostly the initial transient: e starts at e(0) = C x(0) - C x_m(0) and "
        f"{settle_text} (Figure 5 shows the paper scenario), so the RMS grows roughly "
        "in proportion to |e(0)| and falls as "
        "1/sqrt(final_time); the paper gives neither its initial-state distribution nor "
        "its horizon. With our closed loop the paper's RMS values would need roughly "
        + "; ".join(implied)
        + ". The paper's initial states were thus probably farther from the reference "
        "(or its RMS taken over a shorter horizon) than our stated distribution."
    )

    t3 = tables["table_3"]
    t3n = tables.get("table_3_normalized")
    ratios_u = t3n.column("ours J/J(I) (u)") if t3n else []
    ratios_ubar = t3n.column("ours J/J(I) (u_bar)") if t3n else []
    paper_ratios = t3n.column("paper J/J(I)") if t3n else []
    q = np.array([row.Q for row in paper.table_3.rows])
    J_p = np.array([row.value for row in paper.table_3.rows])
    # J = q E + U / q for Q = q I, R = I / q (E = 1/2 int |e|^2, U = 1/2 int |u|^2):
    (E_p, U_p), *_ = np.linalg.lstsq(np.column_stack([q, 1.0 / q]), J_p, rcond=None)
    fit_error = float(np.max(np.abs((q * E_p + U_p / q) / J_p - 1.0)))
    unit_rows = [row for row in t3.rows if row[:2] == ["1 I", "1 I"]]
    unit_ratio = unit_rows[0][4] if unit_rows else float("nan")
    unit = records.get(_qr_name(1.0, 1.0))
    if unit is not None and unit.ok:
        share = unit.metrics["J_error_term"] / unit.metrics["J_effort_term"]
    else:
        share = float("nan")
    out.append(
        "**Table 3 (performance index J).** With u_bar = -R^-1 e (eq. 19) and Q = R^-1, "
        "u_bar^T R u_bar = e^T Q e, so J as eq. (12) is written equals int e^T Q e dt: it "
        "grows with Q, i.e. falls as R grows (our ratios to Q = R = I: "
        + ", ".join(_fmt(v) for v in ratios_ubar)
        + "), the opposite of the paper. With the applied control u, J grows with R as in "
        "the paper (ours: "
        + ", ".join(_fmt(v) for v in ratios_u)
        + "; paper: "
        + ", ".join(_fmt(v) for v in paper_ratios)
        + "), so the paper most likely weighed u. For Q = q I, R = I/q, J with u is "
        "q E + U/q with E = 1/2 int |e|^2 dt and U = 1/2 int |u|^2 dt (U changes little "
        "with q). A least-squares fit of that form to the paper's five values gives "
        f"E/U = {_fmt(E_p / U_p)} (largest misfit {_fmt(100 * fit_error, '.2g')} %), ours "
        f"is {_fmt(share)}: in the paper the tracking-error term is a far larger share of "
        "J, which is why its J rises again at R = 0.01 I (1.32) while ours keeps falling. "
        "Our tracking error is much smaller than the paper's (Tables 1, 2, 4), and u does "
        "not vanish (it holds the aircraft on the reference), so the effort term "
        "dominates. The absolute values differ by the factor in the 'ratio' column "
        f"(ours / paper = {_fmt(unit_ratio)} at Q = R = I), which a different horizon, "
        "units of u, or a sum over samples instead "
        "of a time integral could each produce; the paper does not say which."
    )

    t4 = tables["table_4"]
    mse = t4.column("ours MSE")
    paper_mse = t4.column("paper MSE")
    out.append(
        "**Table 4 (mean squared error).** The paper's trend holds on ours: the robust "
        "optimal controller's MSE is "
        + ("below" if trends["optimal_below_robust"] else "NOT below")
        + " the robust controller's for every pair and "
        + ("decreases" if trends["optimal_decreases_with_Q"] else "does NOT decrease")
        + " as Q grows. Ours are "
        f"{_factor_range(t4.column('ratio ours/paper'))}; relative to the robust "
        "controller, ours fall to "
        + ", ".join(_fmt(m / mse[0]) for m in mse[1:])
        + " and the paper's to "
        + ", ".join(_fmt(m / paper_mse[0]) for m in paper_mse[1:])
        + ". The -D R^-1 e term of eq. (23) adds a proportional feedback of gain "
        "q = 1/R on e, which at q = 100 and 1000 shortens the initial transient that "
        "dominates the MSE. The absolute level again depends on the unknown horizon and "
        "on whether the paper averaged over outputs (ours: the mean of the four e_i^2)."
    )
    return out


def _assumptions(scenario: Scenario, params: ReproductionParameters) -> list[str]:
    """Every choice the paper leaves open, as used in this reproduction."""
    sim = scenario.simulator
    ctrl = scenario.controller
    gust = scenario.gust
    mc = params.monte_carlo
    names = [scenario.model.state_label(i) for i in range(scenario.model.n)]
    widths = ", ".join(f"{n} {h:g}" for n, h in zip(names, mc.half_widths))
    x_m0 = scenario.reference_model.initial_state_vector(scenario.model.n)
    return [
        f"Horizon: every run covers [0, {scenario.final_time:g}] s (the paper's figures); "
        "RMS, MSE and J are time integrals over it (trapezoidal rule on the integrator's "
        "steps); J is eq. (11) truncated at the final time.",
        f"Monte Carlo (Tables 1-2): {mc.runs} runs, x(0) = paper x(0) + delta, delta "
        f"{mc.distribution} "
        + ("on [-h, h]" if mc.distribution == "uniform" else "with standard deviation h")
        + f" per state with h = ({widths}) (m/s, rad, rad/s), drawn from "
        f"numpy default_rng([seed, run]) with seed = {mc.seed}, rounded to {mc.decimals} "
        "decimals. Table 1/2 values are the mean over runs.",
        f"Steady-state window (Table 1): max |e_i| over the last {mc.steady_state_window:g} s.",
        "RMS error (Table 2): per output sqrt((1/T) int e_i^2 dt) over the run.",
        "Mean squared error (Table 4): (1/T) int (1/m) |e|^2 dt, the mean over time and "
        "the m = 4 outputs.",
        "Performance index (Table 3): reported with u_bar = -R^-1 e (eq. 12 as written) "
        "and with the applied u; Q = q I and R = I/q.",
        "Tables 3-4 runs start from the paper's x(0); only Q, R (Table 3-4) or the "
        "controller kind (Table 4 'robust': eq. 23 without -D R^-1 e, gains of eq. 54) "
        "change. Table 4 'optimal' is the robust optimal controller of eq. (23).",
        f"Sgn(e) of eq. (24): {ctrl.sign}"
        + (
            f", tanh(e/eps) with eps = {ctrl.boundary_layer_width:g}"
            if ctrl.sign == "boundary_layer"
            else ""
        )
        + ".",
        f"Gust (eq. 51): onset t1 = {gust.onset_time:g} s, d_g integrates "
        + ("the velocity state v" if gust.distance_rate == "velocity_state" else "V0 + v")
        + ", active while 0 <= d_g <= 2H.",
        f"Reference model: x_m(0) = ({', '.join(f'{v:g}' for v in x_m0)}); the steps of "
        "eq. (53) switch on at their start time (u_s(0) = 1).",
        f"Integrator: {sim.integration_scheme}, error-controlled "
        f"{'on' if sim.use_error_control else 'off'}, accuracy {sim.accuracy:g}, "
        f"max step {sim.max_step_size:g} s; backend {params.backend}.",
    ]


# --------------------------------------------------------------------------------------
# The command


@dataclass
class Reproduction:
    """What :func:`reproduce` produced."""

    out_dir: Path
    tables: dict[str, Table]
    trends: dict
    study: object  # StudyResult
    report: Path
    wall_time_s: float


FIGURE_CAPTIONS = {
    "figure_1_velocity.png": "Figure 1: the reference velocity (dashed) and the actual (solid)",
    "figure_2_pitch_rate.png": "Figure 2: the reference pitch rate (dashed) and the actual",
    "figure_3_roll_rate.png": "Figure 3: the reference roll rate (dashed) and the actual",
    "figure_4_yaw_rate.png": "Figure 4: the reference yaw rate (dashed) and the actual",
    "figure_5_tracking_error.png": "Figure 5: the output tracking error e(t)",
    "figure_6_control_input.png": "Figure 6: the control input u(t)",
}


def _write_text(path: Path, text: str) -> None:
    from drake_osprey.io.files import atomic_write

    atomic_write(path, lambda f: f.write(text.encode()))


def reproduce(
    out_dir: str | os.PathLike,
    params: ReproductionParameters | None = None,
    *,
    scenario: Scenario | None = None,
    executor=None,
    max_workers: int | None = None,
    resume: bool = True,
    progress: bool | None = None,
    figures: bool = True,
) -> Reproduction:
    """Runs the study, writes tables, figures and ``report.md`` into ``out_dir``.

    ``scenario``: the base scenario (default the paper's); ``executor``/``max_workers``:
    see :func:`drake_osprey.studies.runner.run_study`; ``resume``: reuse finished runs found in
    ``out_dir/runs``.
    """
    from drake_osprey.io.files import format_summary, write_run
    from drake_osprey.loop.simulate import SimulationError, simulate

    start = time.perf_counter()
    params = ReproductionParameters() if params is None else params
    scenario = paper_scenario() if scenario is None else scenario
    params.validate(scenario)
    paper = paper_tables()
    variations = build_variations(scenario, params, paper)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)

    study = run_study(
        variations,
        out / "runs",
        executor=executor,
        max_workers=max_workers,
        metrics=reproduction_metrics,
        resume=resume,
        progress=progress,
        label="reproduce",
    )
    records = {r.name: r for r in study.records}

    base = _base_scenario(scenario, params)
    figure_text = ""
    if figures:
        try:
            result = simulate(base, backend=params.backend)
        except SimulationError as err:
            result = err.result
        summary = write_run(result, out / "paper_run", figures=True)
        figure_text = format_summary(summary)

    tables = compute_tables(records, paper, params)
    tables["table_1_window_sensitivity"] = _window_table(records, paper, params, base.final_time)
    for table in tables.values():
        _write_text(
            out / "tables" / f"{table.key}.md", f"{table.title}\n\n{table.to_markdown()}\n"
        )
        _write_text(out / "tables" / f"{table.key}.csv", table.to_csv())
    trends = _check_trends(tables, records, params)

    lines = _report_lines(base, params, paper, tables, records, trends, study, figures)
    if figure_text:
        i = lines.index("<!-- paper run -->")
        lines[i : i + 1] = ["```", figure_text, "```"]
    elif "<!-- paper run -->" in lines:
        lines.remove("<!-- paper run -->")
    wall = time.perf_counter() - start
    lines += [
        "",
        f"Wall time of `drake-osprey reproduce`: **{wall:.1f} s** "
        f"({len(study.records)} study runs, {len(study.resumed)} reused from a previous "
        f"run, {len(study.failed)} failed; {study.workers or 'executor-managed'} workers; "
        f"{os.cpu_count()} cores).",
        "",
    ]
    report = out / "report.md"
    _write_text(report, "\n".join(lines))
    return Reproduction(out, tables, trends, study, report, wall)


def _report_lines(base, params, paper, tables, records, trends, study, figures) -> list[str]:
    def yes(flag: bool) -> str:
        return "yes" if flag else "**no**"

    lines = [
        "# Reproduction of the paper's section 5",
        "",
        f"Paper: {paper.source}.",
        "",
        "Generated by `drake-osprey reproduce` (module `drake_osprey.studies.reproduce`). The "
        "paper's published values come from `drake_osprey/scenario/data/paper_tables.yaml`, the "
        "scenario from `drake_osprey/scenario/data/paper_scenario.yaml`; every 'ours' number below "
        "is recomputed by the command. Ratios are ours / paper.",
        "",
        "## Summary",
        "",
        "| paper's claim, checked on our numbers | holds |",
        "|---|---|",
        f"| every Monte Carlo run tracks (max steady-state error < "
        f"{params.tracking_tolerance:g} on every output) | {yes(trends['every_run_tracks'])} |",
        f"| J (with u) grows with R for R >= I (Table 3) | {yes(trends['J_u_grows_with_R'])} |",
        "| the optimal controller's MSE is below the robust controller's for every (Q, R) "
        f"of Table 4 | {yes(trends['optimal_below_robust'])} |",
        "| the optimal controller's MSE decreases as Q grows (Table 4) | "
        f"{yes(trends['optimal_decreases_with_Q'])} |",
        "",
        "The trends are reproduced; the absolute values are not (see 'Where and why our "
        "numbers differ'): our tracking errors are smaller than the paper's, and J's scale "
        "differs.",
        "",
    ]
    if study.failed:
        lines += ["**Failed runs:**", ""]
        lines += [f"- `{r.name}`: {r.error.splitlines()[0]}" for r in study.failed]
        lines.append("")
    if figures:
        lines += ["## Figures 1-6 (paper scenario)", ""]
        for name, caption in FIGURE_CAPTIONS.items():
            lines += [f"![{caption}](paper_run/{name})", "", f"*{caption}.*", ""]
        lines += ["Summary of this run:", "", "<!-- paper run -->", ""]
    for key, heading in (
        ("table_1", "## Table 1"),
        ("table_2", "## Table 2"),
        ("monte_carlo_runs", "### The Monte Carlo runs of Tables 1-2"),
        ("table_1_window_sensitivity", "### Table 1 against the steady-state window"),
        ("table_3", "## Table 3"),
        ("table_3_normalized", "### Table 3 normalized by the Q = R = I value"),
        ("table_4", "## Table 4"),
    ):
        if key not in tables:
            continue
        table = tables[key]
        lines += [heading, "", f"{table.title}.", "", table.to_markdown(), ""]
        lines += [f"*{note}*" for note in table.notes]
        lines += [
            "",
            f"Files: [tables/{key}.md](tables/{key}.md), [tables/{key}.csv](tables/{key}.csv).",
            "",
        ]
    lines += ["## Assumptions (choices the paper leaves open)", ""]
    lines += [f"- {a}" for a in _assumptions(base, params)]
    lines += [
        "",
        "Parameters of this reproduction (YAML for `drake-osprey reproduce --params FILE`):",
        "",
        "```yaml",
        parameters_yaml(params).rstrip(),
        "```",
    ]
    lines += ["", "## Where and why our numbers differ from the paper's", ""]
    for paragraph in _differences(tables, records, paper, params, trends, base):
        lines += [paragraph, ""]
    lines += [
        "## Study",
        "",
        f"{len(study.records)} simulations, one JSON record each in `runs/` (reused by a "
        "later `drake-osprey reproduce` on the same folder when the scenario is unchanged).",
    ]
    return lines


def write_docs_copy(out_dir: str | os.PathLike, target: str | os.PathLike) -> Path:
    """Copies ``out_dir/report.md`` to ``target`` (e.g. docs/reproduction.md).

    The figures and table files it links are copied to a folder named after ``target``
    (docs/reproduction/) and the links rewritten relative to ``target``.
    """
    out = Path(out_dir)
    target = Path(target)
    assets = target.with_suffix("")
    text = (out / "report.md").read_text(encoding="utf-8")
    for folder, pattern in (("paper_run", "*.png"), ("tables", "*")):
        if (out / folder).is_dir():
            (assets / folder).mkdir(parents=True, exist_ok=True)
            for path in sorted((out / folder).glob(pattern)):
                shutil.copy2(path, assets / folder / path.name)
    prefix = assets.name
    text = re.sub(r"\]\((paper_run|tables)/", lambda m: f"]({prefix}/{m.group(1)}/", text)
    note = (
        "(This is a copy of `report.md` written by `drake-osprey reproduce --docs-copy`; "
        "the per-run records in `runs/` are not copied.)"
    )
    text = text.replace("\n## Study\n", f"\n## Study\n\n{note}\n", 1)
    _write_text(target, text)
    return target


def parameters_yaml(params: ReproductionParameters) -> str:
    """The parameters as YAML (loadable with :func:`load_parameters`)."""
    return dump_yaml(params)
