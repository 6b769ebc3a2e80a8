"""The pieces of the compiled engine's Dormand-Prince 5(4) step: its tableau, error
norm, dense output and sample buffers (Hairer, Norsett, Wanner, Solving ODEs I, II.4-II.6;
``dopri5.f``). :mod:`drake_osprey.engine.dopri5_template` integrates with them."""

import math

import numpy as np
from numba import njit

_C2, _C3, _C4, _C5 = 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0
_A21 = 1.0 / 5.0
_A31, _A32 = 3.0 / 40.0, 9.0 / 40.0
_A41, _A42, _A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
_A51, _A52, _A53, _A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
_A61, _A62, _A63 = 9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0
_A64, _A65 = 49.0 / 176.0, -5103.0 / 18656.0
_B1, _B3, _B4, _B5, _B6 = (
    35.0 / 384.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
)
_E1, _E3, _E4 = 71.0 / 57600.0, -71.0 / 16695.0, 71.0 / 1920.0
_E5, _E6, _E7 = -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0
#: 3-point Gauss-Legendre nodes on [0, 1] and their weights: exact for polynomials of degree
#: 5 in theta (the interpolant is of degree 4, so a quadratic form of a linear readout of it,
#: of degree 8, has a relative quadrature error of order h^6 per step)
_GAUSS_NODES = np.array([0.5 - 0.5 * math.sqrt(0.6), 0.5, 0.5 + 0.5 * math.sqrt(0.6)])
_GAUSS_WEIGHTS = np.array([5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0])
#: the dense output of DOPRI5 (Hairer, Norsett, Wanner I, II.6; ``dopri5.f``'s ``contd5``)
_D = np.array(
    [
        -12715105075.0 / 11282082432.0,
        0.0,
        87487479700.0 / 32700410799.0,
        -10690763975.0 / 1880347072.0,
        701980252875.0 / 199316789632.0,
        -1453857185.0 / 822651844.0,
        69997945.0 / 29380423.0,
    ]
)


@njit(cache=True, error_model="numpy")
def _error_norm(err, y0, y1, rtol, atol):
    """Largest scaled error over the states (the max norm, as tight as the worst entry)."""
    worst = 0.0
    for i in range(y0.size):
        scale = atol + rtol * max(abs(y0[i]), abs(y1[i]))
        worst = max(worst, abs(err[i]) / scale)
    return worst


@njit(cache=True, error_model="numpy")
def _hermite(theta, h, y0, y1, f0, f1, out):
    for i in range(y0.size):
        d = y1[i] - y0[i]
        out[i] = (
            (1.0 - theta) * y0[i]
            + theta * y1[i]
            + theta
            * (theta - 1.0)
            * ((1.0 - 2.0 * theta) * d + (theta - 1.0) * h * f0[i] + theta * h * f1[i])
        )


@njit(cache=True, error_model="numpy")
def _dense_coefficients(h, y0, y1, K, R):
    """The 4th-order DOPRI5 interpolant's coefficients r1..r5 (rows of R) of the step y0 ->
    y1 with stages K, computed once per step (Hairer-Norsett-Wanner's CONTD5 form)."""
    for i in range(y0.size):
        r2 = y1[i] - y0[i]
        r3 = h * K[0, i] - r2
        r4 = r2 - h * K[6, i] - r3
        r5 = 0.0
        for j in range(7):
            r5 += _D[j] * K[j, i]
        R[0, i] = y0[i]
        R[1, i] = r2
        R[2, i] = r3
        R[3, i] = r4
        R[4, i] = h * r5


@njit(cache=True, error_model="numpy")
def _dense_at(theta, R, out):
    """The interpolant at t0 + theta h from the step's coefficients (``_dense_coefficients``)."""
    theta1 = 1.0 - theta
    for i in range(out.size):
        out[i] = R[0, i] + theta * (
            R[1, i] + theta1 * (R[2, i] + theta * (R[3, i] + theta1 * R[4, i]))
        )


@njit(cache=True, error_model="numpy")
def _grown(ts, zs):
    """The sample buffers at twice their length, the samples so far copied."""
    ts_new = np.empty(2 * ts.size)
    zs_new = np.empty((2 * ts.size, zs.shape[1]))
    ts_new[: ts.size] = ts
    zs_new[: ts.size, :] = zs
    return ts_new, zs_new


@njit(cache=True, error_model="numpy")
def _record(ts, zs, count, t, z):
    """Appends the sample (t, z) as row ``count``, doubling the buffers when full; returns
    (ts, zs, count + 1)."""
    if count == ts.size:
        ts, zs = _grown(ts, zs)
    ts[count] = t
    zs[count, :] = z
    return ts, zs, count + 1


@njit(cache=True, error_model="numpy")
def _events(update, t, y, p, kind, table, row, scratch, layout):
    """The updates due at stop time t (module docstring); returns the next table row.
    ``layout``: [n_cont, discrete start, discrete size, noise start, noise size]."""
    if kind & 2:
        for i in range(layout[4]):
            y[layout[3] + i] = table[row, i]
        row += 1
    if kind & 1:
        update(t, y, p, scratch)
        for i in range(layout[1], layout[1] + layout[2]):
            y[i] = scratch[i]
    return row
