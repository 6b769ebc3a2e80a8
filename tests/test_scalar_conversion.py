"""Drake scalar conversion through the whole Python-backend closed loop.

``ToAutoDiffXd()`` of the Diagram and ``Linearize`` of the closed loop (sign in
boundary-layer mode) are checked against a central finite-difference Jacobian of the
float Diagram's time derivatives at an operating point on the paper run at t = 12 s.
"""

import numpy as np
import pytest
from pydrake.autodiffutils import ExtractGradient, ExtractValue, InitializeAutoDiff
from pydrake.systems.primitives import Linearize

from drake_osprey.loop import build_closed_loop
from drake_osprey.scenario import paper_scenario
from drake_osprey.simulation import simulate

T_OP = 12.0  # s


@pytest.fixture(scope="module")
def operating_point():
    """(diagram, float context at t = 12 s, state vector z) for the boundary-layer loop.

    x and x_m from the paper run at 12 s; the controller's int e and int tanh(e/eps) by the
    trapezoidal rule on that run, e(0) = e at t = 0; the gust distance 0.5 m past 2H, away
    from the switch at d_g = 2H where the derivative jumps.
    """
    scenario = paper_scenario()
    assert scenario.controller.sign == "boundary_layer"
    run = simulate(scenario)
    eps = scenario.controller.boundary_layer_width
    keep = run.t <= T_OP
    t, e = run.t[keep], run.e[keep]

    def at(signal):
        return np.array([np.interp(T_OP, run.t, signal[:, i]) for i in range(signal.shape[1])])

    def integral(values):
        return np.sum(0.5 * (values[1:] + values[:-1]) * np.diff(t)[:, None], axis=0)

    diagram, loop = build_closed_loop(scenario, backend="python")
    context = diagram.CreateDefaultContext()
    context.SetTime(T_OP)
    controller_state = np.concatenate([integral(e), integral(np.tanh(e / eps)), run.e[0]])
    for system, value in (
        (loop.plant, at(run.x)),
        (loop.reference_model, at(run.x_m)),
        (loop.controller, controller_state),
        (loop.gust, np.array([2 * scenario.gust.gust_length + 0.5])),
    ):
        system.GetMyMutableContextFromRoot(context).SetContinuousState(value)
    z = context.get_continuous_state_vector().CopyToVector()
    assert z.size == 8 + 8 + 12 + 1
    assert context.num_discrete_state_groups() == 0 and context.num_abstract_states() == 0
    return diagram, context, z


def _finite_difference_jacobian(diagram, context, z, step=1e-7):
    context = context.Clone()
    columns = []
    for j in range(z.size):
        h = step * max(1.0, abs(z[j]))
        plus, minus = z.copy(), z.copy()
        plus[j] += h
        minus[j] -= h
        context.SetContinuousState(plus)
        f_plus = diagram.EvalTimeDerivatives(context).CopyToVector()
        context.SetContinuousState(minus)
        f_minus = diagram.EvalTimeDerivatives(context).CopyToVector()
        columns.append((f_plus - f_minus) / (2 * h))
    return np.column_stack(columns)


@pytest.fixture(scope="module")
def fd_jacobian(operating_point):
    return _finite_difference_jacobian(*operating_point)


def _assert_jacobian_close(J, J_fd):
    # Entries reach 1e3 (the tanh slope 1/eps); central differences with h = 1e-7 max(1, |z|)
    # deviate by up to ~5e-5 there (truncation h^2 f''' / 6, f''' ~ 2 / eps^3), far below
    # rtol 1e-6 of such an entry plus atol 1e-4; round-off is ~1e-16 |f| / h ~ 1e-7.
    np.testing.assert_allclose(J, J_fd, rtol=1e-6, atol=1e-4)


def test_to_autodiff_gives_the_jacobian(operating_point, fd_jacobian):
    diagram, context, z = operating_point
    ad_diagram = diagram.ToAutoDiffXd()
    ad_context = ad_diagram.CreateDefaultContext()
    ad_context.SetTime(T_OP)
    ad_context.SetContinuousState(InitializeAutoDiff(z).reshape(-1))
    derivatives = ad_diagram.EvalTimeDerivatives(ad_context).CopyToVector()
    values = ExtractValue(derivatives).reshape(-1)
    np.testing.assert_allclose(
        values, diagram.EvalTimeDerivatives(context).CopyToVector(), rtol=1e-14, atol=1e-12
    )
    J = ExtractGradient(derivatives)
    assert J.shape == (z.size, z.size)
    _assert_jacobian_close(J, fd_jacobian)
    # The operating point is inside the boundary layer for some output: the tanh slope
    # (1/eps = 1000) shows up in d(int Sgn e)/dt versus the plant state.
    assert np.max(np.abs(J)) > 100


def test_linearize_the_closed_loop(operating_point, fd_jacobian):
    diagram, context, z = operating_point
    linear = Linearize(diagram, context, equilibrium_check_tolerance=np.inf)
    assert linear.A().shape == (z.size, z.size)
    _assert_jacobian_close(linear.A(), fd_jacobian)
    # First output port is the control u: C = du/dz, checked by finite differences too.
    port = diagram.GetOutputPort("control")
    work = context.Clone()
    columns = []
    for j in range(z.size):
        h = 1e-7 * max(1.0, abs(z[j]))
        values = []
        for sign in (1, -1):
            shifted = z.copy()
            shifted[j] += sign * h
            work.SetContinuousState(shifted)
            values.append(port.Eval(work))
        columns.append((values[0] - values[1]) / (2 * h))
    np.testing.assert_allclose(linear.C(), np.column_stack(columns), rtol=1e-6, atol=1e-4)
