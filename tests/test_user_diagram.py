"""The loop in a user's own diagram: add_closed_loop + plain Drake primitives + Simulator.

Each test checks against an independent computation (numpy on the scenario's matrices, a
Drake primitive's own log, a property of the draws), never against the code's own output.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np
import pytest
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import MonteCarloSimulation, RandomSimulationResult, Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, ZeroOrderHold

import drake_osprey as osp

PAPER = osp.paper_scenario()
N, M = PAPER.model.n, PAPER.model.m
C = np.asarray(PAPER.model.C_matrix, dtype=float)
X0 = np.asarray(PAPER.initial_state_vector, dtype=float)
REPO = Path(__file__).resolve().parents[1]


def _zoh_loop(period: float, backend: str = "fused", scenario=PAPER):
    """The user's diagram: the loop with its control connection open and a Drake
    ZeroOrderHold(period) between controller and plant, e logged at every step."""
    builder = DiagramBuilder()
    loop = osp.add_closed_loop(builder, scenario, backend=backend, connect={"control": False})
    hold = builder.AddSystem(ZeroOrderHold(period, M))
    builder.Connect(loop.get_control_output_port(), hold.get_input_port())
    builder.Connect(hold.get_output_port(), loop.get_plant_control_input_port())
    logger = LogVectorOutput(loop.get_output_port("tracking_error"), builder)
    diagram = builder.Build()
    return diagram, loop, logger


def _eval(port, root_context):
    """A port's value in the root context (the port's own system's subcontext)."""
    return np.asarray(port.Eval(port.get_system().GetMyContextFromRoot(root_context)))


# ------------------------------------------------------------------ 1. 1 kHz ZOH


@pytest.mark.parametrize("backend", osp.BACKENDS)
@pytest.mark.slow
def test_zero_order_hold_1khz_tracks(backend):
    """A 1 kHz sampled controller still tracks: e(0) = C x(0) - C x_m(0) with x_m(0) = 0,
    and max |e| over the last 5 s of the 20 s run is below 1e-3 (Drake's own logger)."""
    assert np.all(PAPER.reference_model.initial_state_vector(N) == 0.0)
    diagram, loop, logger = _zoh_loop(0.001, backend)
    simulator = Simulator(diagram)
    osp.configure_simulator(simulator, loop)
    simulator.Initialize()
    simulator.AdvanceTo(PAPER.final_time)
    context = simulator.get_context()
    assert context.get_time() == pytest.approx(20.0)
    np.testing.assert_allclose(loop.initial_error(context), C @ X0, rtol=0, atol=1e-12)
    log = logger.FindLog(context)
    t, e = log.sample_times(), log.data()
    assert e.shape[0] == M and t[-1] == pytest.approx(20.0)
    late = t >= 15.0
    assert late.sum() > 100
    assert np.max(np.abs(e[:, late])) < 1e-3


# ------------------------------------------------------------------ 2. 100 Hz ZOH


def test_zero_order_hold_100hz_diverges_and_stops():
    """A 100 Hz hold destabilizes the loop: the monitor stops the run (RuntimeError) at a
    named time and signal, well before 20 s of simulated time and quickly in wall time."""
    start = time.perf_counter()
    diagram, loop, _ = _zoh_loop(0.01)
    simulator = Simulator(diagram)
    monitor = osp.configure_simulator(simulator, loop)
    simulator.Initialize()
    with pytest.raises(RuntimeError):
        simulator.AdvanceTo(PAPER.final_time)
    wall = time.perf_counter() - start
    failure = monitor.failure
    assert 0.0 < failure["time"] < PAPER.final_time
    assert failure["time"] == pytest.approx(simulator.get_context().get_time())
    assert isinstance(failure["signal"], str) and failure["signal"]
    assert failure["signal"] in monitor.names
    message = monitor.message()
    assert message.startswith("simulation diverged at t =")
    assert failure["signal"] in message
    assert wall < 10.0, f"the diverging run took {wall:.1f} s of wall time"


# ------------------------------------------------------------------ 3. MonteCarlo


MC_FINAL_TIME = 0.5
SPREAD = (0.2, 0.05, 0.1, 0.05, 0.05, 0.1, 0.1, 0.02)


