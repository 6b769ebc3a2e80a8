"""The Drake path's lean fused loop: signals computed after the run, windowed switching
witnesses, Python callbacks per step, the deferred first-run check."""

from __future__ import annotations

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_osprey import add_closed_loop, configure_simulator, paper_scenario
from drake_osprey.bench.callbacks import count_python_callbacks
from drake_osprey.bench.runner import with_final_time
from drake_osprey.simulation import simulate
from drake_osprey.systems.witnesses import SWITCH_WINDOW, windowed

PAPER = paper_scenario()


def test_lean_signals_equal_the_symbolic_readout_at_the_logged_samples():
    """The signals of a default run (computed after it by numpy from the expressions)
    equal the fused loop's own SymbolicVectorSystem outputs, evaluated by Drake at the
    same time and state, to 1e-12 (relative to the signal's size)."""
    short = with_final_time(PAPER, 3.0)
    result = simulate(short)  # lean: no signal ports during the run
    builder = DiagramBuilder()
    loop = add_closed_loop(builder, short)  # the full loop: signal ports
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    core = loop.internals.fused.system
    core_context = core.GetMyMutableContextFromRoot(context)
    latch = loop.internals.initial_error_latch
    latch.GetMyMutableContextFromRoot(context).get_mutable_discrete_state(0).SetFromVector(
        result.e[0]
    )
    offset = loop.internals.fused.constant_offset
    indices = np.linspace(0, len(result.t) - 1, 15).astype(int)
    for k in indices:
        context.SetTime(result.t[k])
        z = np.concatenate([result.x[k], result.x_m[k]])
        raw = core_context.get_continuous_state_vector().CopyToVector()
        plant = loop.internals.fused.state_slices["plant"]
        reference = loop.internals.fused.state_slices["reference_model"]
        # the other blocks' states from the logged signals are not all exported: set z'
        # from the run's own state trajectory where it is (x, x_m) and compare those
        # signals that read only them and time
        raw[plant] = z[: short.model.n] - offset[plant]
        raw[reference] = z[short.model.n :] - offset[reference]
        core_context.SetContinuousState(raw)
        for signal, values in (
            ("output", result.y),
            ("reference_output", result.y_m),
            ("reference_command", result.u_m),
        ):
            drake = loop.get_output_port(signal).Eval(loop.system.GetMyContextFromRoot(context))
            scale = max(1.0, float(np.max(np.abs(drake))))
            np.testing.assert_allclose(values[k], drake, rtol=0, atol=1e-12 * scale)


def test_lean_and_full_loops_give_the_same_run():
    """simulate() (lean loop) and the same run through customize (full loop, signal
    ports, logged signals) give the same samples and signals."""
    short = with_final_time(PAPER, 3.0)
    lean = simulate(short)
    full = simulate(short, customize=lambda builder, loop: None)
    np.testing.assert_array_equal(lean.t, full.t)
    for signal in ("x", "e", "u", "w_hat", "w", "u_star", "u_m", "d"):
        a, b = getattr(lean, signal), getattr(full, signal)
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12, err_msg=signal)


def test_switch_witnesses_offered_only_in_their_window():
    times = (2.0, 4.0, 6.0, 10.0)
    labels = ("w2", "w4", "w6", "w10")
    assert windowed(times, labels, 0.0) == ()
    assert windowed(times, labels, 2.0 - SWITCH_WINDOW) == ("w2",)
    assert windowed(times, labels, 1.95) == ("w2",)
    assert windowed(times, labels, 2.0) == ()  # fired: t_k is no longer ahead
    assert windowed(times, labels, 3.99) == ("w4",)
    assert windowed((1.0, 1.05), ("a", "b"), 0.96) == ("a", "b")


def test_switching_guards_run_only_near_the_switches():
    """Over the paper run the switching-time guards run a few times per switch (the
    window and the isolation), not on every step: the guard count is far below the
    steps taken, while every switch is still isolated (test_closed_loop checks the
    step boundaries)."""
    builder = DiagramBuilder()
    loop = add_closed_loop(builder, PAPER)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    configure_simulator(simulator, loop)
    simulator.Initialize()
    simulator.AdvanceTo(PAPER.final_time)
    switches = loop.system.GetSubsystemByName("reference_command_witnesses")
    steps = simulator.get_integrator().get_num_steps_taken()
    assert 0 < switches.guard_evaluations < 0.2 * steps, (switches.guard_evaluations, steps)


def test_default_run_python_callbacks_per_step():
    """The default Drake run makes about one Python callback per integrator step (issue
    10: <= 1.2): the per-step monitor, plus the gust-end guard only on the steps after the
    monitor armed it near d_g = 2H (loop/limits.py GustEndWatch), not from t1 on."""
    result, callbacks, counts = count_python_callbacks(simulate, PAPER)
    per_step = callbacks / result.steps
    assert 0.9 <= per_step <= 1.2, (per_step, counts)
    assert result.extras["gust_end_armed"] == 1, result.extras
    assert result.rejected_steps is not None and result.derivative_evaluations > 0


def test_summary_counts_the_python_callbacks_the_profiler_sees():
    """summary.json's python_callbacks on the default Drake path (the systems' own
    counters) equals the count of calls from C++ into Python seen by sys.setprofile."""
    short = with_final_time(PAPER, 4.0)
    result, callbacks, counts = count_python_callbacks(simulate, short)
    assert result.summary()["python_callbacks"] == callbacks, counts
    python_backend = simulate(short, backend="python")
    assert python_backend.python_callbacks is None  # its blocks do not count theirs
