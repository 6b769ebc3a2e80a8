"""Disk margins of a loop transfer: :func:`disk_margins`.

The disk margin alpha of L (Seiler, Packard, Gahinet 2020, "An introduction to disk
margins") is 1 / max_w mu(S(jw) + (skew - 1) / 2 I), S = (I + L)^-1, with mu the
structured singular value for one complex scalar per channel (independent, simultaneous
variations in every channel). For one channel mu is |S + (skew - 1) / 2|; for several this
module uses mu's upper bound min over positive diagonal D of sigma_max(D M D^-1), the same
bound that python-control's ``disk_margins`` takes from slycot's AB13MD, minimized here by
SciPy over log D (convex there), far faster than AB13MD on the paper's 4 x 4 loop
(``benchmarks/disk_margins.py`` prints both). The worst frequency is bracketed on the
grid and refined by a bounded scalar search. skew 0 (the default) is the balanced
sensitivity (S - T) / 2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["DiskMargins", "disk_margins", "mu_upper_bound"]


@dataclass(frozen=True)
class DiskMargins:
    """``alpha``: the disk margin (dimensionless); ``gain_margin_db``: the disk-based gain
    margin [dB] (the smaller of the increase and decrease factors, inf when the disk holds
    every gain); ``phase_margin_deg``: the disk-based phase margin [deg]; ``frequency``: the
    frequency of the worst mu [rad/s]."""

    alpha: float
    gain_margin_db: float
    phase_margin_deg: float
    frequency: float


def mu_upper_bound(M: np.ndarray, start=None) -> float:
    """min over positive diagonal D of sigma_max(D M D^-1) for a square complex M: mu's
    upper bound for a complex scalar block per entry (exact for one and two channels).
    ``start``: log D[1:] to start from (default 0);"""
    return _bound(M, start)[0]


def _bound(M, start=None) -> tuple[float, np.ndarray]:
    """(the bound of :func:`mu_upper_bound`, the minimizing log D[1:])."""
    from scipy.optimize import minimize

    M = np.asarray(M, dtype=complex)
    n = M.shape[0]
    if n == 1:
        return float(abs(M[0, 0])), np.zeros(0)

    def scaled(z):
        d = np.exp(np.concatenate([[0.0], z]))
        return float(np.linalg.norm((d[:, None] * M) / d[None, :], 2))

    z0 = np.zeros(n - 1) if start is None else np.asarray(start, dtype=float)
    result = minimize(
        scaled,
        z0,
        method="Nelder-Mead",
        options={"xatol": 1e-10, "fatol": 1e-13, "maxiter": 400 * n},
    )
    return float(result.fun), np.asarray(result.x)


def _margins_of_alpha(alpha: float, skew: float) -> tuple[float, float]:
    """(disk gain margin [dB], disk phase margin [deg]) of disk margin ``alpha``."""
    gamma_min = (1 - 0.5 * alpha * (1 - skew)) / (1 + 0.5 * alpha * (1 + skew))
    denominator = 1 - 0.5 * alpha * (1 + skew)
    gamma_max = math.inf if denominator <= 0 else (1 + 0.5 * alpha * (1 - skew)) / denominator
    lower = math.inf if gamma_min <= 0 else 1 / gamma_min
    gain_db = 20 * math.log10(min(lower, gamma_max))
    if math.isinf(gamma_max):
        return gain_db, 90.0
    cosine = (1 + gamma_min * gamma_max) / (gamma_min + gamma_max)
    return gain_db, math.inf if abs(cosine) >= 1 else math.degrees(math.acos(cosine))


def disk_margins(L, omega, skew: float = 0.0) -> DiskMargins:
    """The disk margins of the square loop transfer L (a python-control system, negative
    feedback) over the frequency grid ``omega`` [rad/s] (the worst point refined between
    its neighbours)."""
    import control
    from scipy.optimize import minimize_scalar

    L = control.ss(L)
    if L.ninputs != L.noutputs:
        raise ValueError(f"L: must be square, got {L.noutputs} x {L.ninputs}")
    omega = np.asarray(omega, dtype=float)
    if omega.ndim != 1 or omega.size < 3 or np.any(omega <= 0) or np.any(np.diff(omega) <= 0):
        raise ValueError("omega: must be at least 3 increasing positive frequencies [rad/s]")
    m = L.ninputs
    A, B, C, D = (np.asarray(M, dtype=float) for M in (L.A, L.B, L.C, L.D))
    eye_n, eye_m = np.eye(A.shape[0]), np.eye(m)

    scalings = [None]  # the last minimizer: the next frequency starts from it

    def mu(w: float) -> float:
        Lj = C @ np.linalg.solve(1j * w * eye_n - A, B) + D if A.size else D.astype(complex)
        S = np.linalg.inv(eye_m + Lj)
        value, scalings[0] = _bound(S + 0.5 * (skew - 1) * eye_m, scalings[0])
        return value

    values = np.array([mu(w) for w in omega])
    k = int(np.argmax(values))
    worst, w_worst = float(values[k]), float(omega[k])
    lo, hi = omega[max(k - 1, 0)], omega[min(k + 1, omega.size - 1)]
    if hi > lo:
        found = minimize_scalar(
            lambda v: -mu(math.exp(v)),
            bounds=(math.log(lo), math.log(hi)),
            method="bounded",
            options={"xatol": 1e-10},
        )
        if -found.fun > worst:
            worst, w_worst = float(-found.fun), float(math.exp(found.x))
    alpha = 1.0 / worst
    gain_db, phase_deg = _margins_of_alpha(alpha, skew)
    return DiskMargins(alpha, gain_db, phase_deg, w_worst)