@pytest.mark.parametrize("backend", osp.BACKENDS)
def test_monte_carlo_simulation_draws_initial_states(backend):
    """Drake's MonteCarloSimulation on a loop with a uniform x(0): each run's e(0) is C times
    its drawn x(0), every draw lies in x(0) +- spread and no two draws coincide."""
    assert len(SPREAD) == N
    metrics = dataclasses.replace(PAPER.metrics, steady_state_window=MC_FINAL_TIME)
    scenario = PAPER.replace(final_time=MC_FINAL_TIME, metrics=metrics)
    distribution = osp.InitialStateDistribution(spread=SPREAD, kind="uniform")
    loops = {}  # id(diagram) -> loop handle
    records = []  # (e(0), drawn x(0), time reached) per run

    def make_simulator(generator):
        builder = DiagramBuilder()
        loop = osp.add_closed_loop(
            builder, scenario, backend=backend, initial_state_distribution=distribution
        )
        diagram = builder.Build()
        loops[id(diagram)] = (loop, diagram)  # keep both alive
        simulator = Simulator(diagram)
        osp.configure_simulator(simulator, loop)
        return simulator

    def output(system, context):
        loop, _ = loops[id(system)]
        e0 = np.array(loop.initial_error(context))
        x0 = np.array(loop.drawn_initial_state(context))
        records.append((e0, x0, context.get_time()))
        return float(np.linalg.norm(e0))

    results = MonteCarloSimulation(
        make_simulator=make_simulator,
        output=output,
        final_time=MC_FINAL_TIME,
        num_samples=5,
        generator=RandomGenerator(20240609),
    )
    assert len(results) == 5 and len(records) == 5
    assert all(isinstance(r, RandomSimulationResult) for r in results)
    spread = np.asarray(SPREAD)
    for result, (e0, x0, reached) in zip(results, records):
        assert reached == pytest.approx(MC_FINAL_TIME)
        assert x0.shape == (N,) and e0.shape == (M,)
        # x_m(0) = 0, so e(0) = y(0) - y_m(0) = C x(0)
        np.testing.assert_allclose(e0, C @ x0, rtol=0, atol=1e-12)
        assert np.all(np.abs(x0 - X0) <= spread + 1e-15)
        assert result.output == pytest.approx(np.linalg.norm(C @ x0), rel=1e-12)
    draws = [x0 for _, x0, _ in records]
    for i in range(len(draws)):
        assert not np.allclose(draws[i], X0), "a draw equals the undisturbed x(0)"
        for j in range(i):
            assert not np.allclose(draws[i], draws[j]), f"draws {j} and {i} coincide"


# ------------------------------------------------------------------ 4. handle and ports


def _expected_size(signal: str) -> int:
    return N if signal in ("state", "reference_state", "disturbance") else M


@pytest.mark.parametrize("backend", osp.BACKENDS)
def test_handle_ports_and_default_context(backend):
    """Every signal is an output port of its size; a connected connection's input is a
    KeyError naming the connect= fix; open connections are inputs of their size; a default
    context holds the scenario's x(0) and x_m(0) = 0."""
    builder = DiagramBuilder()
    loop = osp.add_closed_loop(builder, PAPER, backend=backend)
    assert loop.backend == backend
    for signal in osp.SIGNALS:
        assert loop.get_output_port(signal).size() == _expected_size(signal), signal
    for connection in osp.CONNECTIONS:
        with pytest.raises(KeyError) as info:
            loop.get_input_port(connection)
        assert f"connect={{{connection!r}: False}}" in str(info.value)
    with pytest.raises(KeyError):
        loop.get_plant_control_input_port()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    np.testing.assert_array_equal(_eval(loop.get_output_port("state"), context), X0)
    np.testing.assert_array_equal(_eval(loop.get_output_port("reference_state"), context), 0.0)
    np.testing.assert_allclose(_eval(loop.get_output_port("output"), context), C @ X0, atol=1e-15)

    # every connection open
    builder = DiagramBuilder()
    loop = osp.add_closed_loop(
        builder, PAPER, backend=backend, connect=dict.fromkeys(osp.CONNECTIONS, False)
    )
    for signal in osp.SIGNALS:
        assert loop.get_output_port(signal).size() == _expected_size(signal), signal
    for connection, (source, _) in osp.CONNECTIONS.items():
        port = loop.get_input_port(connection)
        assert port.size() == _expected_size(source), connection
    assert loop.get_plant_control_input_port().size() == M
    assert loop.get_controller_output_input_port().size() == M
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    np.testing.assert_array_equal(_eval(loop.get_output_port("state"), context), X0)
    np.testing.assert_array_equal(_eval(loop.get_output_port("reference_state"), context), 0.0)


