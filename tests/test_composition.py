"""Each block alone, wired to Drake primitives, against numpy evaluations of its equation."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from drake_osprey.lemma1 import sdu_factorize
from drake_osprey.scenario import ControllerParameters, Weights, paper_scenario
from drake_osprey.systems.gust import DiscreteGust
from drake_osprey.systems.plant import AircraftPlant
from drake_osprey.systems.reference_command import ReferenceCommand
from drake_osprey.systems.reference_model import ReferenceModel
from drake_osprey.systems.robust_controller import RobustOptimalController

PAPER = paper_scenario()


def _expm(M: np.ndarray) -> np.ndarray:
    """Matrix exponential by scaling and squaring of a Taylor series (no scipy here)."""
    norm = np.linalg.norm(M, 1)
    s = max(0, int(math.ceil(math.log2(norm))) + 1) if norm > 0 else 0
    X = M / 2**s
    result = np.eye(len(M))
    term = np.eye(len(M))
    for k in range(1, 25):
        term = term @ X / k
        result = result + term
    for _ in range(s):
        result = result @ result
    return result


def _simulate(builder, final_time, accuracy=1e-10, initial_states=()):
    """Builds, sets (system, x0) ``initial_states``, runs to ``final_time`` with tight error
    control; returns the diagram and the root context."""
    diagram = builder.Build()
    simulator = Simulator(diagram)
    integrator = simulator.get_mutable_integrator()
    integrator.set_target_accuracy(accuracy)
    root = simulator.get_mutable_context()
    root.SetAccuracy(accuracy)
    for system, x0 in initial_states:
        system.GetMyMutableContextFromRoot(root).SetContinuousState(x0)
    simulator.Initialize()
    simulator.AdvanceTo(final_time)
    return diagram, simulator.get_context()


# ------------------------------------------------------------------ controller alone


def _synthetic_controller(m: int):
    rng = np.random.default_rng(m)

    def diag(v):
        return tuple(tuple(float(v[i]) if i == j else 0.0 for j in range(m)) for i in range(m))

    controller = ControllerParameters(
        K=diag(rng.uniform(1, 5, m)),
        beta=diag(rng.uniform(0.5, 2, m)),
        Lambda=diag(rng.uniform(0.5, 3, m)),
        boundary_layer_width=0.3,
    )
    weights = Weights(Q=diag(np.ones(m) * 2.0), R=diag(np.ones(m) * 0.5))
    D = np.diag([1.0 if i % 2 == 0 else -1.0 for i in range(m)])
    return D, controller, weights


@pytest.mark.parametrize("case", ["paper", "m=3"])
def test_controller_alone_with_constant_ports(case):
    """Constant y, y_m: e is constant, e - e(0) = 0, so eq. (23)-(24) give in closed form
    w_hat(T) = T (K Lambda e + beta tanh(e / eps)) and u = -D w_hat - D R^-1 e."""
    if case == "paper":
        model = PAPER.model
        _, D, _ = sdu_factorize(model.C_matrix @ model.B_matrix)
        controller, weights = PAPER.controller, PAPER.weights
        m = model.m
    else:
        m = 3
        D, controller, weights = _synthetic_controller(m)
    rng = np.random.default_rng(7)
    y = rng.uniform(-1, 1, m)
    y_m = rng.uniform(-1, 1, m) * 1e-3  # some entries inside the boundary layer
    builder = DiagramBuilder()
    block = builder.AddSystem(RobustOptimalController(D, controller, weights))
    y_src = builder.AddSystem(ConstantVectorSource(y))
    ym_src = builder.AddSystem(ConstantVectorSource(y_m))
    builder.Connect(y_src.get_output_port(), block.get_output_input_port())
    builder.Connect(ym_src.get_output_port(), block.get_reference_output_input_port())
    T = 1.5
    diagram, context = _simulate(builder, T)
    local = block.GetMyContextFromRoot(context)

    e = y - y_m
    K = np.array(controller.K)
    beta = np.array(controller.beta)
    Lam = np.array(controller.Lambda)
    R_inv = np.linalg.inv(np.array(weights.R))
    w_hat = T * (K @ Lam @ e + beta @ np.tanh(e / controller.boundary_layer_width))
    u = -D @ w_hat - D @ R_inv @ e
    np.testing.assert_allclose(block.get_tracking_error_output_port().Eval(local), e, atol=1e-14)
    np.testing.assert_allclose(block.get_w_hat_output_port().Eval(local), w_hat, rtol=1e-8)
    np.testing.assert_allclose(block.get_control_output_port().Eval(local), u, rtol=1e-8)


def test_controller_alone_captures_initial_error():
    """Right after Initialize(), w_hat = K (e - e(0)) = 0 even though e != 0."""
    model = PAPER.model
    _, D, _ = sdu_factorize(model.C_matrix @ model.B_matrix)
    builder = DiagramBuilder()
    block = builder.AddSystem(RobustOptimalController(D, PAPER.controller, PAPER.weights))
    y = np.array([0.3, -0.2, 0.1, 0.4])
    src = builder.AddSystem(ConstantVectorSource(y))
    zero = builder.AddSystem(ConstantVectorSource(np.zeros(4)))
    builder.Connect(src.get_output_port(), block.get_output_input_port())
    builder.Connect(zero.get_output_port(), block.get_reference_output_input_port())
    diagram, context = _simulate(builder, 0.0)
    local = block.GetMyContextFromRoot(context)
    np.testing.assert_allclose(block.get_w_hat_output_port().Eval(local), 0.0, atol=1e-15)
    np.testing.assert_allclose(
        block.get_control_output_port().Eval(local), -D @ y, atol=1e-15
    )  # R = I


# ------------------------------------------------------------------ plant alone


def _plant_rhs(model, x, u, d):
    """Eq. (1) with eq. (50) in plain numpy."""
    f = np.zeros(model.n)
    for term in model.disturbance_terms:
        f[term.row] += term.coefficient * math.sin(x[term.state_index])
    return model.A_matrix @ x + f + model.B_matrix @ u + d


def _rk4(rhs, x0, T, steps):
    x = np.array(x0, dtype=float)
    h = T / steps
    for _ in range(steps):
        k1 = rhs(x)
        k2 = rhs(x + h / 2 * k1)
        k3 = rhs(x + h / 2 * k2)
        k4 = rhs(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def test_plant_alone_with_constant_control_and_disturbance():
    model = PAPER.model
    u = np.array([0.05, -0.3, 0.02, 0.1])
    d = np.linspace(-0.1, 0.1, model.n)
    x0 = PAPER.initial_state_vector
    builder = DiagramBuilder()
    plant = builder.AddSystem(AircraftPlant(model, x0))
    u_src = builder.AddSystem(ConstantVectorSource(u))
    d_src = builder.AddSystem(ConstantVectorSource(d))
    builder.Connect(u_src.get_output_port(), plant.get_control_input_port())
    builder.Connect(d_src.get_output_port(), plant.get_disturbance_input_port())
    T = 1.0
    # x(0) set explicitly: the constructor's initial_state does not reach a default
    # context (pydrake ignores the SetDefaultState override).
    diagram, context = _simulate(builder, T, initial_states=[(plant, x0)])
    local = plant.GetMyContextFromRoot(context)
    x_drake = plant.get_state_output_port().Eval(local)
    x_numpy = _rk4(lambda x: _plant_rhs(model, x, u, d), x0, T, 4000)
    np.testing.assert_allclose(x_drake, x_numpy, rtol=1e-7, atol=1e-8)
    np.testing.assert_allclose(
        plant.get_output_port_y().Eval(local), model.C_matrix @ x_numpy, rtol=1e-7, atol=1e-8
    )


def test_plant_alone_derivatives_at_a_state():
    model = PAPER.model
    rng = np.random.default_rng(11)
    x, u, d = rng.normal(size=model.n), rng.normal(size=model.m), rng.normal(size=model.n)
    plant = AircraftPlant(model)
    context = plant.CreateDefaultContext()
    context.SetContinuousState(x)
    plant.get_control_input_port().FixValue(context, u)
    plant.get_disturbance_input_port().FixValue(context, d)
    xdot = plant.EvalTimeDerivatives(context).CopyToVector()
    np.testing.assert_allclose(xdot, _plant_rhs(model, x, u, d), rtol=1e-13, atol=1e-13)


# ------------------------------------------------------------------ reference blocks alone


def test_reference_model_alone_matches_matrix_exponential():
    """Constant u_m: x_m(T) from the exponential of the augmented matrix [[A_m, B_m u_m], 0]."""
    ref = PAPER.reference_model
    C = PAPER.model.C_matrix
    n = PAPER.model.n
    u_m = np.array([0.2, 3.0, 0.2, 0.1])
    x0 = np.linspace(0.1, -0.1, n)
    builder = DiagramBuilder()
    block = builder.AddSystem(ReferenceModel(ref, C))
    src = builder.AddSystem(ConstantVectorSource(u_m))
    builder.Connect(src.get_output_port(), block.get_reference_command_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.get_mutable_integrator().set_target_accuracy(1e-11)
    block.GetMyMutableContextFromRoot(simulator.get_mutable_context()).SetContinuousState(x0)
    T = 2.0
    simulator.AdvanceTo(T)
    local = block.GetMyContextFromRoot(simulator.get_context())
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n] = ref.A_m_matrix
    aug[:n, n] = ref.B_m_matrix @ u_m
    expected = (_expm(aug * T) @ np.concatenate([x0, [1.0]]))[:n]
    got = block.get_reference_state_output_port().Eval(local)
    np.testing.assert_allclose(got, expected, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(
        block.get_reference_output_port().Eval(local), C @ expected, rtol=1e-6, atol=1e-8
    )


@pytest.mark.parametrize("t", [0.5, 2.5, 4.5, 7.0, 11.0])
def test_reference_command_alone(t):
    """Eq. (53) evaluated from the segments at each time (independent loop over segments)."""
    block = ReferenceCommand(PAPER.reference_command)
    context = block.CreateDefaultContext()
    context.SetTime(t)
    expected = []
    for channel in PAPER.reference_command.channels:
        value = 0.0
        for seg in channel:
            if seg.start <= t < seg.end:
                value += seg.offset + seg.amplitude * math.sin(seg.frequency * t + seg.phase)
        expected.append(value)
    np.testing.assert_allclose(
        block.get_reference_command_output_port().Eval(context), expected, atol=1e-15
    )


def test_gust_alone_with_constant_velocity():
    """Constant v: d_g = v (t - t1) until 2H, so g(t) = U_ds/(2 V0) (1 - cos(pi v t / H)) dir,
    and zero after d_g reaches 2H (time 2H / v)."""
    gust = PAPER.gust
    n = PAPER.model.n
    v = 12.0  # m/s
    end = 2 * gust.gust_length / v
    for T in (0.3, 0.5 * end, 0.9 * end, end + 0.5):
        builder = DiagramBuilder()
        block = builder.AddSystem(DiscreteGust(gust, n))
        src = builder.AddSystem(ConstantVectorSource([v]))
        builder.Connect(src.get_output_port(), block.get_velocity_input_port())
        logger = LogVectorOutput(block.get_disturbance_output_port(), builder)
        diagram, context = _simulate(builder, T, accuracy=1e-9)
        local = block.GetMyContextFromRoot(context)
        if T < end:
            scale = (
                gust.design_gust_velocity
                / (2 * gust.entry_velocity)
                * (1 - math.cos(math.pi * v * (T - gust.onset_time) / gust.gust_length))
            )
        else:
            scale = 0.0
        np.testing.assert_allclose(
            block.get_disturbance_output_port().Eval(local),
            scale * gust.direction_vector,
            rtol=1e-6,
            atol=1e-9,
        )
        assert logger.FindLog(context).data().shape[0] == n
