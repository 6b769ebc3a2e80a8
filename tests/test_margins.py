"""Margins of the linearized loop, each against an independent computation in the test:
closed forms of textbook loops, a loop built by hand with python-control from the paper's
matrices, finite differences of the simulated fused loop, and a time-domain simulation of
a true transport delay (numpy method of steps)."""

from __future__ import annotations

import math

import numpy as np
import pytest

control = pytest.importorskip("control")
from scipy.optimize import brentq  # noqa: E402

from drake_osprey.analysis.disk import disk_margins, mu_upper_bound  # noqa: E402
from drake_osprey.analysis.linearization import linearize  # noqa: E402
from drake_osprey.analysis.margins import siso_margins  # noqa: E402
from drake_osprey.analysis.operating_point import operating_point  # noqa: E402

REL = 1e-6


def test_margins_of_an_integrator_with_a_lag_match_the_closed_form():
    k, a = 4.0, 2.0  # L = k / (s (s + a))
    margins = siso_margins(control.tf([k], [1.0, a, 0.0]))
    wc = math.sqrt((-(a**2) + math.sqrt(a**4 + 4 * k**2)) / 2)
    pm = math.atan(a / wc)  # 180 deg - 90 deg - atan(wc / a)
    assert margins.gain_crossover == pytest.approx(wc, rel=REL)
    assert margins.phase_margin_deg == pytest.approx(math.degrees(pm), rel=REL)
    assert margins.delay_margin == pytest.approx(pm / wc, rel=REL)
    assert math.isinf(margins.gain_margin_db)  # the phase never reaches -180 deg


def test_margins_of_a_lag_with_a_pure_delay_match_the_closed_form():
    k, tau, T = 5.0, 0.5, 0.05  # L = k e^(-sT) / (tau s + 1)
    margins = siso_margins(lambda w: k * np.exp(-1j * w * T) / (1j * w * tau + 1))
    wc = math.sqrt(k**2 - 1) / tau
    pm = math.pi - math.atan(wc * tau) - wc * T
    wp = brentq(lambda w: math.atan(w * tau) + w * T - math.pi, 1e-6, 1e4, xtol=1e-14)
    gm = math.sqrt(1 + (wp * tau) ** 2) / k
    assert margins.gain_crossover == pytest.approx(wc, rel=REL)
    assert margins.phase_margin_deg == pytest.approx(math.degrees(pm), rel=REL)
    assert margins.delay_margin == pytest.approx(pm / wc, rel=REL)
    assert margins.phase_crossover == pytest.approx(wp, rel=REL)
    assert margins.gain_margin_db == pytest.approx(20 * math.log10(gm), rel=REL)


def test_disk_margin_of_one_loop_is_the_balanced_sensitivity_peak():
    L = control.tf([4.0], [1.0, 2.0, 0.0])
    omega = np.logspace(-2, 2, 400)
    S = 1 / (1 + L(1j * np.logspace(-2, 2, 200001)))
    alpha = 1 / np.max(np.abs(S - 0.5))
    assert disk_margins(L, omega).alpha == pytest.approx(alpha, rel=1e-6)


def test_the_mu_bound_is_slycots_for_a_two_by_two_loop():
    slycot = pytest.importorskip("slycot")
    rng = np.random.default_rng(3)
    M = rng.normal(size=(3, 3)) + 1j * rng.normal(size=(3, 3))
    expected = slycot.ab13md(M, np.array([1, 1, 1]), np.array([2, 2, 2]))[0]
    assert mu_upper_bound(M) == pytest.approx(expected, rel=1e-6)


@pytest.fixture(scope="module")
def paper_point():
    from drake_osprey.scenario import paper_scenario

    scenario = paper_scenario()
    return scenario, operating_point(scenario, 20.0)


def _hand_loop(scenario, point):
    """G (plant input -> controller u) built with python-control from the paper's
    matrices and the robust optimal controller's linearization, written here."""
    model, c = scenario.model, scenario.controller
    A, B, C = model.A_matrix.copy(), model.B_matrix, model.C_matrix
    x = point.groups[("plant", "x")]
    A[0, 3] += -9.81 * math.cos(x[3])  # d/dx of f1 of eq. (50)
    A[4, 7] += 0.39 * math.cos(x[7])
    e = point.output - C @ point.groups[("reference_model", "x_m")]
    eps = c.boundary_layer_width
    S = np.diag((1 - np.tanh(e / eps) ** 2) / eps)
    D = np.asarray(scenario.lemma1.D, dtype=float)
    K, beta, Lam = (np.array(v, dtype=float) for v in (c.K, c.beta, c.Lambda))
    R_inv = np.linalg.inv(scenario.weights.R_matrix)
    m = model.m
    plant = control.ss(A, B, C, 0)
    # states int e, int Sgn(e); u = -D [K (e + Lambda int e) + beta int Sgn e] - D R^-1 e
    controller = control.ss(
        np.zeros((2 * m, 2 * m)),
        np.vstack([np.eye(m), S]),
        -D @ np.hstack([K @ Lam, beta]),
        -D @ (K + R_inv),
    )
    return controller * plant


