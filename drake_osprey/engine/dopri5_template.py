"""The compiled engine's integrator, compiled once per machine (numba's cache) for every
loop: the generated module's ``rhs``, ``guard``, ``update`` and ``integrands`` come in as
first-class functions (numba ``FunctionType`` of :data:`LOOP_SIGNATURE` and
:data:`GUARD_SIGNATURE`), so a new structure compiles only its own functions.

Dormand-Prince 5(4) (Hairer, Norsett, Wanner, Solving ODEs I, II.5) with PI step control
(II.4, eq. 4.13'), steps ending exactly at every stop time (the reference switching times,
the gust onset, the final time; the stages of a step ending at a stop are evaluated just
before it, so the switch takes effect on the step after), and the gust-end guard
(negative then non-negative) located by bisection on the cubic Hermite interpolant of the
step and the step retried to end there. Status: 0 ok, 1 diverged, 2 step below the floor,
3 step budget used up, 4 wall-clock deadline passed (read every :data:`CLOCK_EVERY` steps).

Discrete-time parts (the sampled controller, ``SampledDelay`` buffers, the held
sensor noise) are entries of the same state vector with zero derivative, so the
integrator leaves them exactly as they are. ``kinds[i]`` says what happens at stop i
(bit 1: the discrete update ``update`` of the generated module, Drake's
``EvalUniquePeriodicDiscreteUpdate``; bit 2: the next row of ``table`` becomes the held
noise sample), in Drake's order (unrestricted updates, the noise, before discrete ones),
after the sample at that time is recorded (Drake logs at the end of a step, before the
next step's updates); nothing happens at the final stop (``AdvanceTo`` ends there).
Divergence is checked on the first ``n_cont`` (continuous) entries, as Drake's monitor.
"""

import math

import numpy as np
from numba import njit

from drake_osprey.engine.clock import CLOCK_EVERY, _clock
from drake_osprey.engine.delay_parts import fill_delayed, recorded

# the tableau and step helpers, read by the njit functions below as globals
from drake_osprey.engine.dopri5_parts import (
    _A21,
    _A31,
    _A32,
    _A41,
    _A42,
    _A43,
    _A51,
    _A52,
    _A53,
    _A54,
    _A61,
    _A62,
    _A63,
    _A64,
    _A65,
    _B1,
    _B3,
    _B4,
    _B5,
    _B6,
    _C2,
    _C3,
    _C4,
    _C5,
    _E1,
    _E3,
    _E4,
    _E5,
    _E6,
    _E7,
    _GAUSS_NODES,
    _GAUSS_WEIGHTS,
    _dense_at,
    _dense_coefficients,
    _error_norm,
    _events,
    _grown,
    _hermite,
    _record,
)

# the generated modules import the signatures and ``addressed`` from here
from drake_osprey.engine.functions import (  # noqa: F401
    GUARD_SIGNATURE,
    INTEGRATE_SIGNATURE,
    LOOP_SIGNATURE,
    SIGNALS_AT_SIGNATURE,
    FunctionAddress,
    addressed,
)


