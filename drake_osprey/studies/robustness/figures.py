"""Metric curves of the robustness study (matplotlib imported only here)."""

from __future__ import annotations

import numpy as np

from drake_osprey.studies.robustness.parameters import IMPERFECTIONS


def curves_figure(rows, point_runs):
    """Worst max |e_i| over the window (over draws and outputs) against each magnitude,
    one panel per imperfection, one line per controller; failed runs drawn at the top."""
    from matplotlib.figure import Figure

    from drake_osprey.studies.robustness.study import worst_tail

    names = list(dict.fromkeys(r["imperfection"] for r in rows))
    figure = Figure(figsize=(4.0 * len(names), 3.2), layout="constrained")
    axes = figure.subplots(1, len(names), squeeze=False)[0]
    for ax, name in zip(axes, names):
        for r in rows:
            if r["imperfection"] != name:
                continue
            key = (r["controller"], name)
            values = sorted(r["evaluated"])
            worst = [worst_tail(point_runs[(key, v)]) for v in values]
            worst = [w if np.isfinite(w) else 1e3 for w in worst]
            ax.plot(values, worst, "o-", label=r["controller"])
        ax.axhline(1e-3, color="k", lw=0.8, ls="--")
        ax.set_yscale("log")
        if IMPERFECTIONS[name][2]:
            ax.set_xscale("log")
        ax.set_xlabel(f"{name} ({IMPERFECTIONS[name][3]})")
        ax.set_ylabel("worst max |e| last window")
        ax.legend(fontsize=7)
    return figure
