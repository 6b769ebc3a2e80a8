"""Summary numbers of a run, as time integrals over the integrator's own samples.

Samples are not uniform (error-controlled steps, witness-isolated switches), so every
average is a trapezoidal time integral divided by the duration, never a plain mean.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "time_integral",
    "rms_error",
    "max_steady_state_error",
    "mean_squared_error",
    "performance_index",
]


def time_integral(t, values) -> np.ndarray:
    """Trapezoidal integral over t [s] of ``values`` (samples along axis 0): the values' unit times
    s.
    """
    t = np.asarray(t, dtype=float)
    values = np.asarray(values, dtype=float)
    return np.trapezoid(values, t, axis=0)


def rms_error(t, e) -> np.ndarray:
    """Per output: sqrt( (1/T) int_0^T e_i(t)^2 dt ), t in s, e (N, m) and the result in output
    units.
    """
    duration = float(t[-1] - t[0])
    return np.sqrt(time_integral(t, np.asarray(e) ** 2) / duration)


def max_steady_state_error(t, e, window: float) -> np.ndarray:
    """Per output: max |e_i| over the last ``window`` seconds of the run."""
    t = np.asarray(t)
    mask = t >= t[-1] - window
    return np.max(np.abs(np.asarray(e)[mask]), axis=0)


def mean_squared_error(t, e) -> float:
    """(1/T) int_0^T (1/m) |e(t)|^2 dt: the mean over time and outputs of e_i^2 (Table 4); t in s,
    the result in output units squared.
    """
    e = np.asarray(e)
    duration = float(t[-1] - t[0])
    return float(time_integral(t, np.mean(e**2, axis=1)) / duration)


def performance_index(t, e, v, Q, R) -> float:
    """Eq. (11)-(12) on [t_0, t_end]: int 1/2 e^T Q e + 1/2 v^T R v dt, t in s.

    ``v`` is the input the index weighs: u_bar = -R^-1 e (eq. 19) or the applied u. The unit of
    J is that of the weighted squares times s (dimensionless for the paper's Q, R).
    """
    e = np.asarray(e)
    v = np.asarray(v)
    # row-wise quadratic forms; (e @ Q * e).sum(1) is 10x faster than an unoptimised einsum
    L = 0.5 * ((e @ Q) * e).sum(axis=1) + 0.5 * ((v @ R) * v).sum(axis=1)
    return float(time_integral(t, L))
