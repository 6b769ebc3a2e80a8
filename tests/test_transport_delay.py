"""The true transport delay: output(t) = input(t - T), alone and in the continuous loop.

Alone, against the shifted input in closed form; in the loop, on the Drake path and on the
compiled engine, against a method-of-steps reference written here: the paper's loop in
numpy (``paper_reference.PaperLoop``) with the continuous robust optimal controller of eq.
(23-24), integrated by fixed-step RK4 on a grid of T / N, the delayed u of each stage read
from the recorded history (a cubic Hermite interpolant of the state between grid points,
from its one-sided derivatives there).
"""

from __future__ import annotations

import dataclasses
import importlib.util

import numpy as np
import pytest
from paper_reference import PaperLoop
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LinearSystem, LogVectorOutput

import drake_osprey as osp
from drake_osprey.scenario import load_scenario
from drake_osprey.systems.transport_delay import DelayHistory, TransportDelay

#: the backends that run a transport delay: the Drake path and, with numba, the engine
ENGINES = [
    "drake",
    pytest.param(
        "compiled",
        marks=pytest.mark.skipif(
            importlib.util.find_spec("numba") is None, reason="the engine needs numba"
        ),
    ),
]


def _delayed_sine(T, before, omega=5.0, final_time=3.0, accuracy=1e-8):
    """(t, output) of a TransportDelay fed by sin(omega t) (an undamped oscillator)."""
    builder = DiagramBuilder()
    A = np.array([[0.0, 1.0], [-omega * omega, 0.0]])
    oscillator = builder.AddSystem(
        LinearSystem(A, np.zeros((2, 1)), np.array([[1.0, 0.0]]), np.zeros((1, 1)))
    )
    zero = builder.AddSystem(ConstantVectorSource([0.0]))
    builder.Connect(zero.get_output_port(), oscillator.get_input_port())
    delay = builder.AddSystem(TransportDelay(T, [before]))
    builder.Connect(oscillator.get_output_port(), delay.get_input_port())
    log = LogVectorOutput(delay.get_output_port(), builder)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    oscillator.GetMyMutableContextFromRoot(context).SetContinuousState([0.0, omega])
    simulator.get_mutable_integrator().set_target_accuracy(accuracy)
    simulator.AdvanceTo(final_time)
    found = log.FindLog(simulator.get_context())
    return found.sample_times(), found.data()[0]


def test_transport_delay_of_a_sine_is_the_shifted_sine():
    T, omega = 0.0237, 5.0
    t, y = _delayed_sine(T, 0.5, omega)
    after = t > T + 1e-12
    np.testing.assert_allclose(y[after], np.sin(omega * (t[after] - T)), atol=1e-6)
    np.testing.assert_array_equal(y[t < T - 1e-12], 0.5)  # the signal before t = 0
    # the integrator's steps never exceed T and one ends at T (the jump)
    assert np.max(np.diff(t)) <= T * (1 + 1e-9)
    assert np.min(np.abs(t - T)) < 1e-12


def test_transport_delay_refuses_a_nonpositive_delay():
    with pytest.raises(ValueError, match=r"^delay: must be positive and finite, got 0.0$"):
        TransportDelay(0.0, [0.0])


