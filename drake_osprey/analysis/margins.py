"""Stability margins of the linearized loop: :func:`siso_margins`, :func:`loop_margins`.

Loop at a time (each channel broken, the others closed): the gain crossovers
(|L(jw)| = 1) and phase crossovers (L(jw) real and negative) are bracketed on a
logarithmic frequency grid and refined by SciPy's ``brentq`` on the exact frequency
response, so a margin is as accurate as the response, not as the grid. The gain margin is
1 / |L| at a phase crossover (the upper one: the smallest factor above 1 that destabilizes;
the lower one: the largest factor below 1, for a loop that a gain reduction destabilizes);
the phase margin is 180 deg + angle L at a gain crossover (the smallest over them); the
delay margin is the smallest (phase margin in rad, taken in [0, 2 pi)) / crossover
frequency over the gain crossovers: the smallest pure delay e^(-s T) that puts L on -1.
Disk margins (skew 0, the balanced sensitivity (S - T) / 2) come from
:func:`~drake_osprey.analysis.disk.disk_margins` (the quantity of python-control's
``disk_margins``), loop at a time and for all channels at once (multi-loop: a
simultaneous, independent disk variation in every channel). These
margins assume the loop closed at the break is stable (``closed_loop_stable``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from drake_osprey.analysis.disk import DiskMargins, disk_margins
from drake_osprey.analysis.linearization import LinearModel, close_channels

__all__ = [
    "DEFAULT_FREQUENCIES",
    "DISK_FREQUENCIES",
    "LoopMargins",
    "SisoMargins",
    "disk_margin_all_loops",
    "frequency_response",
    "loop_of_channel",
    "loop_margins",
    "siso_margins",
]

#: the default frequency grid [rad/s] on which crossings are bracketed
DEFAULT_FREQUENCIES = np.logspace(-3, 6, 4000)
#: the default grid [rad/s] of the disk margins' worst frequency (refined between points)
DISK_FREQUENCIES = np.logspace(-2, 5, 120)


@dataclass(frozen=True)
class SisoMargins:
    """The classical margins of one loop transfer L (negative feedback).

    ``gain_margin_db``: upper gain margin [dB] (inf: no phase crossover with |L| < 1);
    ``lower_gain_margin_db``: lower gain margin [dB, negative] (-inf: none);
    ``phase_crossover``: the frequency of the upper gain margin [rad/s] (nan: none);
    ``phase_margin_deg``: the smallest phase margin [deg] (inf: no gain crossover);
    ``gain_crossover``: its frequency [rad/s] (nan: none); ``delay_margin``: [s] (inf: no
    gain crossover); ``delay_crossover``: the gain crossover that sets it [rad/s];
    ``gain_crossovers`` and ``phase_crossovers``: every crossing found [rad/s]."""

    gain_margin_db: float
    lower_gain_margin_db: float
    phase_crossover: float
    phase_margin_deg: float
    gain_crossover: float
    delay_margin: float
    delay_crossover: float
    gain_crossovers: tuple[float, ...]
    phase_crossovers: tuple[float, ...]


def frequency_response(system) -> Callable:
    """w [rad/s] -> L(jw) (complex, same shape) of a SISO python-control system, or of a
    callable already mapping w to L(jw) (e.g. one with an exact e^(-jwT))."""
    if callable(system) and not hasattr(system, "frequency_response"):
        return system
    A, B, C, D = (np.asarray(M, dtype=float) for M in _ssdata(system))
    n = A.shape[0]
    eye = np.eye(n)

    def response(w):
        w_arr = np.atleast_1d(np.asarray(w, dtype=float))
        out = np.empty(w_arr.shape, dtype=complex)
        for k, wk in enumerate(w_arr.flat):
            x = np.linalg.solve(1j * wk * eye - A, B[:, 0]) if n else np.zeros(0)
            out.flat[k] = (C[0] @ x + D[0, 0]) if n else D[0, 0]
        return out if np.ndim(w) else out[0]

    return response


def _ssdata(system):
    import control

    ss = control.ss(system)
    if ss.ninputs != 1 or ss.noutputs != 1:
        raise ValueError(f"system: must be SISO, got {ss.noutputs} x {ss.ninputs}")
    return ss.A, ss.B, ss.C, ss.D


def _roots(f, omega, values) -> list[float]:
    """The roots of the continuous real f(w) bracketed by sign changes of ``values`` =
    f(omega), refined by brentq."""
    from scipy.optimize import brentq

    roots = []
    for k in np.flatnonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0):
        roots.append(brentq(f, omega[k], omega[k + 1], xtol=1e-14, rtol=1e-13, maxiter=200))
    roots += [float(omega[k]) for k in np.flatnonzero(values == 0.0)]
    return sorted(roots)


def siso_margins(system, omega=None) -> SisoMargins:
    """The margins of the module docstring for one loop transfer L: a SISO python-control
    system, or a callable w -> L(jw). ``omega``: the bracketing grid [rad/s] (default
    :data:`DEFAULT_FREQUENCIES`); a crossing outside it is not found."""
    response = frequency_response(system)
    omega = DEFAULT_FREQUENCIES if omega is None else np.asarray(omega, dtype=float)
    if omega.ndim != 1 or omega.size < 2 or np.any(omega <= 0) or np.any(np.diff(omega) <= 0):
        raise ValueError("omega: must be at least 2 increasing positive frequencies [rad/s]")
    L = response(omega)
    gain_crossovers = _roots(lambda w: math.log(abs(response(w))), omega, np.log(np.abs(L)))
    candidates = _roots(lambda w: response(w).imag, omega, L.imag)
    phase_crossovers = [w for w in candidates if response(w).real < 0]
    upper, lower = [], []
    for w in phase_crossovers:
        factor = 1.0 / abs(response(w))
        (upper if factor > 1 else lower).append((factor, w))
    gm, w_gm = min(upper) if upper else (math.inf, math.nan)
    gm_low = max(lower)[0] if lower else 0.0
    pm, w_pm, dm, w_dm = math.inf, math.nan, math.inf, math.nan
    for w in gain_crossovers:
        lag = (np.angle(response(w)) + math.pi) % (2 * math.pi)  # [0, 2 pi)
        margin = math.degrees(lag) if lag <= math.pi else math.degrees(lag) - 360.0
        if margin < pm:
            pm, w_pm = margin, w
        if lag / w < dm:
            dm, w_dm = lag / w, w
    with np.errstate(divide="ignore"):
        return SisoMargins(
            gain_margin_db=float(20 * np.log10(gm)),
            lower_gain_margin_db=float(20 * np.log10(gm_low)),
            phase_crossover=float(w_gm),
            phase_margin_deg=float(pm),
            gain_crossover=float(w_pm),
            delay_margin=float(dm),
            delay_crossover=float(w_dm),
            gain_crossovers=tuple(float(w) for w in gain_crossovers),
            phase_crossovers=tuple(float(w) for w in phase_crossovers),
        )


@dataclass(frozen=True)
class LoopMargins:
    """The margins of one channel's loop (the others closed) of a :class:`LinearModel`:
    ``classical`` (:class:`SisoMargins`) and the loop's own disk margin (skew 0):
    ``disk_margin`` (alpha), ``disk_gain_margin_db`` [dB], ``disk_phase_margin_deg``
    [deg], at ``disk_frequency`` [rad/s]."""

    channel: str
    classical: SisoMargins
    disk_margin: float
    disk_gain_margin_db: float
    disk_phase_margin_deg: float
    disk_frequency: float


def loop_of_channel(model: LinearModel, index: int):
    """L_i = -G_ii of channel ``index`` with the other channels closed (a SISO
    ``control.StateSpace``)."""
    import control

    A, B, C, D = close_channels(model.A, model.B, model.C, model.D, [index])
    return control.ss(A, B, -C, -D)


def loop_margins(model: LinearModel, omega=None, disk_omega=None) -> list[LoopMargins]:
    """Loop at a time: the margins of every channel of ``model`` with the other channels
    closed. ``omega``: the bracketing grid [rad/s] (default :data:`DEFAULT_FREQUENCIES`);
    ``disk_omega``: the disk margins' grid (default :data:`DISK_FREQUENCIES`)."""
    disk_omega = DISK_FREQUENCIES if disk_omega is None else disk_omega
    rows = []
    for index, channel in enumerate(model.channels):
        L = loop_of_channel(model, index)
        disk = disk_margins(L, disk_omega)
        rows.append(
            LoopMargins(
                channel=channel,
                classical=siso_margins(L, omega),
                disk_margin=disk.alpha,
                disk_gain_margin_db=disk.gain_margin_db,
                disk_phase_margin_deg=disk.phase_margin_deg,
                disk_frequency=disk.frequency,
            )
        )
    return rows


def disk_margin_all_loops(model: LinearModel, omega=None) -> DiskMargins:
    """The multi-loop disk margins (skew 0) of every channel of ``model`` varying at once
    (:func:`~drake_osprey.analysis.disk.disk_margins`); ``omega`` default
    :data:`DISK_FREQUENCIES`."""
    from drake_osprey.analysis.control_bridge import loop_transfer

    return disk_margins(loop_transfer(model), DISK_FREQUENCIES if omega is None else omega)