def test_paper_loop_margins_match_a_loop_built_by_hand(paper_point):
    scenario, point = paper_point
    G = _hand_loop(scenario, point)
    model = linearize(scenario, break_at="plant_input", point=point)
    m = scenario.model.m
    for i, channel in enumerate(model.channels):
        o = [j for j in range(m) if j != i]

        def loop_i(w, i=i, o=o):  # L_i = -(G_ii + G_io (I - G_oo)^-1 G_oi), others closed
            values = []
            for wk in np.atleast_1d(w):
                g = G(1j * wk)
                inner = np.linalg.solve(np.eye(m - 1) - g[np.ix_(o, o)], g[np.ix_(o, [i])])
                values.append(-(g[i, i] + (g[np.ix_([i], o)] @ inner)[0, 0]))
            return np.array(values) if np.ndim(w) else values[0]

        hand = siso_margins(loop_i)
        one = linearize(scenario, break_at="plant_input", channels=channel, point=point)
        ours = siso_margins(control.ss(*one.loop_matrices()))
        assert ours.phase_margin_deg == pytest.approx(hand.phase_margin_deg, rel=REL), channel
        assert ours.gain_crossover == pytest.approx(hand.gain_crossover, rel=REL), channel
        assert ours.delay_margin == pytest.approx(hand.delay_margin, rel=REL), channel
    w = np.array([0.3, 7.0, 70.0, 700.0])
    ours = control.ss(model.A, model.B, model.C, model.D)(1j * w)
    np.testing.assert_allclose(ours, G(1j * w), rtol=1e-8, atol=1e-8 * np.abs(G(1j * w)).max())


def test_python_control_bridge_names_the_signals(paper_point):
    from drake_osprey.analysis.control_bridge import loop_transfer, to_statespace

    scenario, point = paper_point
    model = linearize(scenario, point=point)
    G = to_statespace(model)
    assert G.input_labels == ["elevator", "thrust", "aileron", "rudder"]
    assert G.output_labels == [f"{n}_command" for n in G.input_labels]
    assert G.state_labels[0] == "plant_velocity"
    L = loop_transfer(model)
    np.testing.assert_allclose(L.C, -G.C)
    assert L.output_labels[1] == "thrust_loop"


