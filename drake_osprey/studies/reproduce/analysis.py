"""The numbers behind the report's text: trends, window sensitivity, the differences.

Every function here computes; :mod:`drake_osprey.studies.reproduce.sections` words the
results through the templates.
"""

from __future__ import annotations

import math

import numpy as np

from drake_osprey.scenario import Scenario
from drake_osprey.studies.records import RunRecord
from drake_osprey.studies.reproduce.parameters import PaperTables, ReproductionParameters
from drake_osprey.studies.reproduce.study import qr_name
from drake_osprey.studies.reproduce.tables import Table, monte_carlo_records

__all__ = [
    "best_window",
    "check_trends",
    "exact_sign_comparison",
    "ratio_range",
    "rms_transient",
    "table_3_analysis",
    "table_4_analysis",
    "window_table",
]


def check_trends(
    tables: dict[str, Table], records: dict[str, RunRecord], params: ReproductionParameters
) -> dict:
    """The paper's qualitative claims, evaluated on our numbers (True / False)."""
    t3 = tables["table_3"]
    R_values = [float(r.split()[0]) for r in t3.column("R")]
    J_u = t3.column("ours J (u)")
    pairs = sorted((R, J) for R, J in zip(R_values, J_u) if R >= 1.0)
    t4 = tables["table_4"]
    mse = t4.column("ours MSE")
    robust, optimal = mse[0], mse[1:]
    mc = monte_carlo_records(records, params)
    tol = params.tracking_tolerance
    tracks = [r.ok and max(r.metrics["max_steady_state_error"].values()) < tol for r in mc]
    return {
        "J_u_grows_with_R": all(a[1] < b[1] for a, b in zip(pairs, pairs[1:])),
        "optimal_below_robust": all(m < robust for m in optimal),
        "optimal_decreases_with_Q": all(a > b for a, b in zip(optimal, optimal[1:])),
        "every_run_tracks": all(tracks),
        "runs_tracking": sum(tracks),
    }


def window_table(
    records: dict[str, RunRecord],
    tables: PaperTables,
    params: ReproductionParameters,
    final_time: float,
) -> Table:
    """Mean over Monte Carlo runs of max |e| over [start, T], per window start (T = final_time, s;
    |e| in output units): how Table 1's numbers depend on the window the paper does not state.
    """
    mc_ok = monte_carlo_records(records, params, ok=True)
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


def ratio_range(ratios) -> tuple[float, float] | None:
    """(smallest, largest) of the finite ours/paper ratios; None when there are none."""
    ratios = [r for r in ratios if math.isfinite(r)]
    return (min(ratios), max(ratios)) if ratios else None


def best_window(mc_ok: list[RunRecord], paper: PaperTables):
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


def exact_sign_comparison(records: dict[str, RunRecord]) -> dict | None:
    """The exact-signum run against the boundary-layer one (None when either failed).

    ``steady``: its max steady-state errors; ``rms_gap``: the largest relative difference
    of its RMS errors from the paper scenario's (boundary layer, Q = R = I).
    """
    exact = records.get("exact_sign")
    paper_run = records.get(qr_name(1.0, 1.0))
    if exact is None or not exact.ok or paper_run is None or not paper_run.ok:
        return None
    m = exact.metrics
    rms_gap = max(
        abs(m["rms_error"][k] / v - 1.0) for k, v in paper_run.metrics["rms_error"].items()
    )
    return {
        "steps": m["steps"],
        "wall_time_s": m["wall_time_s"],
        "steady": list(m["max_steady_state_error"].values()),
        "rms_gap": rms_gap,
    }


