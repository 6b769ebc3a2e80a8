"""Figures of the robustness study (matplotlib imported only here).

Following :mod:`drake_osprey.io.figures`: one panel per output channel, each with its own
y axis and unit; every function returns a Figure and never calls ``plt.show()``. The
study's runs have no time axis (each point is a whole run), so there are no switching
times to mark; the specification's thresholds are drawn instead (dashed).
"""

from __future__ import annotations

import numpy as np

from drake_osprey.studies.robustness.parameters import IMPERFECTIONS

__all__ = ["curves_figure", "map_figure"]

#: where a run that did not finish is drawn on the curves (above every threshold)
FAILED_MARK = 1e3
#: the maps' titles
MAP_TITLES = {
    "noise_saturation": "sensor noise x saturation",
    "sample_rate_delay": "sample rate x input delay",
}


def _channels():
    from drake_osprey.scenario import paper_scenario

    model = paper_scenario().model
    names = model.output_names or tuple(f"y{i + 1}" for i in range(model.m))
    units = model.output_units or ("",) * model.m
    return names, units


def _per_input(base) -> str:
    """``base`` per input, by the paper model's input names ("elevator 1, thrust 100")."""
    from drake_osprey.scenario import paper_scenario

    model = paper_scenario().model
    inputs = model.input_names or tuple(f"u{i + 1}" for i in range(model.m))
    return ", ".join(f"{n} {v:g}" for n, v in zip(inputs, base))


def axis(name: str, output_unit: str | None = None) -> tuple[str, float, str]:
    """How imperfection ``name`` is drawn on an axis: (label with its physical unit, the
    factor from the study's magnitude to the plotted value, a note with the per-channel
    scales for the legend, "" when there is none). ``output_unit``: the unit of the output
    a curves panel shows (noise is drawn in it); None on a map, which spans every output."""
    from drake_osprey.scenario import paper_scenario
    from drake_osprey.studies.robustness.parameters import RATE_BASE, SATURATION_BASE

    if name == "noise":
        if output_unit is not None:
            return f"noise std on this output [{output_unit}]", 1.0, ""
        units = " or ".join(dict.fromkeys(_channels()[1]))
        return (
            f"noise std [{units}: each output's unit]",
            1.0,
            "noise: the same std on every output",
        )
    if name == "saturation":
        note = f"|u_i| <= s L_i, L = {_per_input(SATURATION_BASE)} [input units]"
        return "saturation scale s [-]", 1.0, note
    if name == "rate_limit":
        note = f"|du_i/dt| <= r R_i, R = {_per_input(RATE_BASE)} [input units/s]"
        return "rate-limit scale r [-]", 1.0, note
    if name == "gust_factor":
        u_ds = paper_scenario().gust.design_gust_velocity
        note = f"the gust factor times the paper's U_ds = {u_ds:g} m/s"
        return "design gust velocity U_ds [m/s]", u_ds, note
    if name == "parameter_uncertainty":
        return "parameter uncertainty p [-]", 1.0, "every A, B entry times U[1 - p, 1 + p]"
    if name == "delay_samples":
        return "input delay [samples at f_s]", 1.0, ""
    labels = {
        "sample_rate": "controller sample rate",
        "input_delay": "input delay",
        "actuator_lag": "actuator time constant",
    }
    return f"{labels.get(name, name.replace('_', ' '))} [{IMPERFECTIONS[name][3]}]", 1.0, ""


def _worst(runs, key: str, i: int, nominal_runs=None) -> float:
    """max over ``runs`` (draws) of metric ``key`` of output i (divided by the same draw's
    nominal value when given); FAILED_MARK when a run did not finish."""
    values = []
    for k, r in enumerate(runs):
        v = r.metrics.get(key, [None] * (i + 1))[i] if r.ok else None
        if v is None:
            values.append(FAILED_MARK)
            continue
        if nominal_runs is not None:
            v = v / nominal_runs[k].metrics[key][i]
        values.append(v)
    return float(max(values))


