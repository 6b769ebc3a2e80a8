"""Running the closed loop: :func:`simulate` and :func:`simulate_diagram`.

:func:`simulate` builds the loop (:func:`~drake_osprey.loop.closed_loop.add_closed_loop`),
lets ``customize(builder, loop)`` add blocks between the open connections, logs every
signal at the integrator's own steps (a periodic logger would force extra steps), runs a
``Simulator`` prepared by :func:`~drake_osprey.loop.simulator.configure_simulator`
(error-controlled by default, context accuracy for witness isolation, divergence monitor)
and returns a :class:`~drake_osprey.loop.result.SimulationResult`.
:func:`simulate_diagram` does the same for a Diagram the caller built.
"""

from __future__ import annotations

import re
import time

from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_osprey.engine.run import (
    ENGINES,
    EngineUnsupported,
    note,
    simulate_compiled,
    unsupported_reason,
)
from drake_osprey.loop.backends import BACKENDS, DEFAULT_BACKEND, check_backend
from drake_osprey.loop.closed_loop import add_closed_loop
from drake_osprey.loop.limits import RunLimits
from drake_osprey.loop.result import RESULT_SIGNALS, SimulationError, SimulationResult
from drake_osprey.loop.simulator import configure_simulator
from drake_osprey.scenario import Scenario, paper_scenario

__all__ = [
    "BACKENDS",
    "SimulationError",
    "SimulationResult",
    "simulate",
    "simulate_diagram",
]


def simulate(
    scenario: Scenario | None = None,
    *,
    backend: str = DEFAULT_BACKEND,
    final_time: float | None = None,
    connect=None,
    customize=None,
    initial_state_distribution=None,
    engine: str = "drake",
) -> SimulationResult:
    """Runs ``scenario`` (default: the paper's) and returns the logged signals.

    ``backend``: "fused" (default) or "python" (:data:`BACKENDS`), the same equations.
    ``connect`` and ``customize(builder, loop)``: leave connections open and wire your own
    blocks into them (e.g. a ``ZeroOrderHold`` between controller and plant). Raises
    ValueError for bad input before anything is built, and
    :class:`~drake_osprey.loop.result.SimulationError` (with the partial result) for a
    run that diverges or whose integrator fails.

    ``engine``: "drake" (default) or "compiled" (:mod:`drake_osprey.engine`: the same
    closed loop generated from the blocks' symbolic form and compiled with numba; what it
    does not support runs on Drake with a one-line note on stderr).
    """
    scenario = paper_scenario() if scenario is None else scenario
    if final_time is not None:
        scenario = scenario.replace(final_time=final_time)
    if engine not in ENGINES:
        raise ValueError(f"engine: must be one of {', '.join(ENGINES)}, got {engine!r}")
    from drake_osprey.loop.imperfections import needs_wiring, simulate_imperfect

    wiring = needs_wiring(scenario)  # imperfections, discrete-time controller (issue 11)
    if engine == "compiled":
        check_backend(backend)
        reason = unsupported_reason(
            scenario, connect=connect, customize=customize, distribution=initial_state_distribution
        )
        if reason is None:
            try:
                return simulate_compiled(scenario)
            except EngineUnsupported as err:
                reason = str(err)
        note(reason)
    if wiring:
        return simulate_imperfect(
            scenario,
            backend=backend,
            connect=connect,
            customize=customize,
            initial_state_distribution=initial_state_distribution,
        )
    builder = DiagramBuilder()
    loop = add_closed_loop(
        builder,
        scenario,
        backend=backend,
        connect=connect,
        initial_state_distribution=initial_state_distribution,
    )
    if customize is not None:
        customize(builder, loop)
    loop.add_loggers(builder)
    diagram = builder.Build()
    diagram.set_name("osprey_closed_loop")
    return simulate_diagram(diagram, loop)


def simulate_diagram(diagram, loop, *, simulator=None, final_time=None) -> SimulationResult:
    """Runs a Diagram that holds ``loop`` (with ``loop.add_loggers(builder)`` called
    before ``Build``) to ``final_time`` (default: the scenario's) and returns the same
    result, logs and metrics as :func:`simulate`."""
    scenario = loop.scenario
    final_time = scenario.final_time if final_time is None else float(final_time)
    if not loop.loggers:
        raise ValueError("loop: no loggers; call loop.add_loggers(builder) before Build")
    simulator = Simulator(diagram) if simulator is None else simulator
    monitor = configure_simulator(simulator, loop)
    context = simulator.get_mutable_context()
    config = scenario.simulator
    limits = RunLimits(simulator, scenario, monitor)
    start = time.perf_counter()
    message = failure_time = failure_signal = None
    try:
        with limits:
            simulator.Initialize()
            simulator.AdvanceTo(final_time)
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
    integrator = simulator.get_integrator()
    t, data = loop.collect(context)
    result = SimulationResult(
        scenario=scenario,
        backend=loop.backend,
        t=t,
        steps=integrator.get_num_steps_taken(),
        derivative_evaluations=integrator.get_num_derivative_evaluations(),
        wall_time_s=wall,
        failure=message,
        rejected_steps=integrator.get_num_step_shrinkages_from_error_control(),
        **{key: data[signal] for key, signal in RESULT_SIGNALS.items()},
    )
    if message is not None:
        result.extras.update(failure_time=failure_time, failure_signal=failure_signal)
        raise SimulationError(message, failure_time, failure_signal, result)
    return result
