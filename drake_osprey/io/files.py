"""Writing a run to disk: figures, ``trajectory.csv``, ``summary.json``.

Files are written atomically (a temporary file in the same folder, then a rename), so an
interrupted run never leaves a half-written file that looks complete.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_load_data

__all__ = ["atomic_write", "trajectory_columns", "write_csv", "write_run", "format_summary"]


def atomic_write(path: Path, write) -> None:
    """Calls ``write(file_object)`` on a temporary file, then renames it to ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp creates 0600; give the usual file mode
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


def write_run(result, out_dir, *, figures: bool = True) -> dict:
    """Writes figures, trajectory.csv and summary.json into ``out_dir``; returns the summary."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary = result.summary()
    # The effective scenario, loadable with yaml_io.from_data(Scenario, summary["scenario"])
    # (infinite segment ends are written ".inf", as in YAML).
    summary["scenario"] = _finite_or_none(
        yaml_load_data(data=result.scenario.to_yaml()), _yaml_special
    )
    header, data = trajectory_columns(result)
    write_csv(out / "trajectory.csv", header, data)
    if figures:
        from drake_osprey.io.figures import paper_figures  # matplotlib only when drawing

        for name, fig in paper_figures(result).items():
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
    lines += [
        f"J ({summary['J_input']}, eq. 11-12 over [0, {summary['final_time']:g}] s): "
        f"{_fmt(summary['J'], '.6g')}   J with u: {_fmt(summary['J_with_u'], '.6g')}",
        f"mean squared error: {_fmt(summary['mean_squared_error'], '.6g')}",
        f"integrator: {integ['scheme']}, accuracy {integ['accuracy']:g}, "
        f"{summary['steps']} steps, {summary['derivative_evaluations']} derivative evaluations",
        f"simulation wall time: {summary['wall_time_s']:.3f} s ({summary['backend']} backend)",
    ]
    steps = summary.get("step_response") or []
    if steps:  # issue 11: per step segment of the reference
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
