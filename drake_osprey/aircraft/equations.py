"""The nonlinear 6-DOF equations of a fixed-wing aircraft, scalar-generic.

Beard and McLain, *Small Unmanned Aircraft* (2012): kinematics and dynamics eq. (3.14)-(3.17),
the air-relative velocity, airspeed, angle of attack and side slip of eq. (2.7)-(2.8),
forces and moments of eq. (4.18)-(4.20). Every function works on floats, ``AutoDiffXd`` and
``symbolic.Expression`` (numpy ufuncs on object arrays), so the block's Linearize, scalar
conversion and symbolic form all evaluate this one source.

State x (12): north, east, down position p_n, p_e, p_d (m, NED), body velocity u, v, w (m/s),
Euler angles phi, theta, psi (rad, roll-pitch-yaw 3-2-1; singular at theta = +-90 deg),
body rates p, q, r (rad/s). Input (4): elevator, throttle, aileron, rudder (rad; throttle the
fraction in [0, 1]). Wind (6): the steady wind in NED (m/s) and the gust / turbulence in body
axes (m/s), eq. (2.10). Stall is left out: the lift and drag coefficients are linear in the
angle of attack (C_L = C_L_0 + C_L_alpha alpha, C_D = C_D_0 + C_D_alpha alpha), valid
below the stall angle only.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from drake_osprey.aircraft.parameters import AircraftParameters

__all__ = [
    "ALL_FORCES",
    "STATE_NAMES",
    "AirData",
    "Switches",
    "air_data",
    "body_to_inertial",
    "forces_and_moments",
    "outputs",
    "sixdof_derivatives",
]

#: the 12 states of the 6-DOF block, in order
STATE_NAMES = ("p_n", "p_e", "p_d", "u", "v", "w", "phi", "theta", "psi", "p", "q", "r")
#: the paper's outputs read from the 6-DOF state: pitch rate, airspeed, roll rate, yaw rate
OUTPUT_NAMES = ("pitch_rate", "velocity", "roll_rate", "yaw_rate")


class Switches(NamedTuple):
    """Which forces act (all True for flight; False to check the rigid-body part alone)."""

    aerodynamics: bool = True
    thrust: bool = True
    gravity: bool = True


#: every force on: flight
ALL_FORCES = Switches()


class AirData(NamedTuple):
    """Air-relative velocity in body axes (m/s), airspeed Va (m/s), alpha and beta (rad)."""

    u_r: object
    v_r: object
    w_r: object
    Va: object
    alpha: object
    beta: object


def body_to_inertial(phi, theta, psi) -> np.ndarray:
    """R_b^v of eq. (2.5)-(2.6) transposed: body-axes vector -> NED (3 x 3)."""
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    return np.array(
        [
            [ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
            [ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp],
            [-st, sf * ct, cf * ct],
        ]
    )


def air_data(x, wind) -> AirData:
    """Eq. (2.7)-(2.8), (2.10): V_a = V_body - (R^T w_steady + w_gust); Va (m/s), alpha
    and beta (rad) from the 12-state x (state units: m, m/s, rad, rad/s) and the wind (m/s)."""
    R = body_to_inertial(x[6], x[7], x[8])
    steady_body = R.T @ np.asarray(wind[0:3])
    u_r = x[3] - steady_body[0] - wind[3]
    v_r = x[4] - steady_body[1] - wind[4]
    w_r = x[5] - steady_body[2] - wind[5]
    Va = np.sqrt(u_r * u_r + v_r * v_r + w_r * w_r)
    return AirData(u_r, v_r, w_r, Va, np.arctan2(w_r, u_r), np.arcsin(v_r / Va))


def forces_and_moments(P: AircraftParameters, x, delta, wind, switches: Switches = ALL_FORCES):
    """Body-axes force (N) and moment (N m) of eq. (4.18)-(4.20): gravity, aerodynamics
    (linear lift and drag in alpha, no stall) and the propeller, in the air-relative frame;
    x in state units (m, m/s, rad, rad/s), delta in rad (throttle dimensionless), wind m/s."""
    phi, theta = x[6], x[7]
    p, q, r = x[9], x[10], x[11]
    de, dt, da, dr = delta[0], delta[1], delta[2], delta[3]
    zero = 0.0 * x[3]
    fx = fy = fz = ell = m = n = zero
    if switches.gravity:
        mg = P.mass * P.gravity
        fx = fx - mg * np.sin(theta)
        fy = fy + mg * np.cos(theta) * np.sin(phi)
        fz = fz + mg * np.cos(theta) * np.cos(phi)
    a = air_data(x, wind)
    if switches.aerodynamics:
        qbar_S = 0.5 * P.rho * a.Va * a.Va * P.S
        ca, sa = np.cos(a.alpha), np.sin(a.alpha)
        C_L = P.C_L_0 + P.C_L_alpha * a.alpha
        C_D = P.C_D_0 + P.C_D_alpha * a.alpha
        cq = P.c * q / (2.0 * a.Va)
        bp, br = P.b * p / (2.0 * a.Va), P.b * r / (2.0 * a.Va)
        lift = C_L + P.C_L_q * cq + P.C_L_delta_e * de
        drag = C_D + P.C_D_q * cq + P.C_D_delta_e * de
        fx = fx + qbar_S * (-drag * ca + lift * sa)
        fz = fz + qbar_S * (-drag * sa - lift * ca)
        fy = fy + qbar_S * (
            P.C_Y_0 + P.C_Y_beta * a.beta + P.C_Y_p * bp + P.C_Y_r * br
            + P.C_Y_delta_a * da + P.C_Y_delta_r * dr
        )  # fmt: skip
        ell = ell + qbar_S * P.b * (
            P.C_ell_0 + P.C_ell_beta * a.beta + P.C_ell_p * bp + P.C_ell_r * br
            + P.C_ell_delta_a * da + P.C_ell_delta_r * dr
        )  # fmt: skip
        m = m + qbar_S * P.c * (
            P.C_m_0 + P.C_m_alpha * a.alpha + P.C_m_q * cq + P.C_m_delta_e * de
        )
        n = n + qbar_S * P.b * (
            P.C_n_0 + P.C_n_beta * a.beta + P.C_n_p * bp + P.C_n_r * br
            + P.C_n_delta_a * da + P.C_n_delta_r * dr
        )  # fmt: skip
    if switches.thrust:
        # eq. (4.18)-(4.19): thrust from the pressure jump across the propeller disc
        k = P.k_motor * dt
        fx = fx + 0.5 * P.rho * P.S_prop * P.C_prop * (k * k - a.Va * a.Va)
        ell = ell - P.k_T_p * (P.k_Omega * dt) ** 2
    return np.array([fx, fy, fz]), np.array([ell, m, n])


def sixdof_derivatives(P: AircraftParameters, x, delta, wind, switches: Switches = ALL_FORCES):
    """xdot of eq. (3.14)-(3.17) for the 12-state x (state units: m, m/s, rad, rad/s; module
    docstring), inputs delta (rad; throttle dimensionless) and wind (m/s)."""
    force, moment = forces_and_moments(P, x, delta, wind, switches)
    u, v, w = x[3], x[4], x[5]
    phi, theta, psi = x[6], x[7], x[8]
    p, q, r = x[9], x[10], x[11]
    position_rate = body_to_inertial(phi, theta, psi) @ np.array([u, v, w])
    g1, g2, g3, g4, g5, g6, g7, g8 = P.gammas()
    sf, cf = np.sin(phi), np.cos(phi)
    tt, ct = np.tan(theta), np.cos(theta)
    ell, m, n = moment
    return np.array(
        [
            position_rate[0],
            position_rate[1],
            position_rate[2],
            r * v - q * w + force[0] / P.mass,
            p * w - r * u + force[1] / P.mass,
            q * u - p * v + force[2] / P.mass,
            p + q * sf * tt + r * cf * tt,
            q * cf - r * sf,
            (q * sf + r * cf) / ct,
            g1 * p * q - g2 * q * r + g3 * ell + g4 * n,
            g5 * p * r - g6 * (p * p - r * r) + m / P.Jy,
            g7 * p * q - g1 * q * r + g4 * ell + g8 * n,
        ]
    )


def outputs(x, wind) -> np.ndarray:
    """The paper's outputs from the 6-DOF state: [q (rad/s), Va (m/s), p (rad/s), r (rad/s)]."""
    return np.array([x[10], air_data(x, wind).Va, x[9], x[11]])
