"""Running a scenario on the compiled engine: :func:`simulate_compiled`.

The closed loop's right-hand side, signals and gust guard are generated from the symbolic
form of the Diagram that :func:`~drake_osprey.loop.build.add_closed_loop` builds
(:mod:`drake_osprey.engine.source`; with imperfections or a discrete-time controller
:mod:`drake_osprey.engine.imperfect_source`, with its discrete update at every sample time
and the held noise of :func:`~drake_osprey.engine.events.noise_table`); the integrator is
the adaptive Dormand-Prince 5(4) of ``dopri5_template.py``. The result is the same
:class:`~drake_osprey.result.SimulationResult` as the Drake path: samples at the
accepted steps, every signal evaluated afterwards from the same
expressions, the same divergence and failure messages (raised as
:class:`~drake_osprey.result.SimulationError` with the partial result).
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass

import numpy as np

from drake_osprey.engine.events import event_times, noise_table, stop_times
from drake_osprey.engine.imperfect_source import run_inputs
from drake_osprey.engine.structure import EngineUnsupported, compiled_loop
from drake_osprey.engine.trust import numba_cache_reason
from drake_osprey.loop.imperfect import needs_wiring
from drake_osprey.loop.limits import INTERRUPTED, STEP_LOG, WALL_CLOCK
from drake_osprey.result import SimulationError, SimulationResult
from drake_osprey.scenario import Scenario

__all__ = [
    "EngineParameters",
    "EngineUnsupported",
    "note",
    "numba_available",
    "simulate_compiled",
    "unsupported_reason",
]

#: the integrator's name in summaries and messages
SCHEME = "dormand_prince5(4)"


@dataclass(frozen=True)
class EngineParameters:
    """Choices of the compiled integrator (Hairer-Norsett-Wanner's DOPRI5 defaults).

    ``safety``, ``factor_min``, ``factor_max``: step-size factor bounds; ``beta``: the PI
    controller's error-memory exponent (0 = plain I control); ``max_steps``: step budget
    of a run (every run ends; the step floor is the scenario's ``minimum_step``, as on
    Drake); ``event_tolerance``: the gust end is isolated to ``event_tolerance * accuracy`` s;
    ``sample_spacing`` (s): the longest time between two logged samples, filled in from the
    integrator's dense output inside longer steps (0, the default: step ends only, as on
    Drake). The RMS, MSE and J do not depend on it: they come from the integrals the
    integrator takes of e and u on every step's interpolant (``SimulationResult.moments``).
    Trapezoids over the step ends would be biased over the long steps Dormand-Prince
    takes on a smooth loop. ``delay_nodes``: points of a transport delay's history per
    step (its start and ``delay_nodes - 1`` points of the step's dense output inside it):
    the delayed signal is the cubic through the nearest four, so its error falls with the
    spacing of the points, not only with the steps (benchmarks.engine_transport_delay).
    """

    safety: float = 0.9
    factor_min: float = 0.2
    factor_max: float = 10.0
    beta: float = 0.04
    max_steps: int = 10_000_000
    event_tolerance: float = 0.01
    sample_spacing: float = 0.0
    delay_nodes: int = 8

    def __post_init__(self):
        checks = {
            "safety": 0 < self.safety <= 1,
            "factor_min": 0 < self.factor_min < 1,
            "factor_max": self.factor_max > 1,
            "beta": 0 <= self.beta < 0.2,
            "max_steps": isinstance(self.max_steps, int) and self.max_steps > 0,
            "event_tolerance": 0 < self.event_tolerance <= 1,
            "sample_spacing": self.sample_spacing >= 0,
            "delay_nodes": isinstance(self.delay_nodes, int) and 1 <= self.delay_nodes <= 64,
        }
        for name, ok in checks.items():
            value = getattr(self, name)
            if not ok or (isinstance(value, float) and not math.isfinite(value)):
                raise ValueError(f"engine.{name}: out of range, got {value!r}")


def numba_available() -> bool:
    """True when numba imports (the engine needs it: the ``engine`` extra)."""
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


_NOTED: set = set()


def note(reason: str) -> str:
    """Writes ``note: engine compiled: <reason>; running on Drake`` once per process."""
    line = f"note: engine compiled: {reason}; running on Drake"
    if line not in _NOTED:
        _NOTED.add(line)
        print(line, file=sys.stderr)
    return line


def unsupported_reason(scenario):
    """Why the compiled engine cannot run ``scenario``, or None."""
    if not numba_available():
        from drake_osprey.install_hints import install_hint

        hint = install_hint("engine", ["numba"])
        return f"numba is not installed ({hint}: the engine extra, for the compiled engine)"
    untrusted = numba_cache_reason()
    if untrusted is not None:
        return untrusted
    if not scenario.simulator.use_error_control:
        return "simulator.use_error_control: false (fixed steps) is Drake-only"
    imp = scenario.imperfections
    delays = imp.input_delay or imp.measurement_delay
    continuous = scenario.controller.sample_rate is None
    if scenario.plant.is_6dof and delays and continuous and imp.delay_model == "transport":
        return (
            "a transport delay (imperfections.delay_model: transport) in the 6-DOF loop is "
            "Drake-only; delay_model: pade runs on the engine"
        )
    if scenario.controller.self_tuning is not None and needs_wiring(scenario):
        return "the self-tuning controller with imperfections is not checked on the engine"
    return None


def _fastest_entry(loop, t, z, p) -> str:
    xdot = np.empty_like(z)
    loop.rhs(t, z, p, xdot)
    rate = np.abs(xdot) / np.maximum(1.0, np.abs(z))
    rate = np.where(np.isfinite(rate), rate, np.inf)
    return loop.source.entry_names[int(np.argmax(rate))]


#: the entry names of a sampled measurement delay's buffer in the generated state
MEASUREMENT_BUFFER = "measurement_delay.discrete["


def _fill_measurement_buffer(z0, source, scenario) -> None:
    """A sampled measurement delay's buffer starts filled with this run's y(0) = C x(0) (the
    signal before t = 0), so x(0) is a run-time input of its code, not part of it."""
    entries = [
        i for i, name in enumerate(source.entry_names) if name.startswith(MEASUREMENT_BUFFER)
    ]
    if entries:
        y0 = scenario.model.C_matrix @ scenario.initial_state_vector
        z0[entries] = np.tile(y0, len(entries) // len(y0))


def integrate(module, source, scenario, parameters, z0, p, events, bound, gust_guard, delays=None):
    """One run of ``module``'s generated integrator from z0 with inputs p, under the
    scenario's integrator settings, step floor, step-log cap and wall-clock limit, a Ctrl-C
    stopping it at its next clock read. ``events``: (stop times, their kinds, the noise
    table); ``bound``: the divergence bound (inf: none); ``gust_guard``: whether the loop
    has the gust-end guard; ``delays``: the loop's transport delays
    (:class:`~drake_osprey.engine.imperfect_source.TransportDelays`, None: none). Returns
    (the integrator's outputs, wall time (s), whether a SIGINT stopped it)."""
    # imported here: the interrupt's flag lives in numba-compiled code, and this module
    # must import without numba (unsupported_reason says how to install it)
    from drake_osprey.engine.interrupt import sigint_stops_engine

    config = scenario.simulator
    stops, kinds, table = events
    start = time.perf_counter()
    with sigint_stops_engine() as stop:
        out = module.integrate_events(
            z0,
            p,
            stops,
            kinds,
            table,
            int(source.integrated),
            float(config.max_step_size),
            float(scenario.minimum_step),
            float(config.accuracy),
            float(config.accuracy),
            bound,
            gust_guard,
            parameters.event_tolerance * float(config.accuracy),
            int(min(parameters.max_steps, scenario.max_logged_steps)),
            parameters.safety,
            parameters.factor_min,
            parameters.factor_max,
            parameters.beta,
            float(parameters.sample_spacing),
            start + float(scenario.wall_clock_limit),
            delays=None if delays is None else np.array(delays.delays, dtype=float),
            before=None if delays is None else np.array(delays.before, dtype=float),
            delay_nodes=parameters.delay_nodes,
        )
    return out, time.perf_counter() - start, stop.requested


def simulate_compiled(
    scenario: Scenario, parameters: EngineParameters | None = None, *, loop=None
):
    """Runs ``scenario`` on the compiled engine (see module docstring); ``loop``: its
    :func:`~drake_osprey.engine.structure.compiled_loop` when the caller has it."""
    parameters = EngineParameters() if parameters is None else parameters
    loop = compiled_loop(scenario) if loop is None else loop
    source = loop.source
    module = loop.module
    z0 = source.z0.copy()
    n = scenario.model.n
    z0[source.state_slices["plant"]] = scenario.initial_state_vector
    z0[source.state_slices["reference_model"]] = scenario.reference_model.initial_state_vector(n)
    _fill_measurement_buffer(z0, source, scenario)
    if source.imperfect:
        # p of the imperfect loop: the run's numeric parameters (the imperfections'
        # magnitudes); e(0) is state there, set at initialization
        p, sample_period, delays = run_inputs(scenario, source)
        if delays.widths:  # the delayed signals before t = 0
            z0[len(z0) - len(delays.before) :] = delays.before
        table = np.zeros((1, 1))
        if source.noise_period is not None:
            std = np.array(scenario.imperfections.noise_std, dtype=float)
            table = np.ascontiguousarray(noise_table(scenario) * std)  # the gain, at run time
            z0[source.noise_slice] = table[0]
        before = z0
        z0 = np.empty_like(before)
        module.initialize(0.0, before, p, z0)
        noise_period = source.noise_period
        stops, kinds = event_times(scenario, sample_period, noise_period, delays.delays)
    else:
        # p of the continuous loop is e(0) = y(0) - y_m(0), from the signal expressions (y
        # and y_m do not read e(0))
        first = np.empty(module.N_SIGNALS)
        module.signals(0.0, z0, np.zeros(source.m), first)
        p = first[source.signal_slices["output"]] - first[source.signal_slices["reference_output"]]
        stops = stop_times(scenario)
        kinds = np.zeros(stops.size, dtype=np.int64)
        table = np.zeros((1, 1))
        delays = None
    h_min = scenario.minimum_step
    bound = float(scenario.divergence_bound)
    limit = float(scenario.wall_clock_limit)
    (ts, zs, counters, status, bad, moments), wall, interrupted = integrate(
        module,
        source,
        scenario,
        parameters,
        z0,
        p,
        (stops, kinds, table),
        bound,
        bool(source.has_gust_guard),
        delays,
    )
    stacked = module.signals_at(ts, zs, p)
    # views of the one stacked array (a copy per signal is a large part of a study run)
    data = {s: stacked[:, cut] for s, cut in source.signal_slices.items()}
    evaluations, accepted, rejected, retries, guard_calls = (int(c) for c in counters)
    message = signal = None
    t_end = float(ts[-1])
    if status == 1:
        signal = source.entry_names[bad]
        value = zs[-1, bad]
        shown = (
            f"{value}"
            if not math.isfinite(value)
            else (f"{value:.6g} (|.| > divergence_bound {bound:g})")
        )
        message = f"simulation diverged at t = {t_end:.6g} s: {signal} = {shown}"
    elif status == 2:
        signal = _fastest_entry(loop, t_end, zs[-1], p)
        message = (
            f"integrator failed at t = {t_end:.6g} s in {signal}: error control wants a step "
            f"below the minimum step size {h_min:g} s (minimum_step_size): the run is going "
            f"unstable or is too stiff for {SCHEME}"
        )
    elif status == 3 and scenario.max_logged_steps <= parameters.max_steps:
        signal = STEP_LOG
        message = (
            f"step log limit of {scenario.max_logged_steps} steps (max_logged_steps) "
            f"reached at t = {t_end:.6g} s"
        )
    elif status == 3:
        signal = "engine.max_steps"
        message = (
            f"integrator failed at t = {t_end:.6g} s in {signal}: the step budget of "
            f"{parameters.max_steps} steps is used up"
        )
    elif status == 4 and interrupted:
        signal = INTERRUPTED
        message = f"interrupted (SIGINT) at t = {t_end:.6g} s"
    elif status == 4:
        signal = WALL_CLOCK
        message = (
            f"wall-clock limit of {limit:g} s (wall_clock_limit, --timeout) reached "
            f"at t = {t_end:.6g} s"
        )
    failure = None if message is None else (message, t_end, signal)
    extras = dict(
        integrator_scheme=SCHEME,
        event_retries=retries,
        guard_evaluations=guard_calls,
        compile_time_s=loop.compile_time_s,
        compiled_from_cache=loop.from_cache,
    )
    result = SimulationResult.from_signals(
        scenario,
        "compiled",
        ts,
        data,
        failure=failure,
        extras=extras,
        steps=accepted,
        derivative_evaluations=evaluations,
        wall_time_s=wall,
        engine="compiled",
        rejected_steps=rejected,
        python_callbacks=0,
        moments=moments,
    )
    if result.failed:
        raise SimulationError.of(result)
    return result
