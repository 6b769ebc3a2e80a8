"""Figures of the tuning commands; each returns a matplotlib Figure (never shows it)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

__all__ = ["plot_gains", "plot_objective_history"]


def plot_gains(log, output_names, reference=None) -> Figure:
    """K_i(t) and beta_i(t) of a self-tuning run (``log``: GainLog); ``reference``: eq.
    (54)'s [diag K, diag beta, diag Lambda] drawn dotted."""
    fig = Figure(figsize=(6.4, 5.6), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    for ax, values, symbol, offset in (
        (axes[0], log.K, "K", 0),
        (axes[1], log.beta, "beta", log.m),
    ):
        for i, name in enumerate(output_names):
            (line,) = ax.plot(log.t, values[:, i], label=f"{symbol} ({name.replace('_', ' ')})")
            if reference is not None:
                ax.axhline(reference[offset + i], color=line.get_color(), ls=":", lw=1)
        ax.set_ylabel(f"{symbol}_ii")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small")
    axes[0].set_title("Self-tuning gains (dotted: eq. 54)")
    axes[1].set_xlabel("time [s]")
    return fig


def plot_objective_history(history) -> Figure:
    """Objective of every candidate (dots; infeasible in grey) and the best so far."""
    fig = Figure(figsize=(6.4, 3.6), layout="constrained")
    ax = fig.add_subplot()
    k = np.arange(1, len(history) + 1)
    value = np.array([h["objective"] if h["objective"] is not None else np.nan for h in history])
    feasible = np.array([h["feasible"] for h in history], dtype=bool)
    ax.plot(k[feasible], value[feasible], ".", color="tab:blue", label="feasible candidate")
    ax.plot(k[~feasible], value[~feasible], ".", color="0.6", label="infeasible candidate")
    best = np.array([h["best"] if h["best"] is not None else np.nan for h in history])
    ax.step(k, best, where="post", color="tab:red", label="best feasible so far")
    ax.set_yscale("log")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("objective (mean over search draws)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    return fig
