"""The nonlinear 6-DOF aircraft block, its trim and its linearization, against independent
computations: the trim against the lift/drag/thrust balance in wind axes, Drake's Linearize
against the closed-form coefficients of Beard and McLain (2012) Tables 5.1-5.2, the rigid
body against conservation laws."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import Linearize
from scipy.optimize import fsolve

from drake_osprey.aircraft.equations import Switches
from drake_osprey.aircraft.linear import LINEAR_STATES, linearize_at_trim
from drake_osprey.aircraft.parameters import aerosonde
from drake_osprey.aircraft.trim import trim_level_flight
from drake_osprey.systems.aircraft6dof import FixedWingAircraft

P = aerosonde()
V = 25.0


@pytest.fixture(scope="module")
def trim():
    return trim_level_flight(P, V, 100.0)


def test_trim_residual_and_hand_balance(trim):
    assert trim.residual < 1e-10
    # wind axes, level flight (gamma = 0, theta = alpha): C_m = 0 gives the elevator,
    # thrust along body x: T cos(alpha) = D, L + T sin(alpha) = m g
    qS = 0.5 * P.rho * V**2 * P.S

    def elevator(a):
        return -(P.C_m_0 + P.C_m_alpha * a) / P.C_m_delta_e

    def balance(z):
        a, dt = z
        de = elevator(a)
        L = qS * (P.C_L_0 + P.C_L_alpha * a + P.C_L_delta_e * de)
        D = qS * (P.C_D_0 + P.C_D_alpha * a + P.C_D_delta_e * de)
        T = 0.5 * P.rho * P.S_prop * P.C_prop * ((P.k_motor * dt) ** 2 - V**2)
        return [T * np.cos(a) - D, L + T * np.sin(a) - P.mass * P.gravity]

    alpha, throttle = fsolve(balance, [0.05, 0.5], xtol=1e-14)
    assert trim.alpha == pytest.approx(alpha, abs=1e-9)
    assert trim.inputs[1] == pytest.approx(throttle, abs=1e-9)
    assert trim.inputs[0] == pytest.approx(elevator(alpha), abs=1e-9)
    assert np.allclose(trim.inputs[2:], 0.0, atol=1e-9) and abs(trim.beta) < 1e-9


def _book_tables(trim):
    """Beard and McLain (2012) Tables 5.1 (lateral) and 5.2 (longitudinal) at the trim,
    with the exact slopes dC_X/dalpha, dC_Z/dalpha (the book freezes cos, sin of alpha*)."""
    u, w = trim.x[3], trim.x[5]
    a, (de, dt) = trim.alpha, trim.inputs[:2]
    m, g, rho, S, b, c, Jy = P.mass, P.gravity, P.rho, P.S, P.b, P.c, P.Jy
    ca, sa = np.cos(a), np.sin(a)
    CL = P.C_L_0 + P.C_L_alpha * a + P.C_L_delta_e * de
    CD = P.C_D_0 + P.C_D_alpha * a + P.C_D_delta_e * de
    CX, CZ = -CD * ca + CL * sa, -CD * sa - CL * ca
    CX_a = -P.C_D_alpha * ca + CD * sa + P.C_L_alpha * sa + CL * ca
    CZ_a = -P.C_D_alpha * sa - CD * ca - P.C_L_alpha * ca + CL * sa
    CX_q, CZ_q = -P.C_D_q * ca + P.C_L_q * sa, -P.C_D_q * sa - P.C_L_q * ca
    CX_de, CZ_de = (
        -P.C_D_delta_e * ca + P.C_L_delta_e * sa,
        -P.C_D_delta_e * sa - P.C_L_delta_e * ca,
    )
    Sp = rho * P.S_prop * P.C_prop
    lon = np.array(
        [
            [u * rho * S / m * CX - rho * S * w * CX_a / (2 * m) - Sp * u / m,
             w * rho * S / m * CX + rho * S * CX_a * u / (2 * m) - Sp * w / m,
             -w + rho * V * S * CX_q * c / (4 * m), -g * np.cos(a)],
            [u * rho * S / m * CZ - rho * S * CZ_a * w / (2 * m),
             w * rho * S / m * CZ + rho * S * CZ_a * u / (2 * m),
             u + rho * V * S * CZ_q * c / (4 * m), -g * np.sin(a)],
            [-rho * S * c * P.C_m_alpha * w / (2 * Jy), rho * S * c * P.C_m_alpha * u / (2 * Jy),
             rho * V * S * c**2 * P.C_m_q / (4 * Jy), 0.0],
            [0.0, 0.0, 1.0, 0.0],
        ]
    )  # fmt: skip
    lon_B = np.array(
        [
            [rho * V**2 * S * CX_de / (2 * m), Sp * P.k_motor**2 * dt / m],
            [rho * V**2 * S * CZ_de / (2 * m), 0.0],
            [rho * V**2 * S * c * P.C_m_delta_e / (2 * Jy), 0.0],
            [0.0, 0.0],
        ]
    )
    g1, g2, g3, g4, g5, g6, g7, g8 = P.gammas()

    def roll(name):  # C_p of Table 5.1: Gamma_3 C_ell + Gamma_4 C_n
        return g3 * getattr(P, f"C_ell_{name}") + g4 * getattr(P, f"C_n_{name}")

    def yaw(name):  # C_r: Gamma_4 C_ell + Gamma_8 C_n
        return g4 * getattr(P, f"C_ell_{name}") + g8 * getattr(P, f"C_n_{name}")

    Va = np.hypot(u, w)
    lat = np.array(
        [
            [rho * S * P.C_Y_beta * Va / (2 * m), w + rho * V * S * b * P.C_Y_p / (4 * m),
             -u + rho * V * S * b * P.C_Y_r / (4 * m), g * np.cos(a)],
            [rho * S * b * roll("beta") * Va / 2, rho * V * S * b**2 * roll("p") / 4,
             rho * V * S * b**2 * roll("r") / 4, 0.0],
            [rho * S * b * yaw("beta") * Va / 2, rho * V * S * b**2 * yaw("p") / 4,
             rho * V * S * b**2 * yaw("r") / 4, 0.0],
            [0.0, 1.0, np.tan(a), 0.0],
        ]
    )  # fmt: skip
    k = rho * V**2 * S / 2
    lat_B = np.array(
        [
            [k * P.C_Y_delta_a / m, k * P.C_Y_delta_r / m],
            [k * b * roll("delta_a"), k * b * roll("delta_r")],
            [k * b * yaw("delta_a"), k * b * yaw("delta_r")],
            [0.0, 0.0],
        ]
    )
    return lon, lon_B, lat, lat_B


def test_linearize_matches_book_coefficients_entry_by_entry(trim):
    lin = linearize_at_trim(P, trim)
    lon, lon_B, lat, lat_B = _book_tables(trim)
    # the 8 states are [u, w, q, theta | v, p, r, phi]; inputs [de, dt | da, dr]
    np.testing.assert_allclose(lin.A[:4, :4], lon, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(lin.A[4:, 4:], lat, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(lin.B[:4, :2], lon_B, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(lin.B[4:, 2:], lat_B, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(lin.A[:4, 4:], 0.0, atol=1e-8)  # decoupled in level trim
    np.testing.assert_allclose(lin.A[4:, :4], 0.0, atol=1e-8)
    # C from the output choice: q, Va = (u* du + w* dw) / Va*, p, r
    assert lin.C[1, 0] == pytest.approx(trim.x[3] / V) and lin.C[1, 1] == pytest.approx(
        trim.x[5] / V
    )


def test_mode_eigenvalues(trim):
    lin = linearize_at_trim(P, trim)
    lon, _, lat, _ = _book_tables(trim)
    for drake_block, book in ((lin.A[:4, :4], lon), (lin.A[4:, 4:], lat)):
        ours = np.sort_complex(np.linalg.eigvals(drake_block))
        np.testing.assert_allclose(ours, np.sort_complex(np.linalg.eigvals(book)), rtol=1e-6)
    lon_ev = np.linalg.eigvals(lin.A[:4, :4])
    short, phugoid = sorted(lon_ev[lon_ev.imag > 0], key=abs, reverse=True)
    # short period from the two-state approximation [[Z_w, Z_q], [M_w, M_q]] (within 15%)
    sp = np.linalg.eigvals(lon[1:3, 1:3])
    assert abs(short) == pytest.approx(abs(sp[0]), rel=0.15)
    # phugoid: Lanchester's natural frequency sqrt(2) g / V (within 40%: drag damps it)
    assert abs(phugoid) == pytest.approx(np.sqrt(2) * P.gravity / V, rel=0.4)
    lat_ev = np.linalg.eigvals(lin.A[4:, 4:])
    real = np.sort(lat_ev[np.abs(lat_ev.imag) < 1e-9].real)
    roll_mode, spiral = real[0], real[-1]
    assert roll_mode == pytest.approx(lat[1, 1], rel=0.05)  # the roll mode ~ L_p
    assert abs(spiral) < 0.1  # the spiral mode, slow
    dutch = lat_ev[lat_ev.imag > 1e-9]
    assert dutch.size == 1 and abs(dutch[0]) > 3.0  # Dutch roll, an oscillation


def _run(x0, switches, t_final, accuracy=1e-10, parameters=P):
    plant = FixedWingAircraft(parameters, x0, switches)
    simulator = Simulator(plant)
    context = simulator.get_mutable_context()
    plant.get_control_input_port().FixValue(context, np.zeros(4))
    plant.get_wind_input_port().FixValue(context, np.zeros(6))
    simulator.get_mutable_integrator().set_target_accuracy(accuracy)
    simulator.AdvanceTo(t_final)
    return context.get_continuous_state_vector().CopyToVector()


def _inertial(x):
    from drake_osprey.aircraft.equations import body_to_inertial

    return body_to_inertial(x[6], x[7], x[8])


def test_free_rigid_body_conserves_energy_and_angular_momentum():
    x0 = np.zeros(12)
    x0[3:6] = [20.0, 1.0, -2.0]
    x0[6:9] = [0.1, 0.2, 0.3]
    x0[9:12] = [0.5, -0.3, 0.4]
    x = _run(x0, Switches(False, False, False), 2.0)
    J = P.inertia
    for name, f in (
        ("kinetic energy", lambda s: 0.5 * P.mass * s[3:6] @ s[3:6] + 0.5 * s[9:] @ J @ s[9:]),
        ("rotational energy", lambda s: 0.5 * s[9:] @ J @ s[9:]),
    ):
        assert f(x) == pytest.approx(f(x0), rel=1e-6), name
    # the angular momentum is constant in the inertial frame
    np.testing.assert_allclose(
        _inertial(x) @ J @ x[9:], _inertial(x0) @ J @ x0[9:], rtol=1e-5, atol=1e-7
    )
    np.testing.assert_allclose(_inertial(x) @ x[3:6], _inertial(x0) @ x0[3:6], rtol=1e-5)


def test_pure_roll_rate_integrates_to_bank_angle():
    x0 = np.zeros(12)
    x0[3] = 20.0
    x0[9] = 0.3  # p, rad/s; with q = r = 0 and J_xz = 0 nothing changes it (eq. 3.17;
    # J_xz couples a roll rate into pitch: q' = -Gamma_6 p^2)
    symmetric = dataclasses.replace(P, Jxz=0.0)
    x = _run(x0, Switches(False, False, False), 1.5, parameters=symmetric)
    assert x[6] == pytest.approx(0.45, abs=1e-8)
    assert abs(x[7]) < 1e-9 and abs(x[8]) < 1e-9


def test_block_scalar_conversion_and_linearize(trim):
    plant = FixedWingAircraft(P, trim.x)
    assert plant.ToAutoDiffXd() is not None and plant.ToSymbolic() is not None
    context = plant.CreateDefaultContext()
    plant.get_control_input_port().FixValue(context, trim.inputs)
    plant.get_wind_input_port().FixValue(context, np.zeros(6))
    xdot = plant.EvalTimeDerivatives(context).CopyToVector()
    np.testing.assert_allclose(xdot[list(LINEAR_STATES)], 0.0, atol=1e-9)
    lin = Linearize(
        plant,
        context,
        input_port_index=plant.get_control_input_port().get_index(),
        output_port_index=plant.get_output_port_y().get_index(),
        equilibrium_check_tolerance=np.inf,
    )
    assert lin.A().shape == (12, 12) and lin.B().shape == (12, 4)


def test_shipped_scenario_model_is_the_linearization(trim):
    from drake_osprey.loop.sixdof import SHIPPED_SCENARIO
    from drake_osprey.scenario import load_scenario

    scenario = load_scenario(SHIPPED_SCENARIO)
    lin = linearize_at_trim(P, trim)
    A = scenario.model.A_matrix
    for term in scenario.model.disturbance_terms:  # a sin(x_j): a in A to first order
        A[term.row, term.state_index] += term.coefficient
    np.testing.assert_allclose(A, lin.A, rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(scenario.model.B_matrix, lin.B, rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(scenario.model.C_matrix, lin.C, rtol=1e-7, atol=1e-7)


def test_symbolic_form_evaluates_to_the_float_derivatives(trim):
    from pydrake.symbolic import Evaluate, MakeVectorVariable

    plant = FixedWingAircraft(P, trim.x)
    symbolic = plant.ToSymbolic()
    x = MakeVectorVariable(12, "x")
    u = MakeVectorVariable(4, "u")
    w = MakeVectorVariable(6, "w")
    context = symbolic.CreateDefaultContext()
    context.SetContinuousState(x)
    symbolic.get_control_input_port().FixValue(context, u)
    symbolic.get_wind_input_port().FixValue(context, w)
    with np.errstate(invalid="ignore"):  # flags left by Drake's C++ (NaN placeholders)
        xdot = symbolic.EvalTimeDerivatives(context).CopyToVector()
    rng = np.random.default_rng(2)
    x0 = trim.x + rng.uniform(-0.05, 0.05, 12)
    u0 = trim.inputs + rng.uniform(-0.05, 0.05, 4)
    w0 = rng.uniform(-2.0, 2.0, 6)
    env = {**dict(zip(x, x0)), **dict(zip(u, u0)), **dict(zip(w, w0))}
    numeric = FixedWingAircraft(P, x0)
    c = numeric.CreateDefaultContext()
    numeric.get_control_input_port().FixValue(c, u0)
    numeric.get_wind_input_port().FixValue(c, w0)
    np.testing.assert_allclose(
        Evaluate(xdot, env).reshape(-1),
        numeric.EvalTimeDerivatives(c).CopyToVector(),
        rtol=1e-12,
        atol=1e-12,
    )
