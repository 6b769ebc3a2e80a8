"""Figures of the tuning commands; each returns a matplotlib Figure (never shows it).

As in :mod:`drake_osprey.io.figures`: one panel per channel, each y axis with its unit,
a shared time (or evaluation) axis, and the reference command's switching times marked
(dotted vertical lines). Units of the gains, from eq. (23)-(24) (w_hat is in the units of
u, which the model does not state): K_ii in u per unit of e_i, beta_ii in u/s, Lambda_ii
in 1/s, the boundary-layer width eps in the units of e.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

__all__ = ["gain_unit", "objective_label", "plot_gains", "plot_objective_history"]

_SWITCH_STYLE = {"color": "0.45", "linestyle": ":", "linewidth": 1.0, "zorder": 1}
_EPISODE_STYLE = {"color": "0.2", "linestyle": "--", "linewidth": 0.8, "zorder": 1}


def gain_unit(gain: str, output_unit: str = "") -> str:
    """The unit of gain ``gain`` ("K", "beta", "Lambda", "width") on a channel whose
    output is in ``output_unit`` (u: the input's unit, not stated by the model)."""
    unit = output_unit or "unit of e"
    return {
        "K": f"u/({unit})",
        "beta": "u/s",
        "Lambda": "1/s",
        "width": unit,
    }[gain]


def _label(name: str) -> str:
    return name.replace("_", " ")


def plot_gains(
    log, output_names, reference=None, *, output_units=(), switching_times=(), episodes=()
) -> Figure:
    """K_ii(t) (left) and beta_ii(t) (right) of a self-tuning run, one row per channel,
    each panel with its unit (:func:`gain_unit`). ``log``: GainLog (t in s); ``reference``:
    eq. (54)'s [diag K, diag beta, diag Lambda], drawn dotted; ``switching_times`` (s) of
    the reference command, marked in grey; ``episodes``: the times (s) at which a new
    episode of ``self-tune`` started, marked dashed."""
    m = log.m
    fig = Figure(figsize=(8.4, 1.2 + 1.6 * m), layout="constrained")
    axes = fig.subplots(m, 2, sharex=True, squeeze=False)
    fig.suptitle("Self-tuning gains per channel (dotted: eq. 54)")
    t_end = float(log.t[-1]) if len(log.t) else 0.0
    for col, (symbol, values, offset) in enumerate((("K", log.K, 0), ("beta", log.beta, m))):
        for i, name in enumerate(output_names):
            ax = axes[i, col]
            ax.plot(log.t, values[:, i], "-", color=f"C{i}", label=symbol)
            if reference is not None:
                ax.axhline(reference[offset + i], color=f"C{i}", ls=":", lw=1, label="eq. (54)")
            for s in switching_times:
                if 0 < s < t_end:
                    ax.axvline(s, **_SWITCH_STYLE)
            for s in episodes:
                ax.axvline(s, **_EPISODE_STYLE)
            unit = output_units[i] if i < len(output_units) else ""
            ax.set_ylabel(
                f"{symbol} {_label(name)}\n[{gain_unit(symbol, unit)}]", fontsize="small"
            )
            ax.grid(True, alpha=0.3)
        axes[-1, col].set_xlabel("time [s]")
    handles = [axes[0, 0].plot([], [], color="C0", label="gain")[0]]
    if reference is not None:
        handles.append(axes[0, 0].plot([], [], color="C0", ls=":", label="eq. (54)")[0])
    if any(0 < s < t_end for s in switching_times):
        handles.append(axes[0, 0].plot([], [], label="switching time", **_SWITCH_STYLE)[0])
    if len(episodes):
        handles.append(axes[0, 0].plot([], [], label="new episode", **_EPISODE_STYLE)[0])
    axes[0, 0].legend(handles=handles, loc="best", fontsize="x-small")
    return fig


#: objective name -> (axis label, unit)
_OBJECTIVE_LABELS = {
    "ise": ("mean int e^T Q e dt", "Q-weighted e^2 s"),
    "J_u": ("mean J (eq. 11-12, applied u)", "as J"),
    "settling_time": ("mean settling time", "s"),
}


def objective_label(objective: str) -> str:
    """Axis label of objective ``objective`` with its unit."""
    text, unit = _OBJECTIVE_LABELS.get(objective, (objective, ""))
    return f"{text} [{unit}]" if unit else text


def plot_objective_history(
    history, objective: str = "ise", output_names=(), output_units=()
) -> Figure:
    """Top: the objective of every candidate against the evaluation count (feasible: blue;
    infeasible but finished: grey) and the best feasible so far (red). Below: one panel
    per searched gain (K, beta, Lambda, per channel when searched per channel, and the
    boundary-layer width eps), every candidate's value (feasible ones blue, the others
    green), each with its unit (:func:`gain_unit`)."""
    k = np.arange(1, len(history) + 1)
    gains = [h["gains"] for h in history]
    panels = []
    for gain in ("K", "beta", "Lambda"):
        values = np.array([g[gain] for g in gains], dtype=float) if gains else np.zeros((0, 1))
        shared = values.size == 0 or np.allclose(values, values[:, :1])
        if values.size and np.ptp(values) == 0:
            continue  # not searched
        if shared:
            panels.append((gain, "all channels", values[:, 0], ""))
        else:
            for i in range(values.shape[1]):
                name = output_names[i] if i < len(output_names) else f"channel {i}"
                unit = output_units[i] if i < len(output_units) else ""
                panels.append((gain, _label(name), values[:, i], unit))
    width = np.array([g["boundary_layer_width"] for g in gains], dtype=float)
    if width.size and np.ptp(width) > 0:
        unit = output_units[0] if len(set(output_units)) == 1 else ""
        panels.append(("width", "all channels", width, unit))
    fig = Figure(figsize=(6.4, 3.2 + 1.3 * len(panels)), layout="constrained")
    heights = [2.5] + [1.0] * len(panels)
    axes = fig.subplots(
        1 + len(panels), 1, sharex=True, squeeze=False, gridspec_kw={"height_ratios": heights}
    )[:, 0]
    ax = axes[0]
    value = np.array([h["objective"] if h["objective"] is not None else np.nan for h in history])
    feasible = np.array([h["feasible"] for h in history], dtype=bool)
    ax.plot(k[feasible], value[feasible], ".", color="tab:blue", label="feasible candidate")
    ax.plot(k[~feasible], value[~feasible], ".", color="0.6", label="infeasible candidate")
    best = np.array([h["best"] if h["best"] is not None else np.nan for h in history])
    ax.step(k, best, where="post", color="tab:red", label="best feasible so far")
    if np.any(np.isfinite(value) & (value > 0)):
        ax.set_yscale("log")
    ax.set_ylabel(objective_label(objective), fontsize="small")
    ax.set_title("Objective of every candidate (mean over the search draws)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    for ax, (gain, which, values, unit) in zip(axes[1:], panels):
        ax.plot(k, values, ".", color="tab:green")
        ax.plot(k[feasible], values[feasible], ".", color="tab:blue")
        ax.set_yscale("log")
        symbol = "eps" if gain == "width" else gain
        ax.set_ylabel(f"{symbol} ({which})\n[{gain_unit(gain, unit)}]", fontsize="small")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("evaluation")
    return fig
