"""The 6-DOF loop on the compiled engine: :func:`simulate_sixdof_compiled`.

The code of :func:`~drake_osprey.engine.sixdof_source.sixdof_loop_source`, integrated by
``dopri5_template.py`` with stops at the reference switches, the gust's onset and end, the
discrete update and every held Dryden (or sensor-noise) sample. x(0) is set per run: the
aircraft at the trim plus the scenario's deviation (as
:func:`~drake_osprey.loop.sixdof.add_sixdof_loop`), the actuators at the trim inputs with
``trim_feedforward``; e(0) comes from the controller's initialization event; p (the
controller's gains) from the scenario's own Diagram. The run stops
where the Drake path's monitor stops it (:func:`sixdof_stop`: |theta| above
:data:`~drake_osprey.loop.sixdof_run.MAX_PITCH`, airspeed below
:data:`~drake_osprey.loop.sixdof_run.MIN_AIRSPEED`, a velocity or rate above
``divergence_bound``), checked after every accepted step, as Drake's monitor is. The result
is the Drake path's: the same signals, the same extras, built by ``from_signals``.
"""

from __future__ import annotations

import numpy as np

from drake_osprey.aircraft.linear import LINEAR_STATES
from drake_osprey.engine.events import event_times, noise_table
from drake_osprey.engine.sixdof_source import controller_parameters, gust_on, gust_stop_times
from drake_osprey.engine.structure import compiled_loop
from drake_osprey.loop.sixdof import trim_of
from drake_osprey.loop.sixdof_run import MAX_PITCH, MIN_AIRSPEED
from drake_osprey.result import SimulationError, SimulationResult

__all__ = ["simulate_sixdof_compiled", "sixdof_stop"]

SCHEME = "dormand_prince5(4)"


def sixdof_stop(aircraft_states: np.ndarray, bound: float):
    """(row, what, signal) of the first 6-DOF state (rows of 12) out of the model's domain,
    or None: the Drake path's monitor (:func:`drake_osprey.loop.sixdof_run._check`)."""
    x = np.asarray(aircraft_states, dtype=float)
    diverged = ~np.all(np.isfinite(x), axis=1) | (np.max(np.abs(x[:, 3:]), axis=1) > bound)
    pitch = np.abs(x[:, 7]) > MAX_PITCH
    slow = np.linalg.norm(x[:, 3:6], axis=1) < MIN_AIRSPEED
    bad = diverged | pitch | slow
    if not bad.any():
        return None
    row = int(np.argmax(bad))
    for flags, what, signal in (
        (diverged, "the 6-DOF state diverged", "aircraft_state"),
        (pitch, "|pitch angle| exceeded 80 deg (Euler-angle singularity at 90)", "theta"),
        (slow, "the airspeed fell below 1 m/s", "velocity"),
    ):
        if flags[row]:
            return row, what, signal
    return None  # pragma: no cover


def _stops(scenario, source):
    stops, kinds = event_times(scenario, source.sample_period, source.noise_period)
    if gust_on(scenario):
        extra = [s for s in gust_stop_times(scenario) if 0 < s < scenario.final_time]
        merged = np.unique(np.concatenate([stops, extra]))
        merged_kinds = np.zeros(merged.size, dtype=np.int64)
        merged_kinds[np.searchsorted(merged, stops)] = kinds
        stops, kinds = merged, merged_kinds
    return stops, kinds


def _initial_state(scenario, source, loop) -> np.ndarray:
    z0 = source.z0.copy()
    trim = trim_of(scenario)
    x0 = trim.x.copy()
    x0[list(LINEAR_STATES)] += scenario.initial_state_vector
    z0[source.state_slices["aircraft"]] = x0
    if "actuators" in source.state_slices and scenario.plant.trim_feedforward:
        z0[source.state_slices["actuators"]] = trim.inputs
    if source.noise_slice is not None:
        plant = scenario.plant
        if source.entry_names[source.noise_slice.start].startswith("noise") and (
            plant.turbulence != "none"
        ):
            table = noise_table(
                scenario,
                size=3,
                period=plant.turbulence_sample_period,
                seed=plant.turbulence_seed,
            )
        else:
            table = noise_table(scenario)
        z0[source.noise_slice] = table[0]
    else:
        table = np.zeros((1, 1))
    return z0, np.ascontiguousarray(table)


def simulate_sixdof_compiled(scenario, parameters=None) -> SimulationResult:
    """Runs the 6-DOF loop of ``scenario`` on the compiled engine (module docstring)."""
    from drake_osprey.engine.run import EngineParameters, integrate

    parameters = EngineParameters() if parameters is None else parameters
    loop = compiled_loop(scenario)
    source, module = loop.source, loop.module
    before, table = _initial_state(scenario, source, loop)
    p = controller_parameters(scenario)  # the gains: run-time inputs of the code
    z0 = np.empty_like(before)
    module.initialize(0.0, before, p, z0)
    stops, kinds = _stops(scenario, source)
    # the template's bound covers every state and the positions grow without bound:
    # sixdof_stop checks the domain instead
    (ts, zs, counters, status, bad, moments), wall, interrupted = integrate(
        module, source, scenario, parameters, z0, p, (stops, kinds, table), np.inf, False
    )
    stacked = module.signals_at(ts, zs, p)
    signals = {s: stacked[:, cut] for s, cut in source.signal_slices.items()}
    failure = None
    # after every accepted step, not at t = 0 (Drake calls its monitor after each step)
    found = sixdof_stop(signals["aircraft_state"][1:], float(scenario.divergence_bound))
    if found is not None:
        row, what, signal = found
        row += 1
        ts = ts[: row + 1]
        signals = {s: v[: row + 1] for s, v in signals.items()}
        failure = (f"the 6-DOF run stopped at t = {ts[-1]:.6g} s: {what}", float(ts[-1]), signal)
    elif status != 0:
        what = {
            2: "error control wants a step below the minimum step size",
            3: "the step budget or step log limit is used up",
            4: "interrupted (SIGINT)" if interrupted else "the wall-clock limit was reached",
        }.get(int(status), f"status {int(status)} in {source.entry_names[bad]}")
        failure = (f"the 6-DOF run stopped at t = {ts[-1]:.6g} s: {what}", float(ts[-1]), "engine")
    m, n = scenario.model.m, scenario.model.n
    signals.update(
        disturbance=np.zeros((ts.size, n)),
        w=np.zeros((ts.size, m)),
        optimal_control=np.zeros((ts.size, m)),
    )
    trim = trim_of(scenario)
    evaluations, accepted, rejected, retries, _ = (int(c) for c in counters)
    result = SimulationResult.from_signals(
        scenario,
        "compiled",
        ts,
        signals,
        failure=failure,
        extras={
            "plant": "fixed_wing_6dof",
            "aircraft_state": signals["aircraft_state"],
            "wind": signals["wind"],
            "trim_state": trim.x,
            "trim_inputs": trim.inputs,
            "trim_residual": trim.residual,
            "integrator_scheme": SCHEME,
            "event_retries": retries,
            "compile_time_s": loop.compile_time_s,
            "compiled_from_cache": loop.from_cache,
        },
        steps=accepted,
        derivative_evaluations=evaluations,
        wall_time_s=wall,
        engine="compiled",
        rejected_steps=rejected,
        python_callbacks=0,
        moments=moments if failure is None else None,
    )
    if result.failed:
        raise SimulationError.of(result)
    return result
