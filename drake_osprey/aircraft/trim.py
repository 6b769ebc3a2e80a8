"""Trim for steady, wings-level, straight and level flight: :func:`trim_level_flight`.

Unknowns: angle of attack alpha, side slip beta, bank phi and the four inputs; the state is
u = Va cos(alpha) cos(beta), v = Va sin(beta), w = Va sin(alpha) cos(beta), theta = alpha
(flight-path angle 0), p = q = r = 0, so the climb rate and the attitude rates vanish by
construction. The conditions: the body accelerations u', v', w' and the angular
accelerations p', q', r' vanish (forces and moments balance), and beta = 0 (coordinated
flight: level flight with a steady side slip, cross-controlled and banked, would balance as
well). Solved as a Drake ``MathematicalProgram`` (the conditions as a nonlinear equality
constraint evaluated on AutoDiffXd, the inputs bounded by the actuator limits) by SNOPT,
which the drake wheel ships (IPOPT when SNOPT is not available); the residual (the
2-norm of the conditions) is reported and checked.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from drake_osprey.aircraft.equations import air_data, sixdof_derivatives
from drake_osprey.aircraft.parameters import AircraftParameters

__all__ = ["BALANCED", "Trim", "trim_level_flight"]

#: the derivatives that vanish in trim beyond those that vanish by construction: u, v, w,
#: p, q, r
BALANCED = (3, 4, 5, 9, 10, 11)


class Trim(NamedTuple):
    """A trim point: state x (12, module ``equations`` layout), inputs (elevator, throttle,
    aileron, rudder), alpha and beta (rad), airspeed (m/s), altitude (m), the residual (the
    2-norm of the balanced derivatives, in m/s^2 and rad/s^2, and of beta) and the solver's
    name."""

    x: np.ndarray
    inputs: np.ndarray
    alpha: float
    beta: float
    airspeed: float
    altitude: float
    residual: float
    solver: str = ""


def _state(unknowns, airspeed: float, altitude: float) -> np.ndarray:
    """The 12-state x of the unknowns [alpha, beta, phi, ...] (any scalar type)."""
    alpha, beta, phi = unknowns[0], unknowns[1], unknowns[2]
    zero = 0.0 * alpha
    return np.array(
        [
            zero,
            zero,
            zero - altitude,
            airspeed * np.cos(alpha) * np.cos(beta),
            airspeed * np.sin(beta),
            airspeed * np.sin(alpha) * np.cos(beta),
            phi,
            alpha,  # flight-path angle 0
            zero,
            zero,
            zero,
            zero,
        ]
    )


def _conditions(P: AircraftParameters, z, airspeed: float, altitude: float) -> np.ndarray:
    x = _state(z, airspeed, altitude)
    xdot = sixdof_derivatives(P, x, z[3:7], np.zeros(6))
    return np.array([*(xdot[i] for i in BALANCED), z[1]])


def trim_level_flight(
    P: AircraftParameters,
    airspeed: float,
    altitude: float = 100.0,
    *,
    tolerance: float = 1e-12,
    residual_limit: float = 1e-8,
) -> Trim:
    """Trims ``P`` at ``airspeed`` (m/s) and ``altitude`` (m) in still air; ``tolerance``: the
    solver's feasibility tolerance. Raises ValueError when no trim is found with the inputs
    inside the actuator limits or the residual exceeds ``residual_limit``."""
    from pydrake.solvers import (
        IpoptSolver,
        MathematicalProgram,
        SnoptSolver,
        SolverOptions,
    )

    if not (np.isfinite(airspeed) and airspeed > 0):
        raise ValueError(f"airspeed: must be positive and finite (m/s), got {airspeed}")
    limits = P.actuator_limits
    prog = MathematicalProgram()
    z = prog.NewContinuousVariables(7, "z")
    prog.AddBoundingBoxConstraint(
        [-0.5, -0.5, -0.5, *limits.lower], [0.5, 0.5, 0.5, *limits.upper], z
    )
    prog.AddConstraint(
        lambda v: _conditions(P, v, airspeed, altitude), np.zeros(7), np.zeros(7), z
    )
    throttle = 0.5 * (limits.lower[1] + limits.upper[1])
    prog.SetInitialGuess(z, [0.05, 0.0, 0.0, 0.0, throttle, 0.0, 0.0])
    solver = (
        SnoptSolver() if SnoptSolver().available() and SnoptSolver().enabled() else IpoptSolver()
    )
    options = SolverOptions()
    options.SetOption(SnoptSolver.id(), "Major feasibility tolerance", tolerance)
    options.SetOption(SnoptSolver.id(), "Major optimality tolerance", tolerance)
    options.SetOption(IpoptSolver.id(), "tol", tolerance)
    result = solver.Solve(prog, None, options)
    solution = result.GetSolution(z)
    norm = float(np.linalg.norm(_conditions(P, solution, airspeed, altitude)))
    if not result.is_success() or norm > residual_limit:
        raise ValueError(
            f"airspeed: no level-flight trim at {airspeed:g} m/s within the actuator limits "
            f"(residual {norm:.3g}, {result.get_solver_id().name()})"
        )
    x = _state(solution, airspeed, altitude)
    a = air_data(x, np.zeros(6))
    return Trim(
        x,
        np.array(solution[3:7]),
        float(a.alpha),
        float(a.beta),
        float(airspeed),
        float(altitude),
        norm,
        result.get_solver_id().name(),
    )
