"""Imperfection blocks against closed forms and Drake primitives."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

import drake_osprey as osp
from drake_osprey.lemma1 import sdu_factorize
from drake_osprey.loop import add_closed_loop
from drake_osprey.loop.imperfect import (
    loop_scenario,
    make_delay,
    needs_wiring,
    perturbed_model,
)
from drake_osprey.scenario import load_scenario
from drake_osprey.systems.actuator import Actuator
from drake_osprey.systems.discrete_controller import DiscreteRobustController
from drake_osprey.systems.pade_delay import PadeDelay


def _run(system, inputs, times, port="control"):
    """Values of ``system``'s output ``port`` at ``times`` with constant ``inputs``."""
    builder = DiagramBuilder()
    block = builder.AddSystem(system)
    for name, value in inputs.items():
        source = builder.AddSystem(ConstantVectorSource(np.asarray(value, dtype=float)))
        builder.Connect(source.get_output_port(), block.GetInputPort(name))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.get_mutable_integrator().set_target_accuracy(1e-10)
    simulator.Initialize()
    values = []
    for t in times:
        simulator.AdvanceTo(t)
        context = block.GetMyContextFromRoot(simulator.get_context())
        values.append(block.GetOutputPort(port).Eval(context).copy())
    return np.array(values)


def test_discrete_controller_holds_eq23_with_forward_euler_integrals():
    s = osp.paper_scenario()
    c, D = s.controller, s.lemma1.D
    fs = 50.0
    h = 1.0 / fs
    y = np.array([0.01, -0.02, 0.003, 0.0005])
    block = DiscreteRobustController(D, c, s.weights, fs)
    times = [0.3 * h, 1.5 * h, 2.99 * h, 7.2 * h]
    got = _run(block, {"output": y, "reference_output": np.zeros(4)}, times)
    K, beta, Lam = (np.array(v) for v in (c.K, c.beta, c.Lambda))
    R_inv = np.linalg.inv(s.weights.R_matrix)
    for t, u in zip(times, got):
        k = int(np.floor(t / h + 1e-12))  # u held since sample k
        # e_j = y for every sample j, e(0) = y; forward Euler: int e at t_k = k h y
        w_hat = K @ (y - y + Lam @ (k * h * y)) + beta @ (k * h * np.tanh(y / 1e-3))
        expected = -D @ w_hat - D @ (R_inv @ y)
        np.testing.assert_allclose(u, expected, rtol=1e-12, atol=1e-12)


