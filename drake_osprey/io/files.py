"""Writing a run to disk: figures, ``trajectory.csv``, ``summary.json``, and the summary
as text.

Every file goes through :func:`~drake_osprey.io.atomic.atomic_write` and a run's folder is
published whole (:func:`~drake_osprey.io.atomic.publish_folder`): the target holds this
run or, if writing fails, the previous one, never a mix (:mod:`drake_osprey.io.atomic`
says which targets are replaced). The file-safety names of :mod:`drake_osprey.io.atomic`
(``atomic_write``, ``write_text``, ``check_output_file`` ...) are re-exported here (the
``name as name`` imports), for the code that imports them from this module.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from drake_osprey.io.atomic import RUN_FILE as RUN_FILE
from drake_osprey.io.atomic import OutputError as OutputError
from drake_osprey.io.atomic import atomic_write, check_output_dir, publish_folder, with_umask
from drake_osprey.io.atomic import check_output_file as check_output_file
from drake_osprey.io.atomic import check_study_dir as check_study_dir
from drake_osprey.io.atomic import write_text as write_text

__all__ = [
    "format_csv_rows",
    "format_summary",
    "trajectory_columns",
    "write_csv",
    "write_json",
    "write_run",
]


def trajectory_columns(result) -> tuple[list[str], np.ndarray]:
    """Header and data of ``trajectory.csv`` (see README for the columns)."""
    outputs = result.output_names
    inputs = result.input_names
    header = ["t"] + list(outputs) + [f"{n}_ref" for n in outputs] + [f"e_{n}" for n in outputs]
    header += [f"u_{n}" for n in inputs] + [f"w_hat_{n}" for n in outputs]
    header += [f"w_{n}" for n in outputs] + [f"u_star_{n}" for n in inputs]
    data = np.column_stack(
        [result.t, result.y, result.y_m, result.e, result.u, result.w_hat, result.w, result.u_star]
    )
    return header, data


#: rows formatted per ``%`` operation by :func:`format_csv_rows` (a few MB of text at most)
CSV_CHUNK_ROWS = 4096


def format_csv_rows(data, fmt: str = "%.10g") -> str:
    """The rows of ``data`` (rows x columns) as CSV text, each value formatted with ``fmt``
    (printf style), comma separated, one ``\n`` per row: the same text as
    ``np.savetxt(f, data, delimiter=",", fmt=fmt)``, made faster by one ``%`` on a whole
    chunk of Python floats instead of one per numpy row."""
    data = np.asarray(data, dtype=float)
    if data.ndim != 2:
        raise ValueError(f"data: must be a 2-D array (rows x columns), got shape {data.shape}")
    rows, columns = data.shape
    if rows == 0 or columns == 0:
        return "\n" * rows if columns == 0 else ""
    line = ",".join([fmt] * columns) + "\n"
    parts = []
    for start in range(0, rows, CSV_CHUNK_ROWS):
        chunk = data[start : start + CSV_CHUNK_ROWS]
        parts.append((line * chunk.shape[0]) % tuple(chunk.ravel().tolist()))
    return "".join(parts)


def write_csv(path: Path, header, data) -> None:
    """Writes a CSV file atomically: one header line of column names, then ``data`` (rows x
    columns) with 10 significant digits (``%.10g``, the text ``np.savetxt`` would write:
    :func:`format_csv_rows`).
    """
    text = ",".join(header) + "\n" + format_csv_rows(data)
    atomic_write(path, lambda f: f.write(text.encode()))


def _finite_or_none(value, nonfinite=lambda v: None):
    """Strict JSON: NaN and infinities (a diverged run's metrics) become null, or what
    ``nonfinite`` makes of them."""
    if isinstance(value, dict):
        return {k: _finite_or_none(v, nonfinite) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite_or_none(v, nonfinite) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return nonfinite(value)
    return value


def _yaml_special(value: float) -> str:
    """inf -> ".inf" (as YAML writes it; the strict loader reads it back as a number)."""
    return ".nan" if math.isnan(value) else (".inf" if value > 0 else "-.inf")


def write_json(path: Path, payload) -> None:
    """Writes ``payload`` as strict JSON (non-finite numbers as null), atomically."""
    text = json.dumps(_finite_or_none(payload), indent=2, allow_nan=False) + "\n"
    atomic_write(path, lambda f: f.write(text.encode()))


def write_run(
    result,
    out_dir,
    *,
    figures: bool = True,
    sample_period: float | None = None,
    figure_style: str = "panels",  # drake_osprey.io.figures.DEFAULT_FIGURE_STYLE
) -> dict:
    """Writes figures, trajectory.csv and summary.json as the folder ``out_dir`` and returns
    the summary. The folder is built in a staging folder beside it and published whole
    (module docstring): ``out_dir`` holds this run or, if writing fails, the previous one.

    ``sample_period`` (s): trajectory.csv on that uniform grid (linear interpolation of the
    step log, see ``SimulationResult.resample``) instead of at the integrator's steps; the
    summary's metrics stay those of the step log. ``figure_style``: "panels" (one panel
    per channel) or "paper" (one axis per figure, as in the paper).
    """
    from drake_osprey.io.figures import FIGURE_STYLES  # no matplotlib import

    if figure_style not in FIGURE_STYLES:
        raise ValueError(
            f"figure_style: must be one of {', '.join(FIGURE_STYLES)}, got {figure_style!r}"
        )
    out = check_output_dir(out_dir)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.staging."))
    except OSError as err:
        raise OutputError(out, err) from None
    try:
        summary = _write_run_files(result, staging, figures, sample_period, figure_style)
        os.chmod(staging, with_umask(0o777))  # mkdtemp creates 0700
        publish_folder(staging, out)
    except OSError as err:
        shutil.rmtree(staging, ignore_errors=True)
        where = out
        if isinstance(err, OutputError) and err.path.startswith(str(staging)):
            where = out / os.path.relpath(err.path, staging)  # name the target, not the stage
        raise OutputError(where, err) from None
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return summary


def _scenario_data(scenario) -> dict:
    """The scenario as plain data with sorted keys: what loading its YAML gives
    (``yaml_load_data(data=scenario.to_yaml())``), without the slow text round trip
    through pydrake's pure-Python YAML."""
    from drake_osprey.scenario.yaml_io import _plain

    def ordered(value):
        if isinstance(value, dict):
            return {key: ordered(value[key]) for key in sorted(value)}
        if isinstance(value, list):
            return [ordered(v) for v in value]
        return value

    return ordered(_plain(scenario))


