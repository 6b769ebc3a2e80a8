"""The 6-DOF aircraft linearized at a trim: Drake's ``Linearize`` of
:class:`~drake_osprey.systems.aircraft6dof.FixedWingAircraft`, reduced to the paper's form.

The linear model keeps the 8 states that the others' derivatives depend on, as deviations
from trim, in an order whose outputs sit where the paper's do (eq. 48-49):
x = [u, w, q, theta, v, p, r, phi] (m/s, m/s, rad/s, rad, m/s, rad/s, rad/s, rad); the
positions and the heading psi are left out (no derivative depends on them in still air with
constant density). Inputs: elevator, throttle, aileron, rudder; outputs (C from the output
choice, linearized by Drake too): pitch rate q, airspeed Va, roll rate p, yaw rate r.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from drake_osprey.aircraft.equations import OUTPUT_NAMES
from drake_osprey.aircraft.parameters import INPUT_NAMES, AircraftParameters
from drake_osprey.aircraft.trim import Trim

__all__ = [
    "ATTITUDE_COLUMNS",
    "LINEAR_STATES",
    "LinearAircraft",
    "linear_model",
    "linearize_at_trim",
]

#: the linear model's states: their indices in the 6-DOF state and their names
LINEAR_STATES = (3, 5, 10, 7, 4, 9, 11, 6)
LINEAR_STATE_NAMES = ("u", "w", "q", "theta", "v", "p", "r", "phi")
OUTPUT_UNITS = ("rad/s", "m/s", "rad/s", "rad/s")


class LinearAircraft(NamedTuple):
    """A, B, C of the 8-state model and A, B, C of the full 12-state linearization."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    A_full: np.ndarray
    B_full: np.ndarray
    C_full: np.ndarray


def linearize_at_trim(P: AircraftParameters, trim: Trim) -> LinearAircraft:
    """Drake's ``Linearize`` of the 6-DOF block at ``trim`` (still air), reduced."""
    from pydrake.systems.primitives import Linearize

    from drake_osprey.systems.aircraft6dof import FixedWingAircraft

    plant = FixedWingAircraft(P, trim.x)
    context = plant.CreateDefaultContext()
    plant.get_control_input_port().FixValue(context, trim.inputs)
    plant.get_wind_input_port().FixValue(context, np.zeros(6))
    # the position moves in trim: only the derivatives of LINEAR_STATES vanish there
    lin = Linearize(
        plant,
        context,
        input_port_index=plant.get_control_input_port().get_index(),
        output_port_index=plant.get_output_port_y().get_index(),
        equilibrium_check_tolerance=np.inf,
    )
    keep = list(LINEAR_STATES)
    return LinearAircraft(
        lin.A()[np.ix_(keep, keep)], lin.B()[keep], lin.C()[:, keep], lin.A(), lin.B(), lin.C()
    )


#: the attitude states whose A columns (gravity) become f1 terms: theta, phi
ATTITUDE_COLUMNS = (3, 7)


def linear_model(P: AircraftParameters, trim: Trim):
    """The linearization in the paper's form (eq. 1, 50): :class:`~drake_osprey.scenario
    .AircraftModel` with the gravity columns of the attitude states theta and phi written as
    f1 terms a sin(x_j) (to first order the same A), as the paper writes its gravity terms.
    Then no state integrates into a tracked output without feeding back, and the LQR
    baseline's integral-augmented design is stabilizable."""
    from drake_osprey.scenario import AircraftModel, SinusoidalTerm

    lin = linearize_at_trim(P, trim)
    A = lin.A.copy()
    terms = []
    for j in ATTITUDE_COLUMNS:
        for i in np.flatnonzero(np.abs(A[:, j]) > 1e-12):
            terms.append(SinusoidalTerm(row=int(i), state_index=j, coefficient=float(A[i, j])))
        A[:, j] = 0.0

    def rows(M):
        return tuple(tuple(float(v) for v in row) for row in M)

    return AircraftModel(
        A=rows(A),
        B=rows(lin.B),
        C=rows(lin.C),
        disturbance_terms=tuple(terms),
        state_names=LINEAR_STATE_NAMES,
        input_names=INPUT_NAMES,
        output_names=OUTPUT_NAMES,
        output_units=OUTPUT_UNITS,
    )
