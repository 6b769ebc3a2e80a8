"""Dryden turbulence (MIL-F-8785C / MIL-HDBK-1797, low altitude) as Drake linear systems.

Low-altitude model (altitude h below 1000 ft, h in ft in the formulas): scale lengths
L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2; intensities sigma_w = 0.1 W20,
sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4, with the wind speed at 20 ft W20 of
15 kt (light), 30 kt (moderate) and 45 kt (severe). Shaping filters, driven by unit-intensity
white noise n (E[n(t) n(t + tau)] = delta(tau)), so that each output has variance sigma^2::

    H_u(s) = sigma_u sqrt(2 L_u / V) / (1 + s L_u / V)
    H_v(s) = sigma_v sqrt(L_v / V) (1 + sqrt(3) s L_v / V) / (1 + s L_v / V)^2   (and H_w)

The white noise is a Drake ``RandomSource`` (Gaussian, unit variance, held for
``sample_period`` s) scaled by 1 / sqrt(sample_period): white for frequencies well below
1 / sample_period. The filters are one Drake ``LinearSystem``; the turbulence is frozen
(Taylor's hypothesis) at the trim airspeed V. Outputs: the gust velocity along body x, y, z
(m/s), as the aircraft's wind input takes it.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

__all__ = [
    "DRYDEN_LEVELS",
    "DrydenTurbulence",
    "add_dryden_turbulence",
    "dryden_filters",
    "dryden_turbulence",
]

FOOT = 0.3048  # m
KNOT = 0.514444  # m/s
#: W20, the wind speed at 20 ft (knots), of the MIL-F-8785C low-altitude levels
DRYDEN_LEVELS = {"light": 15.0, "moderate": 30.0, "severe": 45.0}


class DrydenTurbulence(NamedTuple):
    """Intensities sigma_u, sigma_v, sigma_w (m/s) and scale lengths L_u, L_v, L_w (m)."""

    sigma: tuple[float, float, float]
    length: tuple[float, float, float]


def dryden_turbulence(level: str, altitude: float, intensity: float = 1.0) -> DrydenTurbulence:
    """The MIL-F-8785C low-altitude intensities and scale lengths at ``altitude`` (m, clipped
    to the model's range 10 ft ... 1000 ft) for ``level`` light, moderate or severe, the
    intensities multiplied by ``intensity`` (dimensionless, >= 0; 1: the standard's), a
    continuous scale between and beyond the levels (the scale lengths do not change)."""
    if level not in DRYDEN_LEVELS:
        raise ValueError(f"turbulence: must be one of {', '.join(DRYDEN_LEVELS)}, got {level!r}")
    if not (math.isfinite(intensity) and intensity >= 0):
        raise ValueError(f"turbulence_intensity: must be a non-negative factor, got {intensity}")
    h = min(max(altitude / FOOT, 10.0), 1000.0)  # ft
    factor = 0.177 + 0.000823 * h
    sigma_w = 0.1 * DRYDEN_LEVELS[level] * KNOT * intensity
    sigma_uv = sigma_w / factor**0.4
    L_uv = h / factor**1.2 * FOOT
    return DrydenTurbulence((sigma_uv, sigma_uv, sigma_w), (L_uv, L_uv, h * FOOT))


def dryden_filters(turbulence: DrydenTurbulence, airspeed: float):
    """(A, B, C, D) of the three shaping filters (5 states) from unit-intensity white noise
    (3) to the gust velocity along body x, y, z (m/s)."""
    (su, sv, sw), (Lu, Lv, Lw) = turbulence.sigma, turbulence.length
    V = float(airspeed)
    A = np.zeros((5, 5))
    B = np.zeros((5, 3))
    C = np.zeros((3, 5))
    # u: first order, x' = -(V/L) x + n, y = sigma sqrt(2 L / V) (V / L) x
    A[0, 0] = -V / Lu
    B[0, 0] = 1.0
    C[0, 0] = su * math.sqrt(2.0 * Lu / V) * V / Lu
    # v, w: K (1 + sqrt(3) T s) / (1 + T s)^2 in controllable form, T = L / V
    for row, (sigma, L) in ((1, (sv, Lv)), (2, (sw, Lw))):
        T = L / V
        k = sigma * math.sqrt(L / V)
        i = 1 + 2 * (row - 1)
        A[i, i + 1] = 1.0
        A[i + 1, i] = -1.0 / T**2
        A[i + 1, i + 1] = -2.0 / T
        B[i + 1, row] = 1.0
        C[row, i] = k / T**2
        C[row, i + 1] = k * math.sqrt(3.0) / T
    return A, B, C, np.zeros((3, 3))


def add_dryden_turbulence(
    builder,
    level: str,
    altitude: float,
    airspeed: float,
    sample_period: float = 0.01,
    intensity: float = 1.0,
):
    """Adds RandomSource -> Dryden filters to ``builder`` (the ``level``'s intensities times
    ``intensity``, :func:`dryden_turbulence`); returns (output port of the gust
    velocity along body x, y, z in m/s, the RandomSource). Seed the source through its
    ``SetRandomContext`` (:func:`drake_osprey.loop.sixdof_run.seed_turbulence`)."""
    from pydrake.common import RandomDistribution
    from pydrake.systems.primitives import LinearSystem, RandomSource

    if not (math.isfinite(sample_period) and sample_period > 0):
        raise ValueError(f"sample_period: must be positive (s), got {sample_period}")
    A, B, C, D = dryden_filters(dryden_turbulence(level, altitude, intensity), airspeed)
    source = builder.AddNamedSystem(
        "turbulence_noise", RandomSource(RandomDistribution.kGaussian, 3, sample_period)
    )
    filters = builder.AddNamedSystem(
        "dryden_filters", LinearSystem(A, B / math.sqrt(sample_period), C, D)
    )
    builder.Connect(source.get_output_port(), filters.get_input_port())
    return filters.get_output_port(), source