def _write_run_files(
    result, out: Path, figures: bool, sample_period: float | None, figure_style: str
) -> dict:
    summary = result.summary()
    # The effective scenario, loadable with yaml_io.from_data(Scenario, summary["scenario"])
    # (infinite segment ends are written ".inf", as in YAML).
    summary["scenario"] = _finite_or_none(_scenario_data(result.scenario), _yaml_special)
    summary["trajectory_sample_period"] = sample_period
    table = result if sample_period is None else result.resample(sample_period)
    header, data = trajectory_columns(table)
    write_csv(out / "trajectory.csv", header, data)
    if figures:
        from drake_osprey.io.figures import paper_figures  # matplotlib only when drawing

        for name, fig in paper_figures(result, style=figure_style).items():
            atomic_write(out / name, lambda f, fig=fig: fig.savefig(f, format="png", dpi=120))
    write_json(out / "summary.json", summary)
    return summary


def _fmt(value, spec: str) -> str:
    return "n/a" if value is None else format(value, spec)


def format_summary(summary: dict) -> str:
    """The summary as a small text table (n/a for metrics a failed run could not give)."""
    names = list(summary["rms_error"])
    width = max(len(n) for n in names + ["output"])
    lines = [f"{'output':<{width}}  {'RMS error':>12}  {'max steady-state error':>22}"]
    for n in names:
        lines.append(
            f"{n:<{width}}  {_fmt(summary['rms_error'][n], '>12.6g')}  "
            f"{_fmt(summary['max_steady_state_error'][n], '>22.3e')}"
        )
    integ = summary["integrator"]
    window = summary.get("steady_state_window")
    if window is not None:
        lines.append(f"(max steady-state error: max |e| over the last {window:g} s)")
    lines += [
        f"J ({summary['J_input']}, eq. 11-12 over [0, {summary['final_time']:g}] s): "
        f"{_fmt(summary['J'], '.6g')}   J with u: {_fmt(summary['J_with_u'], '.6g')}",
        f"mean squared error: {_fmt(summary['mean_squared_error'], '.6g')}",
        f"integrator: {integ['scheme']}, accuracy {integ['accuracy']:g}, "
        f"{summary['steps']} steps, {summary['derivative_evaluations']} derivative evaluations",
        f"simulation wall time: {summary['wall_time_s']:.3f} s ({summary['backend']} backend)",
    ]
    steps = summary.get("step_response") or []
    if steps:  # one row per step segment of the reference
        header = f"{'step segment':<24}  {'rise time s':>11}  {'overshoot %':>11}"
        lines.append(f"{header}  {'settling 2% s':>13}")
        for entry in steps:
            label = f"{entry['output']} {entry['start']:g}-{entry['end']:g} s"
            lines.append(
                f"{label:<24}  {_fmt(entry['rise_time'], '>11.4g')}  "
                f"{_fmt(entry['overshoot'], '>11.4g')}  {_fmt(entry['settling_time'], '>13.4g')}"
            )
    if summary.get("failed"):
        lines.append(f"FAILED: {summary['failure']}")
    return "\n".join(lines)