def method_of_steps(scenario, T, final_time, per_delay=4):
    """(t_n, e(t_n)) of the continuous loop with u delayed by T (u = 0 before t = T)."""
    loop = PaperLoop(scenario)
    n, m = loop.n, loop.C.shape[0]
    h = T / per_delay
    steps = int(round(final_time / h))
    e0 = loop.C @ loop.x0 - loop.C @ loop.xm0
    z = np.concatenate([loop.x0, loop.xm0, [0.0], np.zeros(2 * m)])

    def control(z):
        e = loop.C @ z[:n] - loop.C @ z[n : 2 * n]
        i_e, i_s = z[2 * n + 1 : 2 * n + 1 + m], z[2 * n + 1 + m :]
        return loop.control(e, e0, i_e, i_s), e

    def rhs(t, z, u_delayed, window_time):
        plant = loop.rhs(t, z[: 2 * n + 1], u_delayed, window_time)
        _, e = control(z)
        return np.concatenate([plant, e, np.tanh(e / loop.width)])

    # z at every grid point, dz/dt at the start and at the end of every step (one-sided: the
    # delayed u jumps at t = T, so the slope there differs on either side)
    states, starts, ends = [z], [], []

    def delayed(k, c):
        """u at t_k + c h - T, for a stage of the step that starts at t_k (0 <= c <= 1)."""
        j = k - per_delay
        if j < 0:
            return np.zeros(m)
        if c == 0.0:
            return control(states[j])[0]
        if c == 1.0:
            return control(states[j + 1])[0]
        z0, z1, f0, f1 = states[j], states[j + 1], starts[j], ends[j]
        midpoint = 0.5 * (z0 + z1) + h / 8.0 * (f0 - f1)  # cubic Hermite at c = 1/2
        return control(midpoint)[0]

    times, errors = [0.0], [e0]
    for k in range(steps):
        t = k * h
        mid = t + 0.5 * h
        k1 = rhs(t, z, delayed(k, 0.0), mid)
        starts.append(k1)
        k2 = rhs(mid, z + 0.5 * h * k1, delayed(k, 0.5), mid)
        k3 = rhs(mid, z + 0.5 * h * k2, delayed(k, 0.5), mid)
        k4 = rhs(t + h, z + h * k3, delayed(k, 1.0), mid)
        z = z + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        states.append(z)
        ends.append(rhs(t + h, z, delayed(k, 1.0), mid))
        times.append(t + h)
        errors.append(control(z)[1])
    return np.array(times), np.array(errors)


def _continuous(delay, model="transport", final_time=4.0, accuracy=1e-7):
    return load_scenario(
        overrides=[
            ("imperfections.input_delay", delay),
            ("imperfections.delay_model", model),
            ("final_time", final_time),
            ("metrics.steady_state_window", 1.0),
            ("simulator.accuracy", accuracy),
        ]
    )


#: e against the reference: |difference| <= ATOL + RTOL max_i |e_i| at each multiple of T.
#: ATOL is 1% of the 1e-3 tail spec: at 2.4 ms the loop rings at about 1e-3 near its stability
#: boundary and the two integrations drift apart in phase by a few 1e-6 over 1.5 s
ATOL, RTOL = 1e-5, 1e-3


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("delay", [0.001, 0.0024])
def test_continuous_loop_with_transport_delay_matches_method_of_steps(delay, engine):
    """e(t) over 1.5 s at every multiple of T (an integrator step ends at each in all)."""
    scenario = _continuous(delay, final_time=1.5)
    result = osp.simulate(scenario, engine=engine)
    times, errors = method_of_steps(scenario, delay, 1.5)
    multiples = np.arange(1, int(1.5 / delay + 1e-9) + 1) * delay
    drake_index = np.searchsorted(result.t, multiples - 1e-12)
    reference_index = np.searchsorted(times, multiples - 1e-12)
    assert np.allclose(result.t[drake_index], multiples, atol=1e-12)
    mine, theirs = result.e[drake_index], errors[reference_index]
    scale = np.abs(theirs).max(axis=1, keepdims=True)
    assert np.max(np.abs(mine - theirs) / (ATOL + RTOL * scale)) < 1.0


@pytest.mark.parametrize("engine", ENGINES)
def test_transport_delay_of_2_4_ms_fails_the_roll_rate_tail_spec_as_the_reference_does(engine):
    """Roll-rate tail max |e| (last 1 s of 4 s): the transport delay and the method-of-steps
    reference both above the 1e-3 spec and within 2% of each other; the Pade approximation
    of the same delay far below it (it is optimistic near the boundary)."""
    spec = 1e-3
    transport = osp.simulate(_continuous(0.0024, accuracy=1e-5), engine=engine)  # CLI's
    times, errors = method_of_steps(transport.scenario, 0.0024, 4.0)
    reference = np.max(np.abs(errors[times >= 3.0, 2]))
    mine = transport.max_steady_state_error()["roll_rate"]
    assert reference > spec and mine > spec
    assert mine == pytest.approx(reference, rel=0.02)
    pade = osp.simulate(_continuous(0.0024, "pade", accuracy=1e-5))
    assert pade.max_steady_state_error()["roll_rate"] < 1e-2 * spec