def curves_figure(name: str, rows, point_runs, nominal, p):
    """Imperfection ``name``: the worst over draws of max |e_i| over the specification's
    window (top row, output units) and of RMS_i / nominal RMS_i (bottom row) against the
    magnitude, one column per output, one line per controller; runs that did not finish
    drawn at FAILED_MARK; the specification's limits dashed."""
    from matplotlib.figure import Figure

    names, units = _channels()
    m = len(names)
    spec = p.specification
    figure = Figure(figsize=(3.2 * m, 5.4), layout="constrained")
    axes = figure.subplots(2, m, squeeze=False)
    log = IMPERFECTIONS[name][2]
    for r in rows:
        if r["imperfection"] != name:
            continue
        c = r["controller"]
        values = sorted(r["evaluated"])
        runs = [point_runs[((c, name), v)] for v in values]
        nominal_runs = [nominal[f"nominal__{c}__d{k}"] for k in range(p.draws)]
        for i in range(m):
            tail = [_worst(rs, "max_tail", i) for rs in runs]
            ratio = [_worst(rs, "rms", i, nominal_runs) for rs in runs]
            scale = axis(name, units[i])[1]
            axes[0, i].plot([scale * v for v in values], tail, "o-", label=c)
            axes[1, i].plot([scale * v for v in values], ratio, "o-", label=c)
    for i in range(m):
        top, bottom = axes[0, i], axes[1, i]
        label, _, note = axis(name, units[i])
        top.axhline(spec.max_error, color="k", lw=0.8, ls="--", label="specification")
        bottom.axhline(spec.rms_factor, color="k", lw=0.8, ls="--", label="specification")
        top.set_title(names[i].replace("_", " "))
        top.set_ylabel(f"max |e| over the last {spec.window:g} s [{units[i]}]")
        bottom.set_ylabel("RMS / nominal RMS [-]")
        top.set_yscale("log")
        for ax in (top, bottom):
            if log:
                ax.set_xscale("log")
            ax.set_xlabel(label)
            ax.grid(True, which="major", alpha=0.3)
        if i == 0:
            if note:
                top.plot([], [], " ", label=note)
            top.plot([], [], "x", color="0.4", label=f"a failed run: drawn at {FAILED_MARK:g}")
            top.legend(fontsize=6)
    title = name.replace("_", " ")
    figure.suptitle(f"{title}: the worst of {p.draws} initial states at each magnitude")
    return figure


def map_figure(name: str, grid, cells, p):
    """Heat map ``name``, one panel per controller: colour log10 of the worst max |e_i|
    over the window (over draws and outputs; a run that did not finish is the top colour),
    each cell marked pass / FAIL against the specification (and, for delays in samples,
    the delay in ms)."""
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure

    controllers = list(dict.fromkeys(c["controller"] for c in cells))
    nx, ny = len(grid.x_values), len(grid.y_values)
    figure = Figure(figsize=(max(8.0, 1.1 * nx * len(controllers) + 2.5), 0.7 * ny + 1.8))
    figure.set_layout_engine("constrained")
    axes = figure.subplots(1, len(controllers), squeeze=False)[0]
    norm = Normalize(vmin=-7.0, vmax=1.0)
    image = None
    for ax, c in zip(axes, controllers):
        values = np.full((ny, nx), np.nan)
        for cell in cells:
            if cell["controller"] != c:
                continue
            i, j = grid.y_values.index(cell["y"]), grid.x_values.index(cell["x"])
            worst = cell["worst_max_tail"]
            values[i, j] = np.log10(min(worst, 10.0)) if np.isfinite(worst) else 1.0
            text = "pass" if cell["passed"] else "FAIL"
            if grid.y == "delay_samples":
                text += f"\n{1e3 * cell['y'] / cell['x']:.3g} ms"
            ax.text(j, i, text, ha="center", va="center", fontsize=7)
        image = ax.imshow(values, cmap="viridis", norm=norm, origin="lower", aspect="auto")
        (x_label, x_scale, _), (y_label, y_scale, _) = axis(grid.x), axis(grid.y)
        ax.set_xticks(range(nx), [f"{x_scale * v:g}" for v in grid.x_values])
        ax.set_yticks(range(ny), [f"{y_scale * v:g}" for v in grid.y_values])
        ax.set_xlabel(x_label, fontsize=8)
        ax.set_ylabel(y_label, fontsize=8)
        ax.set_title(c)
    figure.colorbar(
        image,
        ax=list(axes),
        label=f"log10 worst max |e|, last {p.specification.window:g} s",
    )
    spec = p.specification
    notes = [n for n in (axis(grid.x)[2], axis(grid.y)[2]) if n]
    title = MAP_TITLES.get(name, name.replace("_", " "))
    figure.suptitle(
        f"{title}\npass: each of its {p.map_draws} initial states keeps max |e| <= "
        f"{spec.max_error:g} over the last {spec.window:g} s and RMS <= "
        f"{spec.rms_factor:g} x nominal" + "".join(f"\n{n}" for n in notes),
        fontsize=8,
    )
    return figure