@njit(INTEGRATE_SIGNATURE, cache=True, error_model="numpy")
def integrate_events(
    rhs,
    guard,
    update,
    integrands,
    k,
    z0,
    p,
    stops,
    kinds,
    table,
    layout,
    h_max,
    h_min,
    rtol,
    atol,
    bound,
    guard_on,
    event_tol,
    max_steps,
    safety,
    fac_min,
    fac_max,
    beta,
    spacing,
    deadline,
    record,
    delays,
    widths,
    before,
    delay_nodes,
):
    """Returns (t samples, z samples, counters [evaluations, accepted, rejected, event
    retries, guard evaluations], status, failing entry, moments). Samples: every step's
    end, plus, when ``spacing`` (s) > 0, points of the dense output inside every step
    longer than it, at most ``spacing`` apart. ``moments`` (k x k): the time integrals
    int s_a s_b dt over the accepted steps of the k signals s = integrands(t, z, p), by
    3-point Gauss-Legendre quadrature of every step's dense output (the RMS, MSE and J of
    a run are these integrals, not trapezoids over the step ends, which are biased over a
    smooth loop's long steps). ``deadline``: the time.perf_counter() (s) at which the run
    stops with status 4 (0: none). ``delays`` (s; none: empty), ``widths``, ``before``:
    the loop's transport delays, their signals in z from ``layout[5]`` on, filled in before
    every evaluation (``delay_parts``) from the history of ``record``'s signals (the ones
    fed into the delays), recorded at every step's start, before its events (Drake's
    per-step update)."""
    n = z0.size
    delayed = delays.size > 0
    D = (delays, widths, before, layout[5])
    hist = np.empty((256, 1 + before.size))  # rows: t, then the recorded signals
    held = 0  # recorded rows
    fed = np.empty(max(1, before.size))
    moments = np.zeros((k, k))
    readout = np.empty(k)
    ts = np.empty(4096)
    zs = np.empty((4096, n))
    y = z0.copy()
    t = stops[0]
    ts, zs, count = _record(ts, zs, 0, t, y)
    K = np.empty((7, n))
    k1, k2, k3, k4, k5, k6, k7 = K[0], K[1], K[2], K[3], K[4], K[5], K[6]
    tmp = np.empty(n)
    y1 = np.empty(n)
    err = np.empty(n)
    probe = np.empty(n)
    dense = np.empty((5, n))  # the dense-output coefficients of the step (_dense_coefficients)
    evaluations = 0
    accepted = 0
    rejected = 0
    retries = 0
    guard_calls = 0
    status = 0
    bad = -1
    row = 1  # table row 0 is the sample held before t = 0 (the caller put it in z0)
    if delayed:
        fill_delayed(t, y, hist, held, D)
        record(t, y, p, fed)
        hist, held = recorded(hist, held, t, fed)
    if stops.size > 1 and kinds[0] != 0:
        row = _events(update, t, y, p, kinds[0], table, row, tmp, layout)
    rhs(t, y, p, k1)
    evaluations += 1
    # initial step (Hairer's heuristic, simplified)
    d0 = 0.0
    d1 = 0.0
    for i in range(n):
        scale = atol + rtol * abs(y[i])
        d0 += (y[i] / scale) ** 2
        d1 += (k1[i] / scale) ** 2
    d0 = math.sqrt(d0 / n)
    d1 = math.sqrt(d1 / n)
    h = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h = min(h, h_max)
    alpha = 0.2 - 0.75 * beta
    err_old = 1e-4
    last_rejected = False
    if guard_on:
        guard_calls += 1
        if guard(t, y, p) >= 0.0:
            guard_on = False
    segment = 1
    steps = 0
    while segment < stops.size:
        t_end = stops[segment]
        if t >= t_end:
            segment += 1
            continue
        if steps >= max_steps:
            status = 3
            break
        if deadline > 0.0 and steps % CLOCK_EVERY == 0 and _clock() > deadline:
            status = 4
            break
        steps += 1
        h = min(h, h_max)
        h_natural = h
        at_stop = False
        if t + 1.01 * h >= t_end:
            h = t_end - t
            at_stop = True
        t_cap = np.nextafter(t_end, -np.inf) if at_stop else t + h
        # stages 2-7, the Butcher coefficients as literals, into fixed rows of K (a loop
        # over a table row, or a view K[stage] per call, would cost an atomic
        # reference-count update each); rhs is called through a function pointer, so six
        # call sites do not compile it six times
        for i in range(n):
            tmp[i] = y[i] + h * (_A21 * k1[i])
        if delayed:
            fill_delayed(min(t + _C2 * h, t_cap), tmp, hist, held, D)
        rhs(min(t + _C2 * h, t_cap), tmp, p, k2)
        for i in range(n):
            tmp[i] = y[i] + h * (_A31 * k1[i] + _A32 * k2[i])
        if delayed:
            fill_delayed(min(t + _C3 * h, t_cap), tmp, hist, held, D)
        rhs(min(t + _C3 * h, t_cap), tmp, p, k3)
        for i in range(n):
            tmp[i] = y[i] + h * (_A41 * k1[i] + _A42 * k2[i] + _A43 * k3[i])
        if delayed:
            fill_delayed(min(t + _C4 * h, t_cap), tmp, hist, held, D)
        rhs(min(t + _C4 * h, t_cap), tmp, p, k4)
        for i in range(n):
            tmp[i] = y[i] + h * (_A51 * k1[i] + _A52 * k2[i] + _A53 * k3[i] + _A54 * k4[i])
        if delayed:
            fill_delayed(min(t + _C5 * h, t_cap), tmp, hist, held, D)
        rhs(min(t + _C5 * h, t_cap), tmp, p, k5)
        for i in range(n):
            tmp[i] = y[i] + h * (
                _A61 * k1[i] + _A62 * k2[i] + _A63 * k3[i] + _A64 * k4[i] + _A65 * k5[i]
            )
        if delayed:
            fill_delayed(min(t + h, t_cap), tmp, hist, held, D)
        rhs(min(t + h, t_cap), tmp, p, k6)
        for i in range(n):
            y1[i] = y[i] + h * (
                _B1 * k1[i] + _B3 * k3[i] + _B4 * k4[i] + _B5 * k5[i] + _B6 * k6[i]
            )
        if delayed:
            fill_delayed(min(t + h, t_cap), y1, hist, held, D)
        rhs(min(t + h, t_cap), y1, p, k7)  # stage 7: at the new solution (FSAL)
        for i in range(n):
            err[i] = h * (
                _E1 * k1[i] + _E3 * k3[i] + _E4 * k4[i] + _E5 * k5[i] + _E6 * k6[i] + _E7 * k7[i]
            )
        evaluations += 6
        norm = _error_norm(err, y, y1, rtol, atol)
        if not math.isfinite(norm):
            norm = 1e10
        if norm <= 1.0:
            t_new = t_end if at_stop else t + h
            fired = False
            if guard_on:
                guard_calls += 1
                if guard(t_new, y1, p) >= 0.0:
                    # the gust end lies in (t, t_new]: locate it on the interpolant
                    low, high = 0.0, 1.0
                    for _ in range(60):
                        mid = 0.5 * (low + high)
                        _hermite(mid, h, y, y1, k1, k7, probe)
                        guard_calls += 1
                        if guard(t + mid * h, probe, p) >= 0.0:
                            high = mid
                        else:
                            low = mid
                    t_star = t + high * h
                    if t_star - t > event_tol and t_new - t_star > event_tol:
                        h = t_star - t  # retry the step to end at the crossing
                        retries += 1
                        continue
                    guard_on = False
                    fired = True
            accepted += 1
            step = t_new - t
            pieces = int(math.ceil(step / spacing)) if spacing > 0.0 else 1
            if pieces > 1 or k > 0 or delayed:
                _dense_coefficients(step, y, y1, K, dense)
            for q in range(3 if k > 0 else 0):
                _dense_at(_GAUSS_NODES[q], dense, probe)
                if delayed:
                    fill_delayed(t + _GAUSS_NODES[q] * step, probe, hist, held, D)
                integrands(t + _GAUSS_NODES[q] * step, probe, p, readout)
                weight = _GAUSS_WEIGHTS[q] * step
                for a in range(k):
                    value = weight * readout[a]
                    for b in range(a, k):
                        moments[a, b] += value * readout[b]
            for j in range(1, pieces):
                theta = j / pieces
                _dense_at(theta, dense, probe)
                if delayed:
                    fill_delayed(t + theta * step, probe, hist, held, D)
                ts, zs, count = _record(ts, zs, count, t + theta * step, probe)
            t = t_new
            for i in range(n):
                y[i] = y1[i]
            if delayed:  # at t itself (a stop's last stage was just before it)
                fill_delayed(t, y, hist, held, D)
            kind = 0
            if at_stop and segment < stops.size - 1:
                kind = kinds[segment]
            # with updates due, k1 comes after them (below, once the sample is recorded)
            if kind == 0 and (at_stop or fired):
                rhs(t, y, p, k1)  # a new regime starts here: no first-same-as-last
                evaluations += 1
            else:
                for i in range(n):
                    k1[i] = k7[i]
            if count == ts.size:  # the step-end sample, inline (no array tuple returned)
                ts, zs = _grown(ts, zs)
            ts[count] = t
            for i in range(n):
                zs[count, i] = y[i]
            count += 1
            for j in range(1, delay_nodes if delayed else 0):  # inside the step just taken
                theta = j / delay_nodes
                _dense_at(theta, dense, probe)
                fill_delayed(t - step + theta * step, probe, hist, held, D)
                record(t - step + theta * step, probe, p, fed)
                hist, held = recorded(hist, held, t - step + theta * step, fed)
            if delayed:  # the next step's start
                record(t, y, p, fed)
                hist, held = recorded(hist, held, t, fed)
            if kind != 0:
                row = _events(update, t, y, p, kind, table, row, tmp, layout)
                rhs(t, y, p, k1)
                evaluations += 1
            for i in range(layout[0]):
                if not (abs(y[i]) <= bound):
                    bad = i
                    break
            if bad >= 0:
                status = 1
                break
            if norm == 0.0:
                factor = fac_max
            else:
                factor = safety * err_old**beta / norm**alpha
                factor = min(fac_max, max(fac_min, factor))
            if last_rejected:
                factor = min(factor, 1.0)
            h = h * factor
            if at_stop:  # a step cut short to end at a stop says little about the next
                h = max(h, min(h_natural, h_max))
            err_old = max(norm, 1e-4)
            last_rejected = False
            if at_stop:
                segment += 1
        else:
            rejected += 1
            h = h * max(fac_min, safety * norm ** (-0.2))
            last_rejected = True
            if h < h_min:
                status = 2
                break
    counters = np.array([evaluations, accepted, rejected, retries, guard_calls], dtype=np.int64)
    for a in range(k):
        for b in range(a):
            moments[a, b] = moments[b, a]
    return ts[:count].copy(), zs[:count, :].copy(), counters, status, bad, moments


@njit(SIGNALS_AT_SIGNATURE, cache=True, error_model="numpy")
def signals_at(signals, n_signals, ts, zs, p):
    """Every signal at every sample (rows of ``zs`` at times ``ts``)."""
    out = np.empty((ts.size, n_signals))
    for k in range(ts.size):
        signals(ts[k], zs[k], p, out[k])
    return out
