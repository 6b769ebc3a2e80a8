"""Writing a run to disk: figures, ``trajectory.csv``, ``summary.json``.

Files are written atomically (a temporary file in the same folder, then a rename), so an
interrupted run never leaves a half-written file that looks complete.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_load_data

from drake_osprey.plotting import paper_figures

__all__ = ["atomic_write", "trajectory_columns", "write_csv", "write_run", "format_summary"]


def atomic_write(path: Path, write) -> None:
    """Calls ``write(file_object)`` on a temporary file, then renames it to ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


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


def write_csv(path: Path, header, data) -> None:
    def write(f):
        f.write((",".join(header) + "\n").encode())
        np.savetxt(f, data, delimiter=",", fmt="%.10g")

    atomic_write(path, write)


def write_json(path: Path, payload) -> None:
    atomic_write(path, lambda f: f.write((json.dumps(payload, indent=2) + "\n").encode()))


def write_run(result, out_dir, *, figures: bool = True) -> dict:
    """Writes figures, trajectory.csv and summary.json into ``out_dir``; returns the summary."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary = result.summary()
    summary["scenario"] = yaml_load_data(data=result.scenario.to_yaml())
    header, data = trajectory_columns(result)
    write_csv(out / "trajectory.csv", header, data)
    if figures:
        for name, fig in paper_figures(result).items():
            atomic_write(out / name, lambda f, fig=fig: fig.savefig(f, format="png", dpi=120))
    write_json(out / "summary.json", summary)
    return summary


def format_summary(summary: dict) -> str:
    """The summary as a small text table."""
    names = list(summary["rms_error"])
    width = max(len(n) for n in names + ["output"])
    lines = [f"{'output':<{width}}  {'RMS error':>12}  {'max steady-state error':>22}"]
    for n in names:
        lines.append(
            f"{n:<{width}}  {summary['rms_error'][n]:>12.6g}  "
            f"{summary['max_steady_state_error'][n]:>22.3e}"
        )
    integ = summary["integrator"]
    lines += [
        f"J ({summary['J_input']}, eq. 11-12 over [0, {summary['final_time']:g}] s): "
        f"{summary['J']:.6g}   J with u: {summary['J_with_u']:.6g}",
        f"mean squared error: {summary['mean_squared_error']:.6g}",
        f"integrator: {integ['scheme']}, accuracy {integ['accuracy']:g}, "
        f"{summary['steps']} steps, {summary['derivative_evaluations']} derivative evaluations",
        f"simulation wall time: {summary['wall_time_s']:.3f} s ({summary['backend']} backend)",
    ]
    if summary.get("failed"):
        lines.append(f"FAILED: {summary['failure']}")
    return "\n".join(lines)