def rms_transient(
    records: dict[str, RunRecord],
    paper: PaperTables,
    params: ReproductionParameters,
    base: Scenario,
) -> dict:
    """How much of the RMS error is the initial transient, and the |e(0)| the paper implies.

    ``implied``: per output of Table 2 (label, the |e(0)| the paper's RMS needs at our
    RMS/|e(0)|, our mean |e(0)|, our mean RMS/|e(0)|); ``seconds``: whole seconds before
    the reference's first step; ``share``: the part of int e_i^2 dt (summed over outputs
    and runs) accrued by then.
    """
    mc_ok = monte_carlo_records(records, params, ok=True)
    names = [row.output for row in paper.table_2.rows]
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
            implied.append((row.label, row.value / s, float(np.mean(e0)), s))
    switches = base.reference_command.switching_times()
    k = int(switches[0]) if switches and switches[0] >= 1 else 1
    total = sum(sum(r.metrics["squared_error_integral_to"][n][-1] for n in names) for r in mc_ok)
    early = sum(
        sum(r.metrics["squared_error_integral_to"][n][k - 1] for n in names) for r in mc_ok
    )
    share = early / total if total > 0 else float("nan")
    return {"implied": implied, "seconds": k, "share": share}


def table_3_analysis(
    tables: dict[str, Table], records: dict[str, RunRecord], paper: PaperTables
) -> dict:
    """Table 3's normalized ratios and the split of J into error and effort terms.

    For Q = q I, R = I / q, J with u is q E + U / q (E = 1/2 int |e|^2, U = 1/2 int |u|^2):
    ``paper_E_over_U`` and ``fit_error`` (largest relative misfit) come from a
    least-squares fit of that form to the paper's values, ``ours_E_over_U`` from our
    Q = R = I run; ``unit_ratio``: ours / paper at Q = R = I.
    """
    t3 = tables["table_3"]
    t3n = tables.get("table_3_normalized")
    q = np.array([row.Q for row in paper.table_3.rows])
    J_p = np.array([row.value for row in paper.table_3.rows])
    (E_p, U_p), *_ = np.linalg.lstsq(np.column_stack([q, 1.0 / q]), J_p, rcond=None)
    fit_error = float(np.max(np.abs((q * E_p + U_p / q) / J_p - 1.0)))
    unit_rows = [row for row in t3.rows if row[:2] == ["1 I", "1 I"]]
    unit = records.get(qr_name(1.0, 1.0))
    if unit is not None and unit.ok:
        share = unit.metrics["J_error_term"] / unit.metrics["J_effort_term"]
    else:
        share = float("nan")
    return {
        "ratios_u": t3n.column("ours J/J(I) (u)") if t3n else [],
        "ratios_u_bar": t3n.column("ours J/J(I) (u_bar)") if t3n else [],
        "paper_ratios": t3n.column("paper J/J(I)") if t3n else [],
        "paper_E_over_U": E_p / U_p,
        "fit_error": fit_error,
        "ours_E_over_U": share,
        "unit_ratio": unit_rows[0][4] if unit_rows else float("nan"),
        # rows with R < I, where the paper's J/J(I) and ours (with u) part ways
        "small_R": [
            (row[1], row[2], row[3]) for row in (t3n.rows if t3n else []) if _r_below_one(row[1])
        ],
    }


def _r_below_one(label: str) -> bool:
    """True for an R label "0.1 I" below 1."""
    try:
        return float(label.split()[0]) < 1.0
    except (ValueError, IndexError):
        return False


def table_4_analysis(tables: dict[str, Table]) -> dict:
    """The optimal controller's MSE relative to the robust one's, ours and the paper's."""
    t4 = tables["table_4"]
    mse = t4.column("ours MSE")
    paper_mse = t4.column("paper MSE")
    total = t4.column("ours MSE (sum)")
    return {
        "ours_relative": [m / mse[0] for m in mse[1:]],
        "paper_relative": [m / paper_mse[0] for m in paper_mse[1:]],
        "mean_larger": sum(a is not None and a > p for a, p in zip(mse, paper_mse)),
        "sum_larger": sum(a is not None and a > p for a, p in zip(total, paper_mse)),
        "rows": len(mse),
    }
