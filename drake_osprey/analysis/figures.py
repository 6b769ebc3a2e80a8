"""Bode and Nyquist figures of the loop-at-a-time transfers, margins marked.

One panel (column) per loop: :func:`bode_figure` draws |L_i(jw)| [dB] and angle L_i(jw)
[deg] against w [rad/s], with the gain crossover and its phase margin and the phase
crossover and its gain margin marked; :func:`nyquist_figure` draws L_i(jw) near the
critical point -1 with the unit circle and the phase-margin point. Both return a
``matplotlib.figure.Figure`` (never shown); matplotlib is imported only here.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure

from drake_osprey.analysis.linearization import LinearModel
from drake_osprey.analysis.margins import (
    DEFAULT_FREQUENCIES,
    frequency_response,
    loop_of_channel,
    siso_margins,
)

__all__ = ["bode_figure", "nyquist_figure"]

_BREAKS = {"plant_input": "plant input", "plant_output": "plant output"}


def _title(model: LinearModel, what: str) -> str:
    return (
        f"{what}: {model.kind}, loop at a time at the {_BREAKS[model.break_at]}, "
        f"t = {model.time:g} s"
    )


def bode_figure(model: LinearModel, omega=None) -> Figure:
    """Bode magnitude and phase of every channel's loop of ``model`` (one column each)."""
    omega = DEFAULT_FREQUENCIES if omega is None else np.asarray(omega, dtype=float)
    count = len(model.channels)
    fig = Figure(figsize=(3.4 * count, 5.6), layout="constrained")
    axes = fig.subplots(2, count, sharex=True, squeeze=False)
    for i, channel in enumerate(model.channels):
        L = loop_of_channel(model, i)
        response = frequency_response(L)(omega)
        margins = siso_margins(L, omega)
        mag, top, bottom = 20 * np.log10(np.abs(response)), axes[0][i], axes[1][i]
        phase = np.degrees(np.unwrap(np.angle(response)))
        top.semilogx(omega, mag, color="C0")
        top.axhline(0.0, color="0.5", lw=0.8)
        bottom.semilogx(omega, phase, color="C0")
        base = -180.0 + 360.0 * np.round((np.median(phase) + 180.0) / 360.0)
        bottom.axhline(base, color="0.5", lw=0.8)
        wc = margins.gain_crossover
        if math.isfinite(wc):
            at = np.degrees(np.angle(frequency_response(L)(wc)))
            at = at + 360.0 * np.round((np.interp(wc, omega, phase) - at) / 360.0)
            for ax in (top, bottom):
                ax.axvline(wc, color="C3", lw=0.8, ls="--")
            bottom.plot([wc, wc], [at - margins.phase_margin_deg, at], color="C3", lw=2.5)
            bottom.annotate(
                f"PM {margins.phase_margin_deg:.1f} deg\nat {wc:.3g} rad/s\n"
                f"delay {1e3 * margins.delay_margin:.3g} ms",
                (wc, at),
                fontsize=7,
                xytext=(4, 8),
                textcoords="offset points",
                color="C3",
            )
        wp = margins.phase_crossover
        gm_text = f"GM {margins.gain_margin_db:.1f} dB" if math.isfinite(wp) else "GM inf"
        if math.isfinite(wp):
            top.axvline(wp, color="C2", lw=0.8, ls=":")
            top.plot([wp, wp], [-margins.gain_margin_db, 0.0], color="C2", lw=2.5)
        top.set_title(f"{channel}: {gm_text}", fontsize=9)
        top.set_ylabel("|L| [dB]")
        bottom.set_ylabel("angle L [deg]")
        bottom.set_xlabel("frequency [rad/s]")
        top.set_ylim(max(mag.min(), -80.0), min(mag.max(), 120.0) + 5)
        for ax in (top, bottom):
            ax.grid(True, which="both", lw=0.3)
    fig.suptitle(_title(model, "Bode"), fontsize=10)
    return fig


def nyquist_figure(model: LinearModel, omega=None, radius: float = 2.5) -> Figure:
    """Nyquist plot of every channel's loop of ``model`` (one panel each), drawn within
    ``radius`` of the origin (the loops' integrators make |L| large at low frequency)."""
    omega = DEFAULT_FREQUENCIES if omega is None else np.asarray(omega, dtype=float)
    count = len(model.channels)
    fig = Figure(figsize=(3.4 * count, 3.8), layout="constrained")
    axes = fig.subplots(1, count, squeeze=False)[0]
    circle = np.exp(1j * np.linspace(0.0, 2 * math.pi, 361))
    for ax, (i, channel) in zip(axes, enumerate(model.channels)):
        L = loop_of_channel(model, i)
        response = frequency_response(L)(omega)
        margins = siso_margins(L, omega)
        clipped = np.where(np.abs(response) <= 4 * radius, response, np.nan)
        ax.plot(clipped.real, clipped.imag, color="C0", label="L(jw), w > 0")
        ax.plot(clipped.real, -clipped.imag, color="C0", ls="--", lw=0.8, label="w < 0")
        ax.plot(circle.real, circle.imag, color="0.6", lw=0.8)
        ax.plot([-1.0], [0.0], "r+", ms=10, mew=2)
        if math.isfinite(margins.gain_crossover):
            point = frequency_response(L)(margins.gain_crossover)
            ax.plot([0.0, point.real], [0.0, point.imag], color="C3", lw=1.0)
            ax.plot([point.real], [point.imag], "o", color="C3", ms=4)
            ax.set_title(
                f"{channel}: PM {margins.phase_margin_deg:.1f} deg at "
                f"{margins.gain_crossover:.3g} rad/s",
                fontsize=9,
            )
        else:
            ax.set_title(f"{channel}: no gain crossover", fontsize=9)
        ax.set_xlim(-radius, radius)
        ax.set_ylim(-radius, radius)
        ax.set_aspect("equal")
        ax.set_xlabel("Re L (dimensionless)")
        ax.set_ylabel("Im L (dimensionless)")
        ax.grid(True, lw=0.3)
    axes[0].legend(fontsize=7, loc="lower left")
    fig.suptitle(_title(model, "Nyquist"), fontsize=10)
    return fig
