"""The compiled engine's transport delays: the recorded history of the delayed signals and
its interpolation, as :class:`~drake_osprey.systems.transport_delay.TransportDelay` does it
on the Drake path (the same rule, so both paths converge to the same true delay).

A delayed signal is a block of entries of the engine's state z (zero derivative); before
every evaluation of the loop's functions at a time s, :func:`fill_delayed` writes into them
each signal's value at s - T_j, the cubic Lagrange polynomial through the four recorded
points nearest s - T_j (the signal before t = 0 while s < T_j). :func:`recorded` appends
(t, the signals fed into the delays) at the start of every integrator step. The integrator
ends a step at every multiple of every T_j (stop times), so no step is longer than a delay
and the point a stage needs is always recorded.
"""

import numpy as np
from numba import njit

#: points of the interpolating polynomial (cubic), as on the Drake path
INTERPOLATION_POINTS = 4


@njit(cache=True, error_model="numpy")
def fill_delayed(s, x, hist, held, delays):
    """Writes every delayed signal at time s (s) into z entries ``x[start:]``, with
    (T, widths, before, start) = ``delays``: block j (``widths[j]`` entries) is the recorded
    signal at s - T_j, ``before`` (the blocks' rows stacked) for s - T_j < 0 or with nothing
    recorded. ``hist[:held]``: the recorded rows (t in s, then the signals), in time order."""
    T, widths, before, start = delays
    column = 0
    for j in range(T.size):
        at = s - T[j]
        width = widths[j]
        if at < 0.0 or held <= 1:
            row = hist[0, 1:] if held == 1 and at >= 0.0 else before
            for c in range(width):
                x[start + column + c] = row[column + c]
            column += width
            continue
        low, high = 0, held  # the first recorded t >= at: hist[i - 1, 0] < at <= hist[i, 0]
        while low < high:
            mid = (low + high) // 2
            if hist[mid, 0] < at:
                low = mid + 1
            else:
                high = mid
        points = min(INTERPOLATION_POINTS, held)
        first = min(max(0, low - points // 2), held - points)
        for c in range(width):
            x[start + column + c] = 0.0
        for a in range(points):  # the Lagrange basis polynomial of node a, at ``at``
            weight = 1.0
            for b in range(points):
                if b != a:
                    weight *= (at - hist[first + b, 0]) / (hist[first + a, 0] - hist[first + b, 0])
            for c in range(width):
                x[start + column + c] += weight * hist[first + a, 1 + column + c]
        column += width


@njit(cache=True, error_model="numpy")
def recorded(hist, held, t, values):
    """(hist, held + 1) with the row (t, values) appended (t in s), ``hist`` doubled when
    full; recorded rows at or after t are dropped first (as on the Drake path)."""
    while held > 0 and hist[held - 1, 0] >= t:
        held -= 1
    if held == hist.shape[0]:
        grown = np.empty((2 * hist.shape[0], hist.shape[1]))
        grown[:held] = hist[:held]
        hist = grown
    hist[held, 0] = t
    for c in range(values.size):
        hist[held, 1 + c] = values[c]
    return hist, held + 1
