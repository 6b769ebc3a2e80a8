"""Tables 1-4 of the paper with ours beside them: Markdown and CSV."""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field

import numpy as np

from drake_osprey.studies.records import RunRecord
from drake_osprey.studies.reproduce.parameters import (
    OutputTable,
    PaperTables,
    ReproductionParameters,
)
from drake_osprey.studies.reproduce.study import qr_name

__all__ = ["Table", "compute_tables", "monte_carlo_records"]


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
        """The values of column name, one per row."""
        i = self.columns.index(name)
        return [row[i] for row in self.rows]

    def to_markdown(self) -> str:
        """The table as Markdown: floats rounded with the column's format (n/a for NaN), then the
        notes.
        """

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
        """The table as CSV with every float at full precision (repr), no notes."""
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


def monte_carlo_records(
    records: dict[str, RunRecord], params: ReproductionParameters, *, ok: bool = False
) -> list[RunRecord]:
    """The Monte Carlo runs' records in run order (only the successful ones when ``ok``)."""
    runs = [records[f"monte_carlo_{i}"] for i in range(params.monte_carlo.runs)]
    return [r for r in runs if r.ok] if ok else runs


def compute_tables(
    records: dict[str, RunRecord], tables: PaperTables, params: ReproductionParameters
) -> dict[str, Table]:
    """Tables 1-4 (and the per-run Monte Carlo table) from the study's records."""
    mc_records = monte_carlo_records(records, params)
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
    unit_record = records.get(qr_name(1.0, 1.0))
    for row in tables.table_3.rows:
        record = records[qr_name(row.Q, row.R)]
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
    m = len(robust.metrics.get("rms_error", {})) or float("nan")

    def row4(kind, q, r, paper_value, mse):
        total = mse * m if mse is not None else None  # sum over outputs instead of mean
        return [kind, q, r, paper_value, mse, _ratio(mse, paper_value), total]

    rows4 = [row4("robust", "-", "-", tables.table_4.robust, robust_mse)]
    rows4[0].append(_ratio(rows4[0][-1], tables.table_4.robust))
    for row in tables.table_4.optimal:
        mse = _metric(records[qr_name(row.Q, row.R)], "mean_squared_error")
        rows4.append(row4("optimal", f"{row.Q:g} I", f"{row.R:g} I", row.value, mse))
        rows4[-1].append(_ratio(rows4[-1][-1], row.value))
    out["table_4"] = Table(
        "table_4",
        tables.table_4.caption,
        [
            "controller",
            "Q",
            "R",
            "paper MSE",
            "ours MSE",
            "ratio ours/paper",
            "ours MSE (sum)",
            "ratio (sum)",
        ],
        rows4,
        ["", "", "", ".3g", ".4g", ".3g", ".4g", ".3g"],
        [
            "robust: eq. (23) without the -D R^-1 e term; optimal: eq. (23) (robust optimal). "
            "ours MSE = (1/T) int (1/m) |e|^2 dt over the run (the mean over the m outputs); "
            "ours MSE (sum) = (1/T) int |e|^2 dt (their sum). The paper does not say which."
        ],
    )
    return out