def test_an_unknown_delay_model_is_refused_in_one_line():
    with pytest.raises(
        ValueError,
        match=r"^imperfections\.delay_model: must be one of transport, pade, got 'exact'$",
    ):
        load_scenario(overrides=[("imperfections.delay_model", "exact")])


def test_the_engine_interpolates_the_history_as_the_drake_block_does():
    """The engine's history lookup (``delay_parts.fill_delayed``) against the Drake block's
    (``DelayHistory.at``) on an uneven random history: before t = 0, one point, inside,
    at a node and past the last point (the extrapolation a stage near a step's start uses)."""
    pytest.importorskip("numba")
    from drake_osprey.engine.delay_parts import fill_delayed

    rng = np.random.default_rng(3)
    times = np.cumsum(rng.uniform(1e-4, 2e-3, 40))
    values = rng.normal(size=(40, 3))
    before = np.array([0.5, -1.0, 2.0, 7.0, 8.0])
    T = np.array([0.01, 0.004])
    widths = np.array([3, 2], dtype=np.int64)
    hist = np.hstack([times[:, None], values, values[:, :2] * 10.0])
    for held in (0, 1, 2, 40):
        history = DelayHistory(times[:held], values[:held])
        second = DelayHistory(times[:held], 10.0 * values[:held, :2])
        for s in (0.002, times[min(held, 39)] + 0.01, times[12] + 0.004, times[-1] + 0.011):
            x = np.zeros(6)
            fill_delayed(s, x, hist[:held].copy() if held else hist, held, (T, widths, before, 1))
            np.testing.assert_allclose(x[1:4], history.at(s - 0.01, before[:3]), rtol=1e-12)
            np.testing.assert_allclose(x[4:6], second.at(s - 0.004, before[3:]), rtol=1e-12)
            assert x[0] == 0.0  # nothing before ``start`` is written


def _both_delays(accuracy):
    return load_scenario(
        overrides=[
            ("imperfections.input_delay", 0.0015),
            ("imperfections.measurement_delay", 0.001),
            ("final_time", 3.0),
            ("metrics.steady_state_window", 1.0),
            ("simulator.accuracy", accuracy),
        ]
    )


@pytest.mark.slow
def test_both_transport_delays_agree_on_the_engine_and_the_drake_path_at_converged_accuracy():
    """Input (1.5 ms) and measurement (1 ms, y(0) = C x(0) before t = 0) delays together:
    both paths' e(t) at every multiple of 1.5 ms, and their RMS, within the spread of the
    Drake path between accuracies 1e-8 and 1e-9."""
    pytest.importorskip("numba")
    scenario = _both_delays(1e-9)
    compiled = osp.simulate(scenario, engine="compiled")
    drake = osp.simulate(scenario)
    coarse = osp.simulate(_both_delays(1e-8))
    times = np.arange(1, 2000) * 0.0015
    times = times[times < 3.0]

    def at(result):
        return result.e[np.searchsorted(result.t, times - 1e-12)]

    spread = np.max(np.abs(at(coarse) - at(drake)))
    assert np.max(np.abs(at(compiled) - at(drake))) <= spread
    for name, value in drake.rms_error().items():
        assert compiled.rms_error()[name] == pytest.approx(value, rel=1e-6)


def test_a_sweep_of_transport_delays_and_initial_states_compiles_once():
    """T, the signal before t = 0 and x(0) are run-time inputs of the engine's code."""
    from drake_osprey.engine.structure import structure_key

    base = _both_delays(1e-7)
    imperfections = base.imperfections
    other = base.replace(
        imperfections=dataclasses.replace(
            imperfections, input_delay=0.003, measurement_delay=0.002
        ),
        initial_state=tuple(0.5 * v for v in base.initial_state),
    )
    assert structure_key(other) == structure_key(base)
    pade = base.replace(imperfections=dataclasses.replace(imperfections, delay_model="pade"))
    assert structure_key(pade) != structure_key(base)
