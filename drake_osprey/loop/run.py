"""The Drake path: :func:`simulate_on_drake` and :func:`simulate_diagram`.

:func:`simulate_on_drake` builds the loop (:func:`~drake_osprey.loop.build.add_closed_loop`),
lets ``customize(builder, loop)`` add blocks between the open connections, logs every
signal at the integrator's own steps (a periodic logger would force extra steps), runs a
``Simulator`` prepared by :func:`~drake_osprey.loop.simulator.configure_simulator`
(error-controlled by default, context accuracy for witness isolation, divergence monitor,
seeded noise) and returns a :class:`~drake_osprey.result.SimulationResult`.
:func:`simulate_diagram` does the same for a Diagram the caller built.
"""

from __future__ import annotations

import re
import time

from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_osprey.loop.backends import DEFAULT_BACKEND
from drake_osprey.loop.build import add_closed_loop
from drake_osprey.loop.limits import RunLimits, keep_latest_samples, watch_gust_end
from drake_osprey.loop.simulator import configure_simulator
from drake_osprey.result import SimulationError, SimulationResult
from drake_osprey.scenario import Scenario

__all__ = ["simulate_diagram", "simulate_on_drake"]


def simulate_on_drake(
    scenario: Scenario,
    *,
    backend: str = DEFAULT_BACKEND,
    connect=None,
    customize=None,
    initial_state_distribution=None,
) -> SimulationResult:
    """The Drake path of :func:`drake_osprey.simulation.simulate`: builds the loop, lets
    ``customize(builder, loop)`` add blocks, logs every signal at the integrator's steps and
    runs it with :func:`simulate_diagram`."""
    builder = DiagramBuilder()
    loop = add_closed_loop(
        builder,
        scenario,
        backend=backend,
        connect=connect,
        initial_state_distribution=initial_state_distribution,
        signal_ports=customize is not None,  # nobody reads them otherwise
    )
    if customize is not None:
        customize(builder, loop)
    loop.add_loggers(builder)
    diagram = builder.Build()
    diagram.set_name("osprey_closed_loop")
    return simulate_diagram(diagram, loop)


def simulate_diagram(diagram, loop, *, simulator=None, final_time=None) -> SimulationResult:
    """Runs a Diagram that holds ``loop`` (with ``loop.add_loggers(builder)`` called
    before ``Build``) to ``final_time`` [s] (default: the scenario's) and returns the same
    result, logs and metrics as :func:`simulate`."""
    scenario = loop.scenario
    final_time = scenario.final_time if final_time is None else float(final_time)
    if not loop.has_loggers:
        raise ValueError("loop: no loggers; call loop.add_loggers(builder) before Build")
    simulator = Simulator(diagram) if simulator is None else simulator
    monitor = configure_simulator(simulator, loop)
    context = simulator.get_mutable_context()
    config = scenario.simulator
    watch = watch_gust_end(diagram, loop)
    limits = RunLimits(simulator, scenario, monitor, watch)
    integrator = simulator.get_integrator()
    counts = [0, 0, 0]  # steps, evaluations, rejections before each re-initialization
    resume_calls = 0
    start = time.perf_counter()
    message = failure_time = failure_signal = None
    before = None
    try:
        with limits:
            simulator.Initialize()
            before = _python_calls(diagram, limits)
            simulator.AdvanceTo(final_time)
            while watch is not None and watch.pending is not None:
                # the monitor stopped the run to arm the gust-end witness (limits.py);
                # re-initializing resets the integrator's statistics: keep them
                for k, value in enumerate(_statistics(integrator)):
                    counts[k] += value
                mid = _python_calls(diagram, limits)
                watch.resume(simulator)
                if mid is not None:  # its callbacks come from Initialize, not AdvanceTo
                    resume_calls += _python_calls(diagram, limits) - mid
                simulator.AdvanceTo(final_time)
            limits.final_check(context)
    except RuntimeError as err:
        if limits.failure:
            message, failure_signal, failure_time = limits.failure
        elif monitor.failure:
            message = monitor.message()
            failure_signal = monitor.failure["signal"]
            failure_time = monitor.failure["time"]
        else:
            now = context.get_time()
            detail = " ".join(str(err).split())
            if "maximum step size is less than the minimum" in detail:
                failure_signal = "simulator.max_step_size"
            else:
                failure_signal = monitor.fastest_entry(context)
            floor = re.search(r"smaller than minimum allowed \(([^)]*)\)", detail)
            if floor:
                detail = (
                    f"error control wants a step below the minimum step size {floor.group(1)} s"
                    " (minimum_step_size): the run is going unstable or is too stiff for "
                    f"{config.integration_scheme}"
                )
            message = f"integrator failed at t = {now:.6g} s in {failure_signal}: {detail}"
            failure_time = now
    wall = time.perf_counter() - start
    after = _python_calls(diagram, limits)
    callbacks = None
    if before is not None and after is not None:
        callbacks = after - before - resume_calls  # calls from AdvanceTo
    steps, evaluations, rejected = (c + v for c, v in zip(counts, _statistics(integrator)))
    t, data = loop.collect(context)
    moments = loop.moments(context)
    if watch is not None and watch.arms:
        keep = keep_latest_samples(t)  # a re-initialization logs its time again
        t, data = t[keep], {signal: values[keep] for signal, values in data.items()}
    extras = {}
    if watch is not None:
        extras.update(
            gust_end_armed=watch.arms,
            gust_end_undone_steps=watch.undone_steps,
            gust_end_arming_callbacks=resume_calls,
        )
    if loop.imperfections is not None:
        extras["imperfections"] = loop.imperfections
    result = SimulationResult.from_signals(
        scenario,
        loop.backend,
        t,
        data,
        failure=None if message is None else (message, failure_time, failure_signal),
        extras=extras,
        steps=steps,
        derivative_evaluations=evaluations,
        wall_time_s=wall,
        rejected_steps=rejected,
        python_callbacks=callbacks,
        moments=moments,
    )
    if result.failed:
        raise SimulationError.of(result)
    return result


def _statistics(integrator) -> tuple[int, int, int]:
    """The integrator's steps taken, derivative evaluations and step shrinkages from
    error control since its last initialization."""
    return (
        integrator.get_num_steps_taken(),
        integrator.get_num_derivative_evaluations(),
        integrator.get_num_step_shrinkages_from_error_control(),
    )


def _python_calls(diagram, limits) -> int | None:
    """Python callbacks made so far by the simulator's monitor and the diagram's Python
    systems (each counts its own: ``python_calls``), or None when a Python system of the
    diagram does not count them (a user's block, the ``python`` backend's blocks)."""
    from drake_osprey.loop.simulator import _leaves

    total = limits.calls
    for system in _leaves(diagram):
        if type(system).__module__.startswith("pydrake."):
            continue  # C++: no Python callback
        calls = getattr(system, "python_calls", None)
        if calls is None:
            return None
        total += calls
    return total
