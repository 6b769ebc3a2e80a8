"""Each block against a direct numpy evaluation of the paper's equations.

The numpy references below are written from the paper (eq. 1, 8, 9, 19, 23, 24, 50, 51, 53)
with the paper's printed numbers, independently of drake_osprey.equations.
"""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, Linearize

from drake_osprey.lemma1 import sdu_factorize
from drake_osprey.systems.analytic_controller import AnalyticOptimalController
from drake_osprey.systems.gust import DiscreteGust
from drake_osprey.systems.plant import AircraftPlant
from drake_osprey.systems.reference_command import ReferenceCommand
from drake_osprey.systems.robust_controller import RobustOptimalController

RNG = np.random.default_rng(20261213)


def f_paper(x):
    """Eq. (50) without the gust."""
    f = np.zeros(8)
    f[0] = -9.81 * math.sin(x[3])
    f[4] = 0.39 * math.sin(x[7])
    return f


def gust_paper(d_g):
    """Eq. (51) with U_ds = 10.12, H = 15.24, V0 = 25, for 0 <= d_g <= 2H."""
    if not 0 <= d_g <= 2 * 15.24:
        return np.zeros(8)
    scale = 10.12 / (2 * 25.0) * (1 - math.cos(math.pi * d_g / 15.24))
    return scale * np.array([-11.1, 7.2, 37.4, 0, 0, 0, 0, 0])


def u_m_paper(t):
    """Eq. (53) with u_s(t) = 1 for t >= 0."""
    us = lambda s: 1.0 if s >= 0 else 0.0  # noqa: E731
    return np.array(
        [
            0.2 * (us(t - 2) - us(t - 4)),
            3.0,
            0.2 * (us(t - 4) - us(t - 6)),
            0.2 * math.sin(t) * (us(t - 6) - us(t - 10)),
        ]
    )


def _eval_with_inputs(system, inputs, state=None, time=0.0):
    context = system.CreateDefaultContext()
    context.SetTime(time)
    for name, value in inputs.items():
        system.GetInputPort(name).FixValue(context, value)
    if state is not None:
        context.SetContinuousState(state)
    return context


def test_plant_derivatives_eq1(paper):
    model = paper.model
    plant = AircraftPlant(model)
    for _ in range(5):
        x = RNG.normal(size=8)
        u = RNG.normal(size=4)
        d = RNG.normal(size=8)
        context = _eval_with_inputs(plant, {"control": u, "disturbance": d}, x)
        xdot = plant.EvalTimeDerivatives(context).CopyToVector()
        np.testing.assert_allclose(
            xdot, model.A_matrix @ x + f_paper(x) + model.B_matrix @ u + d, rtol=1e-13, atol=1e-13
        )
        y = plant.GetOutputPort("output").Eval(context)
        np.testing.assert_allclose(y, [x[2], x[0], x[5], x[6]], rtol=0, atol=0)
        np.testing.assert_allclose(plant.GetOutputPort("state").Eval(context), x)


def test_plant_matrices_are_eq49(paper):
    A = paper.model.A_matrix
    np.testing.assert_array_equal(A[0, :4], [-0.15, 11.08, 0.08, 0])
    np.testing.assert_array_equal(A[2, :4], [0, -37.35, -9.96, 0])
    np.testing.assert_array_equal(A[6, 4:], [17.03, -0.10, -0.97, 0])
    np.testing.assert_array_equal(A[:4, 4:], np.zeros((4, 4)))
    B = paper.model.B_matrix
    np.testing.assert_array_equal(B[:4, :2], [[3e-3, 0.06], [1e-5, 1e-4], [0.98, 0], [0, 0]])
    np.testing.assert_array_equal(B[4:, 2:], [[0, 0], [1.5, -0.02], [-0.09, 0.17], [0, 0]])
    np.testing.assert_array_equal(paper.initial_state, [1, 0, 0.2, 0, 0, 0.2, 0.2, 0])


def test_gust_eq51(paper):
    gust = DiscreteGust(paper.gust, 8)
    for d_g in [0.0, 3.0, 15.24, 20.0, 30.48, 31.0, -1.0]:
        v = RNG.normal()
        context = _eval_with_inputs(gust, {"velocity": [v]}, [d_g], time=1.0)
        g = gust.GetOutputPort("disturbance").Eval(context)
        np.testing.assert_allclose(g, gust_paper(d_g), rtol=1e-13, atol=1e-14)
        rate = gust.EvalTimeDerivatives(context).CopyToVector()[0]
        expected = v if d_g < 2 * 15.24 else 0.0  # integrates v while d_g < 2H
        assert rate == pytest.approx(expected, abs=1e-15)
    # The peak of eq. (51): U_ds / V0 times the direction, at d_g = H.
    context = _eval_with_inputs(gust, {"velocity": [1.0]}, [15.24], time=1.0)
    g = gust.GetOutputPort("disturbance").Eval(context)
    assert g[2] == pytest.approx(10.12 / 25.0 * 37.4, rel=1e-13)


