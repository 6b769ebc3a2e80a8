"""The paper's Figures 1-6 from a :class:`~drake_osprey.loop.simulate.SimulationResult`.

Every function returns a matplotlib Figure and never calls ``plt.show()``.
"""

from __future__ import annotations

from matplotlib.figure import Figure

__all__ = [
    "PAPER_FIGURES",
    "plot_output",
    "plot_tracking_error",
    "plot_control_input",
    "paper_figures",
]

#: file name -> output plotted (Figures 1-4 of the paper), in the paper's order
PAPER_FIGURES = {
    "figure_1_velocity.png": "velocity",
    "figure_2_pitch_rate.png": "pitch_rate",
    "figure_3_roll_rate.png": "roll_rate",
    "figure_4_yaw_rate.png": "yaw_rate",
}


def _label(name: str) -> str:
    return name.replace("_", " ")


def plot_output(result, name: str) -> Figure:
    """Reference (dashed) and actual (solid) output ``name``, as in Figures 1-4."""
    i = result.output_names.index(name)
    unit = result.scenario.model.output_units[i] if result.scenario.model.output_units else ""
    fig = Figure(figsize=(6.4, 3.6), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(result.t, result.y[:, i], "-", color="tab:blue", label="actual")
    ax.plot(result.t, result.y_m[:, i], "--", color="tab:orange", label="reference", zorder=3)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{_label(name)} [{unit}]" if unit else _label(name))
    ax.set_title(f"The reference {_label(name)} (dashed) and the actual (solid)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    return fig


def _plot_columns(result, values, names, symbol: str, title: str) -> Figure:
    """One line per column of ``values`` against time, labelled ``symbol (name)``."""
    fig = Figure(figsize=(6.4, 3.6), layout="constrained")
    ax = fig.add_subplot()
    for i, name in enumerate(names):
        ax.plot(result.t, values[:, i], label=f"{symbol} ({_label(name)})")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(symbol)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    return fig


def plot_tracking_error(result) -> Figure:
    """The output tracking error e(t) = y - y_m, as in Figure 5."""
    return _plot_columns(
        result, result.e, result.output_names, "e", "The output tracking error e(t)"
    )


def plot_control_input(result) -> Figure:
    """The control input u(t), as in Figure 6."""
    return _plot_columns(result, result.u, result.input_names, "u", "The control input u(t)")


def paper_figures(result) -> dict[str, Figure]:
    """File name -> Figure for Figures 1-6 (outputs the model lacks are skipped)."""
    figures = {
        filename: plot_output(result, name)
        for filename, name in PAPER_FIGURES.items()
        if name in result.output_names
    }
    figures["figure_5_tracking_error.png"] = plot_tracking_error(result)
    figures["figure_6_control_input.png"] = plot_control_input(result)
    return figures
