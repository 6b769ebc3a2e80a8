"""One run of the 6-DOF loop on Drake: :func:`simulate_sixdof`.

Builds :func:`~drake_osprey.loop.sixdof.add_sixdof_loop`, logs every signal at the
integrator's own steps, runs Drake's ``Simulator`` with the scenario's integrator settings
(error-controlled, context accuracy set) and returns a
:class:`~drake_osprey.result.SimulationResult` whose outputs, references, errors and inputs
are deviations from trim (``x`` the 8 linear-model states as deviations). The 6-DOF state
(12, ``aircraft_state``), the wind (6, ``wind``) and the trim are in ``result.extras``. A run
stops as failed when the 6-DOF state leaves the model's domain: |theta| above 80 deg (the
Euler angles' singularity at 90 deg), airspeed below 1 m/s, any state above
``divergence_bound``, or the wall-clock limit. The RMS, MSE and J come from the integrals of
e e^T and u u^T carried as states (:mod:`drake_osprey.loop.quadrature`), as on the linear
loop.
"""

from __future__ import annotations

import math
import time

import numpy as np

from drake_osprey.loop.quadrature import MOMENT_SIGNALS, add_moment_quadrature, moments
from drake_osprey.loop.sixdof import add_sixdof_loop
from drake_osprey.result import SimulationError, SimulationResult
from drake_osprey.scenario import Scenario

__all__ = ["MAX_PITCH", "MIN_AIRSPEED", "seed_turbulence", "simulate_sixdof"]

#: the largest |theta| (rad) a run may reach: 80 deg, short of the Euler singularity at 90
MAX_PITCH = math.radians(80.0)
#: the smallest body speed (m/s) a run may reach (alpha and beta need a relative wind)
MIN_AIRSPEED = 1.0


def seed_turbulence(loop, root_context) -> None:
    """Draws the Dryden noise source's state from ``RandomGenerator(plant.turbulence_seed)``
    and the sensor noise's from ``RandomGenerator(imperfections.noise_seed)``."""
    from pydrake.common import RandomGenerator

    scenario = loop.scenario
    for source, seed in (
        (loop.turbulence_source, scenario.plant.turbulence_seed),
        (loop.noise_source, scenario.imperfections.noise_seed),
    ):
        if source is not None:
            generator = RandomGenerator(int(seed))
            source.SetRandomContext(source.GetMyMutableContextFromRoot(root_context), generator)


def _check(loop, context, bound: float, deadline: float):
    """(message, signal) when the run must stop, else None."""
    x = loop.aircraft.get_state_output_port().Eval(loop.aircraft.GetMyContextFromRoot(context))
    if not np.all(np.isfinite(x)) or np.max(np.abs(x[3:])) > bound:
        return "the 6-DOF state diverged", "aircraft_state"
    if abs(x[7]) > MAX_PITCH:
        return "|pitch angle| exceeded 80 deg (Euler-angle singularity at 90)", "theta"
    if np.linalg.norm(x[3:6]) < MIN_AIRSPEED:
        return "the airspeed fell below 1 m/s", "velocity"
    if time.perf_counter() > deadline:
        return "the wall-clock limit was reached", "wall_clock_limit"
    return None


def simulate_sixdof(scenario: Scenario, *, final_time: float | None = None) -> SimulationResult:
    """Runs the 6-DOF loop of ``scenario`` to ``final_time`` s (default: the scenario's)."""
    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
    from pydrake.systems.framework import DiagramBuilder, EventStatus
    from pydrake.systems.primitives import LogVectorOutput

    final_time = scenario.final_time if final_time is None else float(final_time)
    builder = DiagramBuilder()
    loop = add_sixdof_loop(builder, scenario)
    loggers = {name: LogVectorOutput(port, builder) for name, port in loop.signals.items()}
    m = scenario.model.m
    quadrature = add_moment_quadrature(
        builder, {s: (loop.signals[s], slice(0, m)) for s in MOMENT_SIGNALS}, m
    )
    diagram = builder.Build()
    diagram.set_name("sixdof_closed_loop")
    simulator = Simulator(diagram)
    ApplySimulatorConfig(scenario.simulator, simulator)
    context = simulator.get_mutable_context()
    context.SetAccuracy(scenario.simulator.accuracy)
    simulator.get_mutable_integrator().set_requested_minimum_step_size(scenario.minimum_step)
    seed_turbulence(loop, context)
    if loop.actuator is not None and scenario.plant.trim_feedforward:
        loop.actuator.GetMyMutableContextFromRoot(context).SetContinuousState(loop.trim.inputs)
    start = time.perf_counter()
    deadline = start + scenario.wall_clock_limit
    stop = []

    def monitor(root):
        failure = _check(loop, root, scenario.divergence_bound, deadline)
        if failure is not None:
            stop.append((*failure, root.get_time()))
            return EventStatus.ReachedTermination(diagram, failure[0])
        return EventStatus.Succeeded()

    simulator.set_monitor(monitor)
    message = None
    try:
        simulator.Initialize()
        simulator.AdvanceTo(final_time)
    except RuntimeError as err:
        message = (
            f"integrator failed at t = {context.get_time():.6g} s: {' '.join(str(err).split())}"
        )
        stop.append((message, "integrator", context.get_time()))
    wall = time.perf_counter() - start
    data = {name: logger.FindLog(context) for name, logger in loggers.items()}
    t = data["output"].sample_times()
    signals = {name: log.data().T for name, log in data.items()}
    n = scenario.model.n
    zeros_m, zeros_n = np.zeros((t.size, m)), np.zeros((t.size, n))
    signals.update(disturbance=zeros_n, w=zeros_m, optimal_control=zeros_m)
    failure = None
    if stop:
        what, signal, when = stop[0]
        failure = (f"the 6-DOF run stopped at t = {when:.6g} s: {what}", when, signal)
    integrator = simulator.get_integrator()
    result = SimulationResult.from_signals(
        scenario,
        "python",
        t,
        signals,
        failure=failure,
        extras={
            "plant": "fixed_wing_6dof",
            "aircraft_state": signals["aircraft_state"],
            "wind": signals["wind"],
            "trim_state": loop.trim.x,
            "trim_inputs": loop.trim.inputs,
            "trim_residual": loop.trim.residual,
        },
        steps=integrator.get_num_steps_taken(),
        derivative_evaluations=integrator.get_num_derivative_evaluations(),
        wall_time_s=wall,
        rejected_steps=integrator.get_num_step_shrinkages_from_error_control(),
        moments=moments(quadrature, context),
    )
    if result.failed:
        raise SimulationError.of(result)
    return result