# ------------------------------------------------------------------ 5. witness pruning


def _guard_counters(loop):
    if loop.backend == "python":
        return {"reference_command": loop.reference_command, "gust": loop.gust}
    return {
        "reference_command": loop.system.GetSubsystemByName("reference_command_witnesses"),
        "gust": loop.system.GetSubsystemByName("gust_witnesses"),
    }


@pytest.mark.parametrize("backend", osp.BACKENDS)
def test_witnesses_pruned_after_last_switch_and_gust_end(backend):
    """After the last u_m switch (10 s) and the gust's end (d_g = 2H), no guard is evaluated
    any more: the counts at 10.5 s are > 0 and unchanged at 20 s."""
    assert max(PAPER.reference_command.switching_times()) == 10.0
    builder = DiagramBuilder()
    loop = osp.add_closed_loop(builder, PAPER, backend=backend)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    osp.configure_simulator(simulator, loop)
    simulator.Initialize()
    simulator.AdvanceTo(10.5)
    counters = _guard_counters(loop)
    before = {name: system.guard_evaluations for name, system in counters.items()}
    assert all(count > 0 for count in before.values()), before
    if backend == "python":
        gust_context = loop.gust.GetMyContextFromRoot(simulator.get_context())
        distance = gust_context.get_continuous_state_vector().CopyToVector()[0]
        assert distance >= 2.0 * PAPER.gust.gust_length * (1 - 1e-9)
    simulator.AdvanceTo(PAPER.final_time)
    after = {name: system.guard_evaluations for name, system in counters.items()}
    assert simulator.get_context().get_time() == pytest.approx(PAPER.final_time)
    assert after == before


# ------------------------------------------------------------------ 6. no configure


@pytest.mark.parametrize("backend", osp.BACKENDS)
def test_forgotten_configure_simulator_names_it(backend):
    """A plain Simulator without configure_simulator (no context accuracy) fails with a
    message that says what to call."""
    builder = DiagramBuilder()
    loop = osp.add_closed_loop(builder, PAPER, backend=backend)
    assert loop is not None
    diagram = builder.Build()
    with pytest.raises(RuntimeError, match="configure_simulator"):
        Simulator(diagram).AdvanceTo(1.0)


# ------------------------------------------------------------------ 7. import cost


def test_import_and_cli_without_figures_do_not_import_matplotlib(tmp_path, run_python):
    out = tmp_path / "out"
    code = f"""
        import sys
        import drake_osprey
        assert "matplotlib" not in sys.modules, "import drake_osprey imported matplotlib"
        print("IMPORT_OK")
        from drake_osprey import cli
        assert "matplotlib" not in sys.modules, "import drake_osprey.cli imported matplotlib"
        rc = cli.main(["simulate", "--no-figures", "--out", {str(out)!r}])
        assert rc in (0, None), rc
        bad = sorted(m for m in sys.modules if m.split(".")[0] == "matplotlib")
        assert not bad, "simulate --no-figures imported " + ", ".join(bad[:5])
        print("CLI_OK")
    """
    proc = run_python(code, tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "IMPORT_OK" in proc.stdout and "CLI_OK" in proc.stdout
    assert out.is_dir() and any(out.iterdir())
    assert not list(out.rglob("*.png"))


# ------------------------------------------------------------------ 8. simulate(customize)


def test_simulate_customize_with_zero_order_hold(paper_result):
    """simulate(connect=, customize=) with a 1 kHz hold: RMS error within 1% of the
    continuous loop's, and e(0) = C x(0)."""

    def customize(builder, loop):
        hold = builder.AddSystem(ZeroOrderHold(0.001, M))
        builder.Connect(loop.get_control_output_port(), hold.get_input_port())
        builder.Connect(hold.get_output_port(), loop.get_plant_control_input_port())

    held = osp.simulate(PAPER, connect={"control": False}, customize=customize)
    assert isinstance(held, osp.SimulationResult)
    assert held.failure is None
    assert held.t[-1] == pytest.approx(PAPER.final_time)
    np.testing.assert_allclose(held.e[0], C @ X0, rtol=0, atol=1e-12)
    rms_held, rms_plain = held.rms_error(), paper_result.rms_error()
    assert rms_held.keys() == rms_plain.keys() and len(rms_held) == M
    for name, value in rms_plain.items():
        assert value > 0
        assert rms_held[name] == pytest.approx(value, rel=0.01), name