def test_gust_airspeed_option_and_onset(paper):
    import dataclasses

    params = dataclasses.replace(paper.gust, distance_rate="airspeed", onset_time=2.0)
    gust = DiscreteGust(params, 8)
    before = _eval_with_inputs(gust, {"velocity": [1.5]}, [0.0], time=1.0)
    assert gust.EvalTimeDerivatives(before).CopyToVector()[0] == 0.0
    after = _eval_with_inputs(gust, {"velocity": [1.5]}, [0.0], time=2.5)
    assert gust.EvalTimeDerivatives(after).CopyToVector()[0] == pytest.approx(26.5)


def test_reference_command_eq53(paper):
    schedule = paper.reference_command
    block = ReferenceCommand(schedule)
    context = block.CreateDefaultContext()
    for t in [0.0, 1.0, 1.999, 2.0, 3.0, 4.0, 5.0, 6.0, 7.3, 9.99, 10.0, 15.0]:
        context.SetTime(t)
        np.testing.assert_allclose(
            block.GetOutputPort("reference_command").Eval(context), u_m_paper(t), atol=1e-15
        )
    assert schedule.switching_times() == (2.0, 4.0, 6.0, 10.0)


def _controller_reference(K, beta, Lambda, R, D, y, y_m, z_e, z_s, e0, include=True):
    """Eq. (23)-(24) in numpy."""
    e = y - y_m
    w_hat = K @ (e - e0 + Lambda @ z_e) + beta @ z_s
    u = -D @ w_hat - (D @ np.linalg.solve(R, e) if include else 0)
    return u, w_hat, e


@pytest.mark.parametrize("kind", ["robust_optimal", "robust"])
@pytest.mark.parametrize("sign", ["exact", "boundary_layer"])
def test_controller_eq23_24(paper, kind, sign):
    import dataclasses

    params = dataclasses.replace(paper.controller, kind=kind, sign=sign)
    R = np.diag(RNG.uniform(0.1, 10, size=4))
    weights = dataclasses.replace(
        paper.weights, R=tuple(map(tuple, R)), Q=tuple(map(tuple, np.linalg.inv(R)))
    )
    D = np.diag([1.0, -1.0, 1.0, -1.0])  # a general D, not only the Osprey's identity
    K = np.array(params.K)
    beta = np.array(params.beta)
    Lambda = np.array(params.Lambda)
    python_block = RobustOptimalController(D, params, weights)
    for _ in range(5):
        y, y_m, z_e, z_s, e0 = (RNG.normal(size=4) for _ in range(5))
        u, w_hat, e = _controller_reference(
            K, beta, Lambda, R, D, y, y_m, z_e, z_s, e0, include=kind != "robust"
        )
        ports = {"output": y, "reference_output": y_m}
        ctx = _eval_with_inputs(python_block, ports, np.concatenate([z_e, z_s, e0]))
        np.testing.assert_allclose(python_block.GetOutputPort("control").Eval(ctx), u, rtol=1e-12)
        np.testing.assert_allclose(
            python_block.GetOutputPort("w_hat").Eval(ctx), w_hat, rtol=1e-12
        )
        np.testing.assert_allclose(python_block.GetOutputPort("tracking_error").Eval(ctx), e)
        xdot = python_block.EvalTimeDerivatives(ctx).CopyToVector()
        sgn = np.sign(e) if sign == "exact" else np.tanh(e / params.boundary_layer_width)
        np.testing.assert_allclose(xdot, np.concatenate([e, sgn, np.zeros(4)]), rtol=1e-12)


def test_controller_captures_initial_error(paper):
    S, D, U = sdu_factorize(paper.model.C_matrix @ paper.model.B_matrix)
    block = RobustOptimalController(D, paper.controller, paper.weights)
    builder = DiagramBuilder()
    controller = builder.AddSystem(block)
    y = np.array([0.3, 1.0, -0.2, 0.5])
    y_m = np.array([0.1, -0.4, 0.0, 0.2])
    for port, value in (("output", y), ("reference_output", y_m)):
        source = builder.AddSystem(ConstantVectorSource(value))
        builder.Connect(source.get_output_port(), controller.GetInputPort(port))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.Initialize()
    ctx = controller.GetMyContextFromRoot(simulator.get_context())
    # At t = 0: e - e(0) = 0 and both integrals are 0, so w_hat = 0 and u = -D R^-1 e.
    np.testing.assert_allclose(controller.GetOutputPort("w_hat").Eval(ctx), 0, atol=1e-15)
    np.testing.assert_allclose(
        controller.GetOutputPort("control").Eval(ctx), -D @ (y - y_m), atol=1e-15
    )


