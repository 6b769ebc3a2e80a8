"""Trim for steady, wings-level, straight and level flight: :func:`trim_level_flight`.

Unknowns: angle of attack alpha, side slip beta, bank phi and the four inputs; the state is
u = Va cos(alpha) cos(beta), v = Va sin(beta), w = Va sin(alpha) cos(beta), theta = alpha
(flight-path angle 0), p = q = r = 0. The residual is the 6-DOF derivative of every state but
the north/east position and the heading (which may change in trim) plus the climb rate:
forces and moments balance; and beta = 0 (coordinated flight: level flight with a steady
side slip, cross-controlled and banked, would balance as well). Solved by SciPy's
``least_squares`` (trust-region reflective) to ``tolerance``; the residual norm is
reported and checked.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from drake_osprey.aircraft.equations import air_data, sixdof_derivatives
from drake_osprey.aircraft.parameters import AircraftParameters

__all__ = ["Trim", "trim_level_flight"]

#: the derivatives that vanish in straight and level flight: p_d, u, v, w, phi, theta, p, q, r
BALANCED = (2, 3, 4, 5, 6, 7, 9, 10, 11)


class Trim(NamedTuple):
    """A trim point: state x (12, module ``equations`` layout), inputs (elevator, throttle,
    aileron, rudder), alpha and beta (rad), airspeed (m/s), altitude (m) and the residual norm
    (the 2-norm of the balanced derivatives, in m/s^2, rad/s^2 and m/s, and of beta)."""

    x: np.ndarray
    inputs: np.ndarray
    alpha: float
    beta: float
    airspeed: float
    altitude: float
    residual: float


def _state(unknowns, airspeed: float, altitude: float) -> np.ndarray:
    alpha, beta, phi = unknowns[0], unknowns[1], unknowns[2]
    x = np.zeros(12)
    x[2] = -altitude
    x[3] = airspeed * np.cos(alpha) * np.cos(beta)
    x[4] = airspeed * np.sin(beta)
    x[5] = airspeed * np.sin(alpha) * np.cos(beta)
    x[6] = phi
    x[7] = alpha  # flight-path angle 0
    return x


def trim_level_flight(
    P: AircraftParameters,
    airspeed: float,
    altitude: float = 100.0,
    *,
    tolerance: float = 1e-12,
    residual_limit: float = 1e-8,
) -> Trim:
    """Trims ``P`` at ``airspeed`` (m/s) and ``altitude`` (m) in still air; raises ValueError
    when no trim is found with the inputs inside the actuator limits or the residual exceeds
    ``residual_limit``."""
    from scipy.optimize import least_squares

    if not (np.isfinite(airspeed) and airspeed > 0):
        raise ValueError(f"airspeed: must be positive and finite (m/s), got {airspeed}")
    limits = P.actuator_limits
    wind = np.zeros(6)

    def residual(z):
        x = _state(z, airspeed, altitude)
        balance = sixdof_derivatives(P, x, z[3:7], wind)[list(BALANCED)]
        return np.append(balance, z[1])  # coordinated: zero side slip

    lower = [-0.5, -0.5, -0.5, *limits.lower]
    upper = [0.5, 0.5, 0.5, *limits.upper]
    start = np.array([0.05, 0.0, 0.0, 0.0, 0.5 * (limits.lower[1] + limits.upper[1]), 0.0, 0.0])
    solution = least_squares(
        residual, start, bounds=(lower, upper), xtol=tolerance, ftol=tolerance, gtol=tolerance
    )
    z = solution.x
    norm = float(np.linalg.norm(residual(z)))
    if norm > residual_limit:
        raise ValueError(
            f"airspeed: no level-flight trim at {airspeed:g} m/s within the actuator limits "
            f"(residual {norm:.3g})"
        )
    x = _state(z, airspeed, altitude)
    a = air_data(x, wind)
    return Trim(x, np.array(z[3:7]), float(a.alpha), float(a.beta), airspeed, altitude, norm)
