"""Step-response metrics per output channel and per step segment of the reference.

A step segment is a constant segment (amplitude 0, offset != 0) of u_m (eq. 53) that
starts after t = 0 and ends at a finite time (the paper: pitch 2-4 s, roll 4-6 s). On its
window [start, end) the output y_i steps from y0 = y_m,i(start) to y_f = y_m,i(end) (the
reference model's value, settled), and

- rise time: t(90%) - t(10%) of the way from y0 to y_f, first crossings;
- overshoot: max over the window of (y - y_f) / (y_f - y0), in percent (0 if none);
- settling time (2%): from start to the last time |y - y_f| > 2% |y_f - y0| (0 if never).

Crossing times are linearly interpolated between samples, so non-uniform integrator steps
are handled (python-control's ``step_info`` takes the first sample past a threshold
instead; it is not used here, only compared with in the tests on a fine uniform grid).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["RISE_LIMITS", "SETTLING_THRESHOLD", "step_metrics", "step_response", "step_segments"]

RISE_LIMITS = (0.1, 0.9)
SETTLING_THRESHOLD = 0.02


def step_segments(schedule) -> list[tuple[int, float, float]]:
    """(channel, start, end) of every step segment of a ReferenceSchedule."""
    found = []
    for i, channel in enumerate(schedule.channels):
        for seg in channel:
            if seg.amplitude == 0 and seg.offset != 0 and seg.start > 0 and math.isfinite(seg.end):
                found.append((i, float(seg.start), float(seg.end)))
    return found


def _crossing(t, s, level) -> float | None:
    """First time the normalised response s crosses ``level`` upward (interpolated)."""
    above = np.flatnonzero(s >= level)
    if above.size == 0:
        return None
    k = int(above[0])
    if k == 0:
        return float(t[0])
    s0, s1 = s[k - 1], s[k]
    return float(t[k - 1] + (level - s0) / (s1 - s0) * (t[k] - t[k - 1]))


def step_response(t, y, y0: float, y_final: float, start: float | None = None) -> dict:
    """Rise time (s), overshoot (%) and 2% settling time (s, from ``start``) of samples
    ``y`` at times ``t`` (increasing, not necessarily uniform) stepping from y0 to y_final."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    start = float(t[0]) if start is None else float(start)
    span = y_final - y0
    if span == 0 or t.size < 2:
        return {"rise_time": None, "overshoot": None, "settling_time": None}
    s = (y - y0) / span  # 0 -> 1
    low, high = (_crossing(t, s, level) for level in RISE_LIMITS)
    rise = high - low if low is not None and high is not None else None
    overshoot = max(0.0, float(np.max(s)) - 1.0) * 100.0
    outside = np.abs(s - 1.0) > SETTLING_THRESHOLD
    if not outside.any():
        settling = 0.0
    else:
        k = int(np.flatnonzero(outside)[-1])
        if k == t.size - 1:
            settling = None  # never settles within the window
        else:  # the band is entered between samples k and k + 1
            d0, d1 = abs(s[k] - 1.0), abs(s[k + 1] - 1.0)
            frac = (d0 - SETTLING_THRESHOLD) / (d0 - d1) if d0 != d1 else 1.0
            settling = float(t[k] + frac * (t[k + 1] - t[k])) - start
    return {"rise_time": rise, "overshoot": overshoot, "settling_time": settling}


def step_metrics(result) -> list[dict]:
    """Per step segment of ``result.scenario``'s reference: channel, output name, window and
    :func:`step_response` of y_i (empty entries for a run that stopped before the end)."""
    out = []
    t = result.t
    for channel, start, end in step_segments(result.scenario.reference_command):
        name = result.output_names[channel]
        entry = {"output": name, "channel": channel, "start": start, "end": end}
        inside = (t >= start) & (t < end)
        if t.size < 2 or t[-1] < end or inside.sum() < 2:
            entry.update(rise_time=None, overshoot=None, settling_time=None)
        else:
            ym = result.y_m[:, channel]
            y0 = float(np.interp(start, t, ym))
            y_final = float(ym[inside][-1])
            entry.update(step_response(t[inside], result.y[inside, channel], y0, y_final, start))
        out.append(entry)
    return out