def _analytic_reference(paper, x, x_m, u_m, d):
    """Eq. (8) and (9) with (19), solved as one 2m linear system for (w, u)."""
    C, A, B = paper.model.C_matrix, paper.model.A_matrix, paper.model.B_matrix
    A_m, B_m = paper.reference_model.A_m_matrix, paper.reference_model.B_m_matrix
    S, D, U = sdu_factorize(C @ B)
    M = np.linalg.inv(S)
    R_inv = np.linalg.inv(paper.weights.R_matrix)
    e = C @ (x - x_m)
    w0 = M @ C @ (A @ x + f_paper(x) + d) - M @ C @ A_m @ x_m - M @ C @ B_m @ u_m
    m = 4
    # w - D (U - I) u = w0 ;  D w + u = -D R^-1 e
    lhs = np.block([[np.eye(m), -D @ (U - np.eye(m))], [D, np.eye(m)]])
    rhs = np.concatenate([w0, -D @ R_inv @ e])
    sol = np.linalg.solve(lhs, rhs)
    return sol[:m], sol[m:]


def test_analytic_controller_eq8_9(paper):
    block = AnalyticOptimalController(paper.model, paper.reference_model, paper.weights)
    for _ in range(5):
        x, x_m, d = RNG.normal(size=8), RNG.normal(size=8), RNG.normal(size=8)
        u_m = RNG.normal(size=4)
        context = _eval_with_inputs(
            block, {"state": x, "reference_state": x_m, "reference_command": u_m, "disturbance": d}
        )
        w, u_star = _analytic_reference(paper, x, x_m, u_m, d)
        np.testing.assert_allclose(block.GetOutputPort("w").Eval(context), w, rtol=1e-10)
        np.testing.assert_allclose(
            block.GetOutputPort("optimal_control").Eval(context), u_star, rtol=1e-10
        )


def test_linearize_plant(paper):
    model = paper.model
    plant = AircraftPlant(model)
    for _ in range(3):
        x = RNG.normal(size=8)
        context = _eval_with_inputs(
            plant, {"control": RNG.normal(size=4), "disturbance": RNG.normal(size=8)}, x
        )
        linear = Linearize(
            plant,
            context,
            input_port_index=plant.GetInputPort("control").get_index(),
            equilibrium_check_tolerance=np.inf,
        )
        df_dx = np.zeros((8, 8))
        df_dx[0, 3] = -9.81 * math.cos(x[3])
        df_dx[4, 7] = 0.39 * math.cos(x[7])
        np.testing.assert_allclose(linear.A(), model.A_matrix + df_dx, rtol=1e-13, atol=1e-14)
        np.testing.assert_allclose(linear.B(), model.B_matrix, rtol=1e-13, atol=1e-14)
        np.testing.assert_allclose(linear.C(), model.C_matrix)


@pytest.mark.parametrize(
    "make",
    [
        lambda p: AircraftPlant(p.model),
        lambda p: DiscreteGust(p.gust, 8),
        lambda p: ReferenceCommand(p.reference_command),
        lambda p: RobustOptimalController(np.eye(4), p.controller, p.weights),
        lambda p: AnalyticOptimalController(p.model, p.reference_model, p.weights),
    ],
    ids=["plant", "gust", "reference_command", "controller", "analytic"],
)
def test_scalar_conversion(paper, make):
    system = make(paper)
    assert system.ToAutoDiffXd() is not None
    symbolic = system.ToSymbolic()
    context = symbolic.CreateDefaultContext()
    for i in range(symbolic.num_input_ports()):
        symbolic.get_input_port(i).FixValue(context, np.zeros(symbolic.get_input_port(i).size()))
    for i in range(symbolic.num_output_ports()):
        symbolic.get_output_port(i).Eval(context)


def test_default_states(paper):
    from drake_osprey.systems.reference_model import ReferenceModel

    plant = AircraftPlant(paper.model, paper.initial_state_vector)
    state = plant.CreateDefaultContext().get_continuous_state_vector().CopyToVector()
    np.testing.assert_array_equal(state, [1, 0, 0.2, 0, 0, 0.2, 0.2, 0])
    reference = ReferenceModel(paper.reference_model, paper.model.C_matrix)
    state = reference.CreateDefaultContext().get_continuous_state_vector().CopyToVector()
    np.testing.assert_array_equal(state, np.zeros(8))


def test_K_from_eq25():
    from drake_osprey.equations import K_from_eq25

    K = np.array(K_from_eq25(299.0, [0.5, 2.0, 3.0]))
    np.testing.assert_array_equal(K, np.diag([300.5, 302.0, 303.0, 300.0]))
    with pytest.raises(ValueError, match=r"k_d\[1\]: must be positive"):
        K_from_eq25(299.0, [0.5, -2.0, 3.0])