def test_discrete_delay_shifts_by_whole_samples():
    fs, seconds = 100.0, 0.03  # 3 samples
    ramp = PiecewisePolynomial.FirstOrderHold([0.0, 10.0], np.array([[0.0, 10.0]]))
    builder = DiagramBuilder()
    source = builder.AddSystem(TrajectorySource(ramp))
    delay = builder.AddSystem(make_delay(seconds, fs, np.zeros(1)))
    builder.Connect(source.get_output_port(), delay.get_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.Initialize()
    for k in range(5, 40, 7):
        t = (k + 0.5) / fs
        simulator.AdvanceTo(t)
        value = delay.get_output_port().Eval(delay.GetMyContextFromRoot(simulator.get_context()))
        # on its own: sampled at t_k = k / fs and held, two samples earlier (behind a
        # controller sampling at the same instants, three: tests/test_sampled_delays.py)
        assert value[0] == pytest.approx((k - 2) / fs, abs=1e-12)


def test_pade_step_response_closed_form():
    T = 0.05
    times = [0.001, 0.01, 0.04, 0.2]
    got = _run(PadeDelay(T, [0.0]), {"signal": [1.0]}, times, port="delayed")
    for t, value in zip(times, got):
        # (1 - sT/2)/(1 + sT/2) of a unit step: 1 - 2 exp(-2 t / T)
        assert value[0] == pytest.approx(1.0 - 2.0 * np.exp(-2.0 * t / T), abs=1e-5)
    steady = _run(PadeDelay(T, [2.0]), {"signal": [2.0]}, [0.0, 0.3], port="delayed")
    np.testing.assert_allclose(steady[:, 0], 2.0, atol=1e-12)


def test_actuator_lag_and_rate_limit_closed_forms():
    tau = 0.02
    times = [0.005, 0.02, 0.06]
    lag = _run(Actuator(tau, [np.inf]), {"command": [3.0]}, times, port="actuated")
    for t, value in zip(times, lag):
        assert value[0] == pytest.approx(3.0 * (1.0 - np.exp(-t / tau)), rel=1e-4)
    # rate limit 10/s: (u_c - u_a)/tau = 150 > 10 until u_a = 3 - 0.2, so u_a = 10 t
    ramp = _run(Actuator(tau, [10.0]), {"command": [3.0]}, [0.05, 0.1, 0.2], port="actuated")
    np.testing.assert_allclose(ramp[:, 0], [0.5, 1.0, 2.0], rtol=1e-6)


def test_off_by_default_and_wiring_detection():
    s = osp.paper_scenario()
    assert not s.imperfections.any and not needs_wiring(s)
    assert needs_wiring(s.replace(controller=dataclasses.replace(s.controller, sample_rate=1e3)))


def test_saturation_clips_the_applied_control():
    limits = [0.5, 100.0, 0.5, 14.0]
    short = [("final_time", 1.0), ("metrics.steady_state_window", 0.5)]
    s = load_scenario(overrides=[("imperfections.saturation", limits), *short])
    result = osp.simulate(s)
    peak = np.abs(result.u).max(axis=0)
    assert np.all(peak <= np.array(limits) + 1e-12)
    assert peak[0] == pytest.approx(0.5, abs=1e-12)  # the elevator binds
    free = osp.simulate(load_scenario(overrides=short))
    assert np.abs(free.u[:, 0]).max() > 0.5


def test_parametric_uncertainty_draw_and_nominal_D():
    s = load_scenario(
        overrides=[
            ("imperfections.parameter_uncertainty", 0.3),
            ("imperfections.parameter_seed", 7),
        ]
    )
    model, changed = perturbed_model(s)
    A0, B0 = s.model.A_matrix, s.model.B_matrix
    A, B = model.A_matrix, model.B_matrix
    for new, old in ((A, A0), (B, B0)):
        assert np.all(new[old == 0] == 0)
        ratio = new[old != 0] / old[old != 0]
        assert np.all((ratio >= 0.7) & (ratio <= 1.3)) and np.std(ratio) > 0.05
    rng = np.random.default_rng(7)  # the documented draw: A's factors, then B's
    np.testing.assert_allclose(A, A0 * rng.uniform(0.7, 1.3, A0.shape), rtol=1e-15)
    looped, info = loop_scenario(s)
    assert looped.model == model
    np.testing.assert_array_equal(looped.lemma1.D, s.lemma1.D)
    assert changed is False and info["sign_pattern_changed"] is False


def _minor_signs(CB):
    """Lemma 1's D from the leading principal minors: d_i = sign(Delta_i / Delta_{i-1})."""
    minors = [1.0] + [np.linalg.det(CB[: i + 1, : i + 1]) for i in range(len(CB))]
    return np.sign(np.array(minors[1:]) / np.array(minors[:-1]))


def test_sign_pattern_change_is_reported():
    s = osp.paper_scenario()
    B = s.model.B_matrix
    B[5, 2:] = [1.0, 1.0]  # roll-rate row, yaw-rate row: C B's lateral block nearly singular
    B[6, 2:] = [1.0, 1.05]
    base = s.replace(model=dataclasses.replace(s.model, B=tuple(map(tuple, B.tolist()))))
    seen = set()
    for seed in range(30):
        imp = dataclasses.replace(
            base.imperfections, parameter_uncertainty=0.3, parameter_seed=seed
        )
        scenario = base.replace(imperfections=imp)
        model, changed = perturbed_model(scenario)
        CB = model.C_matrix @ model.B_matrix
        expected = not np.array_equal(_minor_signs(CB), np.diag(base.lemma1.D))
        assert changed == expected
        np.testing.assert_array_equal(np.diag(sdu_factorize(CB)[1]), _minor_signs(CB))
        seen.add(changed)
    assert seen == {True, False}


def test_gust_factor_scales_U_ds():
    s = load_scenario(overrides=[("imperfections.gust_factor", 2.5)])
    looped, _ = loop_scenario(s)
    assert looped.gust.design_gust_velocity == pytest.approx(2.5 * s.gust.design_gust_velocity)
    off, _ = loop_scenario(load_scenario(overrides=[("imperfections.gust_factor", 0.0)]))
    assert off.gust.enabled is False


def _errors(scenario, grid):
    result = osp.simulate(scenario)
    return np.stack([np.interp(grid, result.t, result.e[:, i]) for i in range(4)], axis=1)


def test_discrete_controller_converges_to_continuous_first_order():
    """max |e_fs - e_continuous| on [0, 0.4] s halves as f_s doubles (first order)."""
    base = load_scenario(overrides=[("final_time", 0.4), ("metrics.steady_state_window", 0.1)])
    grid = np.linspace(0.0, 0.4, 801)
    reference = _errors(base.with_simulator(accuracy=1e-8), grid)
    gaps = []
    for fs in (2000.0, 4000.0, 8000.0):
        s = base.replace(controller=dataclasses.replace(base.controller, sample_rate=fs))
        gaps.append(np.abs(_errors(s, grid) - reference).max())
    ratios = np.array(gaps[:-1]) / np.array(gaps[1:])
    assert np.all((ratios > 1.6) & (ratios < 2.5)), (gaps, ratios)


def test_wired_loop_refuses_taken_connections():
    from pydrake.systems.framework import DiagramBuilder as Builder

    s = load_scenario(overrides=[("imperfections.gust_factor", 2.0)])
    with pytest.raises(ValueError, match="connect: \\['control'\\]"):
        add_closed_loop(Builder(), s, connect={"control": False})
