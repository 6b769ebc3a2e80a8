"""The compiled engine (drake_osprey.engine) against Drake: derivatives, runs, failures."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

import drake_osprey.engine.run as engine_run
from drake_osprey import paper_scenario, simulate
from drake_osprey.engine.events import stop_times
from drake_osprey.engine.run import simulate_compiled
from drake_osprey.engine.structure import compiled_loop
from drake_osprey.loop import add_closed_loop
from drake_osprey.result import SimulationError

pytest.importorskip("numba")

RTOL, ATOL = 1e-3, 1e-6  # the agreement: 0.1% or 1e-6 absolute


@pytest.fixture(scope="module")
def paper():
    return paper_scenario()


@pytest.fixture(scope="module")
def drake_run(paper):
    return simulate(paper)


def assert_rms_agree(a: dict, b: dict):
    for output, value in a.items():
        assert abs(b[output] - value) <= max(RTOL * abs(value), ATOL), (output, value, b)


def test_rhs_equals_fused_time_derivatives(paper):
    """The generated rhs(t, z, e0) equals the fused SymbolicVectorSystem's
    EvalTimeDerivatives at random states, times and e(0), to 1e-12 relative."""
    builder = DiagramBuilder()
    loop = add_closed_loop(builder, paper, backend="fused")
    core = loop.internals.fused.system
    offset = loop.internals.fused.constant_offset
    context = core.CreateDefaultContext()
    compiled = compiled_loop(paper)
    rng = np.random.default_rng(10)
    for _ in range(20):
        z_dev = rng.normal(scale=0.5, size=offset.size)
        z_dev[compiled.source.state_slices["gust"]] = rng.uniform(-5, 40)  # both gust regimes
        e0 = rng.normal(scale=0.1, size=paper.model.m)
        t = rng.uniform(0, 20)
        context.SetTime(t)
        context.SetContinuousState(z_dev)
        core.get_input_port().FixValue(context, e0)
        expected = core.EvalTimeDerivatives(context).CopyToVector()
        got = np.empty_like(expected)
        compiled.rhs(t, z_dev + offset, e0, got)
        scale = np.maximum(np.abs(expected), 1.0)
        np.testing.assert_array_less(np.abs(got - expected) / scale, 1e-12)


def test_paper_run_agrees_with_drake(paper, drake_run):
    result = simulate(paper, engine="compiled")
    assert result.engine == "compiled" and result.python_callbacks == 0
    assert_rms_agree(drake_run.rms_error(), result.rms_error())
    assert result.t[0] == 0.0 and result.t[-1] == paper.final_time
    # samples at the accepted steps (EngineParameters.sample_spacing = 0), every signal
    # from the same expressions: e = y - y_m
    np.testing.assert_allclose(result.e, result.y - result.y_m, atol=1e-12)
    np.testing.assert_allclose(result.y, result.x @ paper.model.C_matrix.T, atol=1e-12)
    assert engine_run.EngineParameters().sample_spacing == 0.0
    assert result.t.size == result.steps + 1
    assert np.all(np.diff(result.t) > 0)
    assert result.rejected_steps < drake_run.rejected_steps
    J = drake_run.performance_index()
    assert abs(result.performance_index() - J) <= 1e-3 * J


def test_steps_end_at_the_switching_times(paper):
    result = simulate_compiled(paper)
    for t_k in paper.reference_command.switching_times():
        assert t_k in set(result.t.tolist()), t_k
    assert set(stop_times(paper)) <= set(result.t.tolist())


def test_gust_end_located(paper, drake_run):
    """The gust ends (d_g = 2H, eq. 51) at the same time on both engines; the compiled
    engine located it by retrying a step to end there."""
    result = simulate_compiled(paper)
    assert result.extras["event_retries"] >= 1

    def end_time(run):
        active = np.any(run.d != 0.0, axis=1)
        return run.t[np.flatnonzero(active)[-1]]

    assert abs(end_time(result) - end_time(drake_run)) < 0.02


@pytest.mark.parametrize("seed", range(4))
def test_random_initial_states_agree(paper, seed):
    rng = np.random.default_rng([10, seed])
    x0 = paper.initial_state_vector + rng.uniform(-0.05, 0.05, size=paper.model.n)
    scenario = paper.replace(initial_state=tuple(x0))
    assert_rms_agree(
        simulate(scenario).rms_error(), simulate(scenario, engine="compiled").rms_error()
    )


def test_divergence_reported_like_drake(paper):
    scenario = paper.replace(divergence_bound=1.0)
    failures = {}
    for engine in ("drake", "compiled"):
        with pytest.raises(SimulationError) as info:
            simulate(scenario, engine=engine)
        failures[engine] = info.value
    drake, compiled = failures["drake"], failures["compiled"]
    assert compiled.signal == drake.signal
    assert str(compiled).startswith("simulation diverged at t = ")
    assert abs(compiled.time - drake.time) < 0.05
    assert compiled.result is not None and compiled.result.failed


def test_fall_back_note(paper, capsys, monkeypatch):
    monkeypatch.setattr(engine_run, "_NOTED", set())
    result = simulate(paper, engine="compiled", customize=lambda builder, loop: None)
    assert result.engine == "drake"
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        "note: engine compiled: a customize callback adds Drake blocks; running on Drake"
    ]
    monkeypatch.setattr(engine_run, "numba_available", lambda: False)
    result = simulate(paper.replace(final_time=6.0), engine="compiled")
    assert result.engine == "drake"
    assert "numba is not installed" in capsys.readouterr().err


@pytest.mark.parametrize("kind", ["robust", "analytic"])
def test_other_controllers_agree(paper, kind):
    import dataclasses

    short = paper.replace(final_time=8.0)
    scenario = short.replace(controller=dataclasses.replace(short.controller, kind=kind))
    result = simulate(scenario, engine="compiled")
    assert result.engine == "compiled"
    assert_rms_agree(simulate(scenario).rms_error(), result.rms_error())


def test_bad_engine_named(paper):
    with pytest.raises(ValueError, match=r"^engine: must be one of drake, compiled"):
        simulate(paper, engine="numba")
    with pytest.raises(ValueError, match=r"^engine\.safety: out of range"):
        engine_run.EngineParameters(safety=2.0)


def test_dense_output_is_fourth_order_on_a_closed_form():
    """The DOPRI5 interpolant that fills the samples inside long steps, on y1' = -y1,
    y2' = cos(3 t) (closed form exp(-t), sin(3 t) / 3): exact at both ends, and its
    error inside a step falls like h^5 (a 4th-order interpolant; halving h: > 16x)."""
    import math

    from drake_osprey.engine import dopri5_template as dp

    def f(t, y):
        return np.array([-y[0], math.cos(3.0 * t)])

    # the Dormand-Prince 5(4) tableau (Hairer, Norsett, Wanner I, Table II.5.2)
    C = [0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0]
    A = [
        [],
        [1 / 5],
        [3 / 40, 9 / 40],
        [44 / 45, -56 / 15, 32 / 9],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
        [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84],
    ]

    def worst(h):
        y0 = np.array([1.0, 0.0])
        K = np.zeros((7, 2))
        K[0] = f(0.0, y0)
        for s in range(1, 7):
            ys = y0 + h * (np.array(A[s]) @ K[:s])
            K[s] = f(C[s] * h, ys)
        y1, out, error = ys, np.empty(2), 0.0
        R = np.empty((5, 2))  # the step's coefficients, once, as the integrator does
        dp._dense_coefficients.py_func(h, y0, y1, K, R)
        for theta in np.linspace(0.0, 1.0, 21):
            dp._dense_at.py_func(theta, R, out)
            exact = [math.exp(-theta * h), math.sin(3.0 * theta * h) / 3.0]
            error = max(error, *np.abs(out - exact))
        dp._dense_at.py_func(1.0, R, out)
        np.testing.assert_allclose(out, y1, rtol=0, atol=1e-15)
        return error

    coarse, fine = worst(0.3), worst(0.15)
    assert coarse < 1e-4
    assert coarse / fine > 16.0


def test_function_addresses_run_like_the_dispatchers(paper, monkeypatch):
    """The generated functions passed by their looked-up addresses (FunctionAddress) give
    the very same run as the numba dispatchers themselves (addressed()'s fall-back)."""
    from drake_osprey.engine import dopri5_template, functions

    module = compiled_loop(paper).module
    assert isinstance(module._RHS, dopri5_template.FunctionAddress)
    monkeypatch.setattr(functions, "_get_wrapper_address", None)
    assert dopri5_template.addressed(module.rhs, dopri5_template.LOOP_SIGNATURE) is module.rhs
    short = paper.replace(final_time=6.0)
    by_address = simulate_compiled(short)
    for name in ("_RHS", "_GUARD", "_UPDATE", "_INTEGRANDS", "_SIGNALS", "_RECORD"):
        monkeypatch.setattr(module, name, getattr(module, name).dispatcher)
    by_dispatcher = simulate_compiled(short)
    np.testing.assert_array_equal(by_address.t, by_dispatcher.t)
    np.testing.assert_array_equal(by_address.x, by_dispatcher.x)
    np.testing.assert_array_equal(by_address.moments, by_dispatcher.moments)