def test_linearization_matches_finite_differences_of_the_fused_loop():
    """A + B C of the loop closed at the plant input (gust active at t = 5 s) against
    central differences of the fused loop's time derivatives at the same state."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder

    from drake_osprey.loop.build import add_closed_loop
    from drake_osprey.loop.run import simulate_diagram
    from drake_osprey.scenario import paper_scenario

    scenario = paper_scenario()
    model = linearize(scenario, 5.0, backend="fused")
    builder = DiagramBuilder()
    loop = add_closed_loop(builder, scenario, backend="fused")
    loop.add_loggers(builder)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulate_diagram(diagram, loop, simulator=simulator, final_time=5.0)
    fused = loop.internals.fused
    context = fused.system.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    layouts = loop.state_layouts()
    index = {}
    for block, where in fused.state_slices.items():
        for group, size in layouts[block].groups:
            start = where.start + layouts[block].slice(group).start
            for k in range(size):
                label = (
                    scenario.model.state_label(k)
                    if block == "plant"
                    else (group if size == 1 else f"{group}_{k}")
                )
                index[f"{block}_{label}"] = start + k
    kept = [index[name] for name in model.states]
    z = context.get_continuous_state_vector().CopyToVector()

    def derivatives(vector):
        context.SetContinuousState(vector)
        return fused.system.EvalTimeDerivatives(context).CopyToVector()

    h = 1e-7
    columns = []
    for j in kept:
        step = np.zeros_like(z)
        step[j] = h
        columns.append((derivatives(z + step) - derivatives(z - step))[kept] / (2 * h))
    finite = np.array(columns).T
    closed = model.A + model.B @ model.C
    np.testing.assert_allclose(closed, finite, rtol=1e-5, atol=1e-5 * np.abs(finite).max())
    assert any(name == "gust_d_g" for name in model.states)  # the gust is part of it


def _grows_with_delay(model, channel: int, delay: float, steps_per_delay: int = 40) -> bool:
    """Method of steps (RK4, the delayed input read from the stored history, linearly
    interpolated at half steps) for x' = A x + B u_d, u = C x (the loop closed at the
    plant input with a true delay in one channel), from an impulse into that channel (which
    excites no uncontrollable mode); True when the channel's oscillation grows: its peak
    over the last 0.3 s above its peak over 0.1-0.4 s."""
    A, B, C = model.A, model.B, model.C
    h = delay / steps_per_delay
    n_steps = int(1.5 / h)
    history = np.zeros((n_steps + 1, C.shape[0]))
    x = 1e-3 * B[:, channel]
    history[0] = C @ x

    def u_delayed(k_half: float):
        k = k_half - steps_per_delay
        if k < 0:
            return history[0]
        lo = int(math.floor(k))
        return history[lo] + (k - lo) * (history[min(lo + 1, n_steps)] - history[lo])

    def rhs(x, k_half):
        u = C @ x
        u[channel] = u_delayed(k_half)[channel]
        return A @ x + B @ u

    for k in range(n_steps):
        k1 = rhs(x, k)
        k2 = rhs(x + 0.5 * h * k1, k + 0.5)
        k3 = rhs(x + 0.5 * h * k2, k + 0.5)
        k4 = rhs(x + h * k3, k + 1.0)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        history[k + 1] = C @ x
    signal = np.abs(history[:, channel])
    t = h * np.arange(n_steps + 1)
    early = signal[(t >= 0.1) & (t <= 0.4)].max()
    return signal[t >= t[-1] - 0.3].max() > early


def test_delay_margin_bounds_a_simulated_true_delay(paper_point):
    """The thrust loop's delay margin (PM / w_c) against a true delay in the thrust
    channel simulated in the time domain: decays at 0.8 x, grows at 1.2 x (theory: the
    boundary is the margin, ratio 1)."""
    scenario, point = paper_point
    model = linearize(scenario, break_at="plant_input", point=point)
    thrust = model.channels.index("thrust")
    one = linearize(scenario, break_at="plant_input", channels="thrust", point=point)
    margin = siso_margins(control.ss(*one.loop_matrices())).delay_margin
    assert 1e-3 < margin < 1e-2
    assert not _grows_with_delay(model, thrust, 0.8 * margin)
    assert _grows_with_delay(model, thrust, 1.2 * margin)


def test_linearize_refuses_the_exact_signum_and_imperfections(paper):
    from drake_osprey.scenario import load_scenario

    exact = load_scenario(None, overrides=[("controller.sign", "exact")])
    with pytest.raises(ValueError, match="controller.sign"):
        linearize(exact)
    sampled = load_scenario(None, overrides=[("controller.sample_rate", 500.0)])
    with pytest.raises(ValueError, match="sample_rate"):
        linearize(sampled)
    with pytest.raises(ValueError, match="break_at"):
        linearize(paper, break_at="elsewhere")
    with pytest.raises(ValueError, match="channels"):
        linearize(paper, channels="flaps")
    with pytest.raises(ValueError, match="at:"):
        linearize(paper, at=1e3)


def test_the_three_line_example_of_the_margins_page_runs():
    """The python block of docs/margins/README.md: scenario -> control.disk_margins."""
    import re
    from pathlib import Path

    page = (Path(__file__).resolve().parents[1] / "docs" / "margins" / "README.md").read_text()
    code = re.search(r"```python\n(.*?)```", page, re.S).group(1)
    assert len(code.strip().splitlines()) == 3
    namespace: dict = {}
    exec(code, namespace)
    L = namespace["L"]
    assert L.input_labels == ["thrust"] and L.output_labels == ["thrust_loop"]
    # the balanced sensitivity peak of the same loop, from its frequency response here
    w = np.logspace(-2, 5, 20001)
    S = 1 / (1 + L(1j * w))
    assert namespace["DM"] == pytest.approx(1 / np.max(np.abs(S - 0.5)), rel=1e-3)


def test_linearize_takes_a_closed_loop_handle(paper):
    from drake_osprey.loop import build_closed_loop

    _, loop = build_closed_loop(paper, backend="python")
    from_loop = linearize(loop, 20.0)
    assert from_loop.backend == "python"
    np.testing.assert_array_equal(from_loop.A, linearize(paper, 20.0, backend="python").A)


def test_interconnect_closes_the_bridged_loop_by_signal_name(paper_point):
    """python-control's interconnect, joining each input to its command by name, gives the
    closed loop's poles (eigenvalues of A + B (I - D)^-1 C computed by numpy here)."""
    from drake_osprey.analysis.control_bridge import to_statespace

    scenario, point = paper_point
    model = linearize(scenario, point=point)
    G = to_statespace(model)
    closed = control.interconnect(
        [G],
        connections=[[f"{G.name}.{c}", f"{G.name}.{c}_command"] for c in model.channels],
        inplist=[],
        outlist=[f"{G.name}.{c}_command" for c in model.channels],
    )
    M = np.linalg.solve(np.eye(len(model.channels)) - model.D, model.C)
    expected = np.sort_complex(np.linalg.eigvals(model.A + model.B @ M))
    found = np.sort_complex(np.linalg.eigvals(closed.A))
    np.testing.assert_allclose(found, expected, atol=1e-8 * np.abs(expected).max())
