"""Summary numbers of a run, as time integrals over the integrator's own samples.

Samples are not uniform (error-controlled steps, witness-isolated switches), so every
average is a trapezoidal time integral divided by the duration, never a plain mean. When
the integrator has integrated the products of e and u itself (the compiled engine's
``SimulationResult.moments``), the ``*_from_moments`` forms give the same numbers from those
integrals, without the trapezoid's error over long steps.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "time_integral",
    "rms_error",
    "max_steady_state_error",
    "mean_squared_error",
    "performance_index",
    "rms_from_moments",
    "mean_squared_from_moments",
    "performance_index_from_moments",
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
    first = int(np.searchsorted(t, t[-1] - window, side="left"))  # t is increasing
    return np.max(np.abs(np.asarray(e)[first:]), axis=0)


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
    # row-wise quadratic forms e_k^T Q e_k as ((e @ Q) * e).sum(1): one matrix product (an
    # einsum without optimize=True is slower)
    L = 0.5 * ((e @ Q) * e).sum(axis=1) + 0.5 * ((v @ R) * v).sum(axis=1)
    return float(time_integral(t, L))


def rms_from_moments(M_ee, duration: float) -> np.ndarray:
    """Per output: sqrt(int e_i^2 dt / T) from M_ee = int e e^T dt (output units^2 s) over
    a run of ``duration`` T (s)."""
    return np.sqrt(np.diag(np.asarray(M_ee, dtype=float)) / float(duration))


def mean_squared_from_moments(M_ee, duration: float) -> float:
    """(1/T) int (1/m) |e|^2 dt = trace(M_ee) / (m T) (Table 4), M_ee = int e e^T dt."""
    M_ee = np.asarray(M_ee, dtype=float)
    return float(np.trace(M_ee) / (M_ee.shape[0] * float(duration)))


def performance_index_from_moments(M_ee, M_vv, Q, R) -> float:
    """Eq. (11)-(12) from the integrals M_ee = int e e^T dt and M_vv = int v v^T dt:
    J = 1/2 trace(Q M_ee) + 1/2 trace(R M_vv) (int x^T W x dt = trace(W int x x^T dt)).
    For v = u_bar = -R^-1 e (eq. 19), M_vv = R^-1 M_ee R^-T."""
    return float(
        0.5 * np.sum(np.asarray(Q) * np.asarray(M_ee).T)
        + 0.5 * np.sum(np.asarray(R) * np.asarray(M_vv).T)
    )
