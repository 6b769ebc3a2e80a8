"""The paper's Figures 1-6 from a :class:`~drake_osprey.result.SimulationResult`.

Two styles (``--figure-style`` of ``simulate`` and ``reproduce``):

- ``"panels"`` (default): one panel per channel, each with its own y axis and unit, a
  shared time axis, and the reference command's switching times marked (dotted vertical
  lines). Figures 1-4 have one channel each (reference dashed, actual solid); Figure 5 has
  one panel per output error, |e| on a log axis (8 decades), Figure 6 one per input.
- ``"paper"``: the paper's layout, every channel of a figure on one axis.

Every function returns a matplotlib Figure and never calls ``plt.show()``; matplotlib is
imported only when a figure is drawn, so the command line can read :data:`FIGURE_STYLES`
cheaply. Input units
are not part of the model (the paper does not state them), so Figure 6's panels are
labelled with the input's name only.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "DEFAULT_FIGURE_STYLE",
    "FIGURE_STYLES",
    "PAPER_FIGURES",
    "plot_output",
    "plot_tracking_error",
    "plot_control_input",
    "paper_figures",
    "switching_times",
]

#: the layouts paper_figures draws: one panel per channel, or the paper's single axis
FIGURE_STYLES = ("panels", "paper")
#: the default layout: one panel per channel with its unit, switching times marked
DEFAULT_FIGURE_STYLE = "panels"

#: file name -> output plotted (Figures 1-4 of the paper), in the paper's order
PAPER_FIGURES = {
    "figure_1_velocity.png": "velocity",
    "figure_2_pitch_rate.png": "pitch_rate",
    "figure_3_roll_rate.png": "roll_rate",
    "figure_4_yaw_rate.png": "yaw_rate",
}

_SWITCH_STYLE = {"color": "0.45", "linestyle": ":", "linewidth": 1.0, "zorder": 1}


def _label(name: str) -> str:
    return name.replace("_", " ")


def _check_style(style: str) -> str:
    if style not in FIGURE_STYLES:
        raise ValueError(f"figure_style: must be one of {', '.join(FIGURE_STYLES)}, got {style!r}")
    return style


def _output_unit(result, i: int) -> str:
    units = result.scenario.model.output_units
    return units[i] if units else ""


def _with_unit(text: str, unit: str) -> str:
    return f"{text} [{unit}]" if unit else text


def switching_times(result) -> tuple[float, ...]:
    """The reference command's switching times (s) inside the run's time span."""
    if len(result.t) == 0:
        return ()
    t0, t1 = float(result.t[0]), float(result.t[-1])
    return tuple(s for s in result.scenario.reference_command.switching_times() if t0 < s < t1)


def _mark_switches(ax, times, label: bool) -> None:
    for k, s in enumerate(times):
        ax.axvline(s, label="switching time" if label and k == 0 else None, **_SWITCH_STYLE)


def _figure(**kwargs) -> Figure:
    from matplotlib.figure import Figure  # matplotlib only when drawing (a slow import)

    return Figure(**kwargs)


def _panels(count: int, title: str) -> tuple[Figure, list]:
    """A figure of ``count`` stacked panels sharing the time axis."""
    fig = _figure(figsize=(6.4, 1.2 + 1.5 * count), layout="constrained")
    axes = fig.subplots(count, 1, sharex=True, squeeze=False)[:, 0].tolist()
    fig.suptitle(title)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    return fig, axes


def plot_output(result, name: str, style: str = DEFAULT_FIGURE_STYLE) -> Figure:
    """Reference (dashed) and actual (solid) output ``name``, as in Figures 1-4.

    ``style`` "panels" also marks the switching times; "paper" is the paper's plain axis.
    Time in s, the output in its unit (``model.output_units``).
    """
    _check_style(style)
    i = result.output_names.index(name)
    unit = _output_unit(result, i)
    fig = _figure(figsize=(6.4, 3.6), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(result.t, result.y[:, i], "-", color="tab:blue", label="actual")
    ax.plot(result.t, result.y_m[:, i], "--", color="tab:orange", label="reference", zorder=3)
    if style == "panels":
        _mark_switches(ax, switching_times(result), label=True)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(_with_unit(_label(name), unit))
    ax.set_title(f"The reference {_label(name)} (dashed) and the actual (solid)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    return fig


def _plot_columns_paper(result, values, names, symbol: str, title: str) -> Figure:
    """The paper's style: one line per column of ``values`` on one axis."""
    fig = _figure(figsize=(6.4, 3.6), layout="constrained")
    ax = fig.add_subplot()
    for i, name in enumerate(names):
        ax.plot(result.t, values[:, i], label=f"{symbol} ({_label(name)})")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(symbol)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    return fig


