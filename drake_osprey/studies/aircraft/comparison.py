"""The comparison of the linearized and the nonlinear 6-DOF Aerosonde under one reference
command: :func:`run_comparison` and :func:`write_comparison`.

Cases: (a) the linearization (``plant.kind: linear``), (b) the 6-DOF aircraft in still air,
(c) with the 1-cos gust of eq. (51) along the flight path, (d) with moderate Dryden
turbulence, (e) case (b) with ideal actuators (no lag, no limits); each for the robust
optimal controller and the LQR baseline designed on the linearization. Per run: RMS and
steady-state error per output, peak deviation from trim and peak rate of each input, time
at a deflection limit, and whether it completed. Envelope rows on the nonlinear plant: the
Dryden levels each controller completes, and by bisection the minimum sample rate, the
maximum true input delay (sampled and continuous controller) and the maximum turbulence
intensity (a continuous factor on the
moderate Dryden sigmas) (:mod:`drake_osprey.studies.aircraft.envelope`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from drake_osprey.scenario import Scenario, load_scenario

__all__ = [
    "CASES",
    "CONTROLLERS",
    "COMPARISON_FILES",
    "CaseResult",
    "check_comparison_dir",
    "comparison_figure",
    "comparison_markdown",
    "envelope_markdown",
    "envelope_rows",
    "run_case",
    "run_comparison",
    "turbulence_envelope",
    "write_comparison",
]

#: case name -> the overrides of the shipped 6-DOF scenario
CASES = {
    "a_linearized": ("plant.kind=linear",),
    "b_nonlinear": (),
    "c_nonlinear_1_cos_gust": ("gust.enabled=true",),
    "d_nonlinear_moderate_dryden": ("plant.turbulence=moderate",),
    # (b) with ideal actuators: what the actuators' lag and limits cost
    "e_nonlinear_ideal_actuators": ("plant.actuator_limits=false",),
}
CONTROLLERS = ("robust_optimal", "lqr")
#: a deflection within this of a limit counts as saturated (rad; throttle fraction)
AT_LIMIT = 1e-3


class CaseResult(NamedTuple):
    """One run's numbers (``failure``: the message of a run that stopped, else None) and its
    result (for figures)."""

    case: str
    controller: str
    rms: dict
    steady_state: dict
    peak_input: dict
    peak_rate: dict
    saturated_time: dict
    failure: str | None
    end_time: float
    result: object


def _scenario(base_file: str, overrides, controller: str, final_time) -> Scenario:
    scenario = load_scenario(base_file, overrides=(*overrides, f"controller.kind={controller}"))
    if final_time is not None:
        scenario = scenario.shortened(final_time)
    return scenario


def _measure(case: str, controller: str, result, failure) -> CaseResult:
    from drake_osprey.aircraft.parameters import aerosonde
    from drake_osprey.loop.sixdof import trim_of

    scenario = result.scenario
    trim = trim_of(scenario)
    names = result.input_names
    u = result.u if scenario.plant.is_6dof else result.u + trim.inputs  # applied, absolute
    t = result.t
    limits = aerosonde().actuator_limits
    dt = np.diff(t)
    rate = np.abs(np.diff(u, axis=0)) / np.maximum(dt, 1e-12)[:, None] if t.size > 1 else u * 0
    at_limit = (u <= np.array(limits.lower) + AT_LIMIT) | (u >= np.array(limits.upper) - AT_LIMIT)
    saturated = (at_limit[:-1] * dt[:, None]).sum(axis=0) if t.size > 1 else np.zeros(len(names))
    return CaseResult(
        case,
        controller,
        result.rms_error(),
        result.max_steady_state_error(),
        {n: float(np.max(np.abs(u[:, i] - trim.inputs[i]))) for i, n in enumerate(names)},
        {n: float(rate[:, i].max()) if rate.size else 0.0 for i, n in enumerate(names)},
        {n: float(saturated[i]) for i, n in enumerate(names)},
        failure,
        float(t[-1]) if t.size else 0.0,
        result,
    )


def run_case(base_file: str, case: str, controller: str, final_time=None) -> CaseResult:
    """One case of :data:`CASES` with ``controller`` to ``final_time`` s (None: the
    scenario's); a failed run is measured up to its stop."""
    from drake_osprey.simulation import SimulationError, simulate

    scenario = _scenario(base_file, CASES[case], controller, final_time)
    try:
        result, failure = simulate(scenario), None
    except SimulationError as err:
        result, failure = err.result, str(err)
    return _measure(case, controller, result, failure)


def run_comparison(base_file: str, final_time=None, progress=print) -> list[CaseResult]:
    """Every case for every controller, each to ``final_time`` s (None: the scenario's)."""
    rows = []
    for case in CASES:
        for controller in CONTROLLERS:
            progress(f"{case} / {controller}")
            rows.append(run_case(base_file, case, controller, final_time))
    return rows


def turbulence_envelope(base_file: str, final_time=None, progress=print) -> dict:
    """Controller -> {level: (completed, RMS of each output in output units, end time s)}
    for light, moderate, severe, each run to ``final_time`` s (None: the scenario's)."""
    from drake_osprey.aircraft.dryden import DRYDEN_LEVELS
    from drake_osprey.simulation import SimulationError, simulate

    table = {}
    for controller in CONTROLLERS:
        table[controller] = {}
        for level in DRYDEN_LEVELS:
            progress(f"Dryden {level} / {controller}")
            scenario = _scenario(base_file, (f"plant.turbulence={level}",), controller, final_time)
            try:
                result, ok = simulate(scenario), True
            except SimulationError as err:
                result, ok = err.result, False
            table[controller][level] = (ok, result.rms_error(), float(result.t[-1]))
    return table


def _fmt(value) -> str:
    return "n/a" if value is None else f"{value:.3g}"


def comparison_markdown(rows, envelope) -> str:
    """The tables of the docs page (one per metric group)."""
    outputs = list(rows[0].rms)
    inputs = list(rows[0].peak_input)
    lines = ["| case | controller | completed | " + " | ".join(f"RMS {o}" for o in outputs)]
    lines[0] += " | " + " | ".join(f"ss {o}" for o in outputs) + " |"
    lines.append("|" + "---|" * (3 + 2 * len(outputs)))
    for r in rows:
        done = "yes" if r.failure is None else f"no (stopped at {r.end_time:.3g} s)"
        cells = [r.case, r.controller, done]
        cells += [_fmt(r.rms[o]) for o in outputs] + [_fmt(r.steady_state[o]) for o in outputs]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "| case | controller | " + " | ".join(f"peak {i}" for i in inputs)]
    lines[-1] += " | " + " | ".join(f"max rate {i}" for i in inputs)
    lines[-1] += " | " + " | ".join(f"at limit {i} (s)" for i in inputs) + " |"
    lines.append("|" + "---|" * (2 + 3 * len(inputs)))
    for r in rows:
        cells = [r.case, r.controller]
        cells += [_fmt(r.peak_input[i]) for i in inputs] + [_fmt(r.peak_rate[i]) for i in inputs]
        cells += [_fmt(r.saturated_time[i]) for i in inputs]
        lines.append("| " + " | ".join(cells) + " |")
    lines += [
        "",
        "| controller | Dryden level | completed | "
        + " | ".join(f"RMS {o}" for o in outputs)
        + " |",
    ]
    lines.append("|" + "---|" * (3 + len(outputs)))
    for controller, levels in envelope.items():
        for level, (ok, rms, end) in levels.items():
            done = "yes" if ok else f"no (stopped at {end:.3g} s)"
            cells = [controller, level, done] + [_fmt(rms[o]) for o in outputs]
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def comparison_figure(rows):
    """Figure: each output of the robust optimal controller's runs over time, one line per
    case, with the reference (dashed)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    robust = [r for r in rows if r.controller == "robust_optimal"]
    first = robust[0].result
    fig = Figure(figsize=(9, 8), layout="constrained")
    axes = fig.subplots(len(first.output_names), 1, sharex=True)
    units = first.scenario.model.output_units
    for i, (ax, name) in enumerate(zip(axes, first.output_names)):
        ax.plot(first.t, first.y_m[:, i], "k--", linewidth=1, label="reference")
        for r in robust:
            ax.plot(r.result.t, r.result.y[:, i], linewidth=1, label=r.case)
        ax.set_ylabel(f"{name} [{units[i]}]")
    axes[0].legend(fontsize=7, ncol=3)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("robust optimal controller: deviations from trim, linear vs 6-DOF")
    return fig


def envelope_markdown(rows) -> str:
    """The envelope rows (:mod:`drake_osprey.studies.aircraft.envelope`) as a table."""

    def value(v, unit):
        return "none in range" if v is None else f"{v:.4g} {unit}".rstrip()

    lines = ["| controller | quantity | holds at | fails at | runs |", "|---|---|---|---|---|"]
    for r in rows:
        cells = [r.controller, r.quantity, value(r.passing, r.unit), value(r.failing, r.unit)]
        lines.append("| " + " | ".join([*cells, str(r.runs)]) + " |")
    return "\n".join(lines) + "\n"


def envelope_rows(base_file: str, progress=print) -> list:
    """The minimum sample rate, maximum input delay (sampled at 200 Hz; continuous with a
    transport delay) and maximum turbulence intensity rows for every controller."""
    from drake_osprey.studies.aircraft.envelope import (
        input_delay_row,
        sample_rate_row,
        transport_delay_row,
        turbulence_intensity_row,
    )

    rows = []
    for controller in CONTROLLERS:
        rows.append(sample_rate_row(base_file, controller, progress=progress))
        rows.append(input_delay_row(base_file, controller, progress=progress))
        rows.append(transport_delay_row(base_file, controller, progress=progress))
        rows.append(turbulence_intensity_row(base_file, controller, progress=progress))
    return rows


#: the files of a comparison folder; an existing --out must hold only these
COMPARISON_FILES = ("comparison.md", "comparison.csv", "outputs.png")


def check_comparison_dir(out_dir):
    """Raises ValueError unless ``out_dir`` does not exist or is a real folder (not a
    symlink) holding only regular :data:`COMPARISON_FILES` (a previous comparison, which is
    replaced whole); returns it as a Path."""
    import os
    from pathlib import Path

    out = Path(out_dir)
    if not os.path.lexists(out):
        return out
    if out.is_symlink() or not out.is_dir():
        raise ValueError(f"--out {out}: exists and is not a folder")
    for entry in os.scandir(out):
        if entry.name not in COMPARISON_FILES or not entry.is_file(follow_symlinks=False):
            raise ValueError(
                f"--out {out}: holds {entry.name!r}, which is not a file of a comparison; "
                "only a folder holding a previous comparison (or nothing) is replaced"
            )
    return out


def _write_csv(path, rows) -> None:
    import csv

    fields = ["case", "controller", "failure", "end_time"]
    keys = [(group, k) for group in ("rms", "steady_state") for k in rows[0].rms]
    keys += [
        (group, k)
        for group in ("peak_input", "peak_rate", "saturated_time")
        for k in rows[0].peak_input
    ]
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(fields + [f"{g}_{k}" for g, k in keys])
        for r in rows:
            d = r._asdict()
            writer.writerow([d[x] for x in fields] + [d[g][k] for g, k in keys])


def write_comparison(
    out_dir, base_file: str, final_time=None, progress=print, envelope: bool = True
) -> str:
    """Runs the comparison to ``final_time`` s (None: the scenario's; and with ``envelope``
    the sample-rate, delay and turbulence-intensity rows) and writes
    :data:`COMPARISON_FILES` (the tables, one CSV row per run, the figure) as the folder
    ``out_dir``: built in a staging folder beside it and moved into place whole, replacing
    a previous comparison there
    (:func:`check_comparison_dir`, checked before anything runs); returns the tables' text."""
    import os
    import shutil
    import tempfile

    from drake_osprey.io.atomic import with_umask

    out = check_comparison_dir(out_dir)
    rows = run_comparison(base_file, final_time, progress)
    turbulence = turbulence_envelope(base_file, final_time, progress)
    text = comparison_markdown(rows, turbulence)
    if envelope:
        text += "\n" + envelope_markdown(envelope_rows(base_file, progress))
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.staging.")
    try:
        with open(os.path.join(staging, "comparison.md"), "w", encoding="utf-8") as f:
            f.write(text)
        _write_csv(os.path.join(staging, "comparison.csv"), rows)
        comparison_figure(rows).savefig(os.path.join(staging, "outputs.png"), dpi=110)
        for name in os.listdir(staging):
            os.chmod(os.path.join(staging, name), with_umask(0o666))
        os.chmod(staging, with_umask(0o777))
        check_comparison_dir(out)  # still ours after the runs
        old = None
        if os.path.lexists(out):
            old = tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.old.")
            os.rename(out, os.path.join(old, "previous"))
        os.rename(staging, out)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return text