#: the decades below its largest |e| that Figure 5's log panel shows
ERROR_DECADES = 8


def _plot_columns_panels(
    result, values, names, units, symbol: str, title: str, magnitude: bool = False
) -> Figure:
    """One panel per column of ``values``, each with its unit, switching times marked.

    ``magnitude``: |value| on a logarithmic y axis spanning ERROR_DECADES below the panel's
    largest magnitude (smaller values drawn at that floor), so errors decades below the
    initial one are visible, at their size, without a sign that flips at 1e-9 looking like
    a full-scale band.
    """
    fig, axes = _panels(len(names), title)
    times = switching_times(result)
    for i, (ax, name) in enumerate(zip(axes, names)):
        column = values[:, i]
        peak = float(abs(column).max()) if len(values) else 0.0
        label = f"{symbol} {_label(name)}"
        if magnitude and peak > 0:
            floor = peak * 10.0**-ERROR_DECADES
            ax.semilogy(result.t, np.maximum(abs(column), floor), "-", color=f"C{i}")
            ax.set_ylim(floor, 2.0 * peak)
            label = f"|{label}|"
        else:
            ax.plot(result.t, column, "-", color=f"C{i}")
        _mark_switches(ax, times, label=False)
        ax.set_ylabel(_with_unit(label, units[i]), fontsize="small")
    if times:
        axes[0].plot([], [], label="switching time", **_SWITCH_STYLE)
        axes[0].legend(loc="upper right", fontsize="small")
    return fig


def plot_tracking_error(result, style: str = DEFAULT_FIGURE_STYLE) -> Figure:
    """The output tracking error e(t) = y - y_m (output units), as in Figure 5.

    "panels": one panel per output, |e_i(t)| on a log axis over ERROR_DECADES decades (the
    transient's 1 m/s and the steady-state errors of 1e-9 to 1e-5 on one panel, each at its
    size); "paper": e(t) on one linear axis.
    """
    title = "The output tracking error e(t)"
    if _check_style(style) == "paper":
        return _plot_columns_paper(result, result.e, result.output_names, "e", title)
    units = [_output_unit(result, i) for i in range(len(result.output_names))]
    title = "The size of the output tracking error, |e(t)| (log scale)"
    return _plot_columns_panels(
        result, result.e, result.output_names, units, "e", title, magnitude=True
    )


def plot_control_input(result, style: str = DEFAULT_FIGURE_STYLE) -> Figure:
    """The control input u(t), as in Figure 6 (the model's input units, not stated)."""
    title = "The control input u(t)"
    if _check_style(style) == "paper":
        return _plot_columns_paper(result, result.u, result.input_names, "u", title)
    units = [""] * len(result.input_names)
    return _plot_columns_panels(result, result.u, result.input_names, units, "u", title)


def paper_figures(result, style: str = DEFAULT_FIGURE_STYLE) -> dict[str, Figure]:
    """File name -> Figure for Figures 1-6 (outputs the model lacks are skipped).

    ``style``: "panels" (one panel per channel, switching times marked) or "paper".
    """
    _check_style(style)
    figures = {
        filename: plot_output(result, name, style)
        for filename, name in PAPER_FIGURES.items()
        if name in result.output_names
    }
    figures["figure_5_tracking_error.png"] = plot_tracking_error(result, style)
    figures["figure_6_control_input.png"] = plot_control_input(result, style)
    return figures
