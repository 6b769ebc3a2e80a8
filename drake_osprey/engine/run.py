"""Running a scenario on the compiled engine: :func:`simulate_compiled`.

The closed loop's right-hand side, signals and gust guard come from
:mod:`drake_osprey.engine.build` (generated from the Python blocks' ``ToSymbolic()``
form; with imperfections or a discrete-time controller, from the Drake path's imperfect
Diagram, with its discrete update at every sample time and the held noise of
:func:`noise_table`); the integrator is the adaptive Dormand-Prince 5(4) of
``dopri5_template.py``. The result is the same
:class:`~drake_osprey.result.SimulationResult` as the Drake path: samples at the
accepted steps, every signal evaluated afterwards from the same
expressions, the same divergence and failure messages (raised as
:class:`~drake_osprey.result.SimulationError` with the partial result).
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from dataclasses import dataclass

import numpy as np

from drake_osprey.scenario import Scenario
from drake_osprey.scenario.imperfections import delay_samples

__all__ = [
    "EngineParameters",
    "EngineUnsupported",
    "compiled_loop",
    "event_times",
    "noise_table",
    "note",
    "numba_available",
    "simulate_compiled",
    "stop_times",
    "structure_key",
    "unsupported_reason",
]

#: controller kinds the engine is checked on (tests/test_engine*.py); others run on Drake
SUPPORTED_CONTROLLERS = ("robust_optimal", "robust", "analytic", "lqr")
#: the accuracy the rate-limit comparisons below were made at (tests). A rate-limited
#: actuator runs on the engine at any accuracy: the clipped rate made Drake's RMS converge
#: slowly (3 s run at 1e-5: Drake 1.51 1.9e-3 and the engine 3.2e-4 off the engine's RMS
#: at 1e-10, Drake 1.42 1.4% off), so a study's cross-check runs both engines at
#: ``engine.study.CHECK_ACCURACY`` (1e-7; there they agree to 2e-5 on 1.51, 1.6e-4 on 1.42)
RATE_LIMIT_ACCURACY = 1e-7
#: the integrator's name in summaries and messages
SCHEME = "dormand_prince5(4)"


class EngineUnsupported(ValueError):
    """The compiled engine cannot run this case (the caller falls back to Drake)."""


@dataclass(frozen=True)
class EngineParameters:
    """Choices of the compiled integrator (Hairer-Norsett-Wanner's DOPRI5 defaults).

    ``safety``, ``factor_min``, ``factor_max``: step-size factor bounds; ``beta``: the PI
    controller's error-memory exponent (0 = plain I control); ``max_steps``: step budget
    of a run (every run ends); ``step_floor``: relative step floor used when the scenario's
    ``minimum_step_size`` is 0 (h_min = step_floor * max(1, final_time));
    ``event_tolerance``: the gust end is isolated to ``event_tolerance * accuracy`` s;
    ``sample_spacing`` (s): the longest time between two logged samples, filled in from the
    integrator's dense output inside longer steps (0, the default: step ends only, as on
    Drake). The RMS, MSE and J do not depend on it: they come from the integrals the
    integrator takes of e and u on every step's interpolant (``SimulationResult.moments``).
    As trapezoids over the step ends they were 0.2% off over the long steps Dormand-Prince
    takes on a smooth loop (LQR: 374 steps over 6 s at accuracy 1e-8).
    """

    safety: float = 0.9
    factor_min: float = 0.2
    factor_max: float = 10.0
    beta: float = 0.04
    max_steps: int = 10_000_000
    step_floor: float = 1e-14
    event_tolerance: float = 0.01
    sample_spacing: float = 0.0

    def __post_init__(self):
        checks = {
            "safety": 0 < self.safety <= 1,
            "factor_min": 0 < self.factor_min < 1,
            "factor_max": self.factor_max > 1,
            "beta": 0 <= self.beta < 0.2,
            "max_steps": isinstance(self.max_steps, int) and self.max_steps > 0,
            "step_floor": 0 < self.step_floor < 1,
            "event_tolerance": 0 < self.event_tolerance <= 1,
            "sample_spacing": self.sample_spacing >= 0,
        }
        for name, ok in checks.items():
            value = getattr(self, name)
            if not ok or (isinstance(value, float) and not math.isfinite(value)):
                raise ValueError(f"engine.{name}: out of range, got {value!r}")


def numba_available() -> bool:
    """True when numba imports (the engine needs it; it is a dependency)."""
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
        return "numba is not installed (it is a dependency of drake-osprey: pip install numba)"
    if scenario.controller.kind not in SUPPORTED_CONTROLLERS:
        return f"controller.kind {scenario.controller.kind!r} is not supported by the engine yet"
    if not scenario.simulator.use_error_control:
        return "simulator.use_error_control: false (fixed steps) is Drake-only"
    if scenario.controller.self_tuning is not None and _wired(scenario):
        return "the self-tuning controller with imperfections is not checked on the engine"
    return None


def _wired(scenario) -> bool:
    from drake_osprey.loop.imperfect import needs_wiring

    return needs_wiring(scenario)


#: Scenario fields that are run-time inputs of the generated code, not part of it
RUN_TIME_FIELDS = (
    "initial_state",
    "final_time",
    "simulator",
    "divergence_bound",
    "seed",
    "metrics",
    "minimum_step_size",
)


def _placeholder(values) -> tuple:
    """Per channel: 1.0 where ``values`` has a finite entry, inf where not (which channels a
    block limits is structure; the magnitudes are run-time parameters)."""
    return tuple(1.0 if math.isfinite(v) else math.inf for v in values)


def structural_imperfections(scenario: Scenario):
    """``scenario.imperfections`` with every magnitude that is a run-time parameter of the
    generated code (:func:`run_parameters`) replaced by a placeholder: the noise level (the
    held samples are scaled at run time), the saturation, rate-limit, lag and continuous
    input-delay magnitudes, the parameter-uncertainty level and its seed, the gust factor.
    What stays: which imperfections are on, the noise rate, the measurement delay (its Pade
    x(0) is part of the code) and, with a discrete-time controller, the delays in whole
    samples."""
    imp = scenario.imperfections
    rate = scenario.controller.sample_rate
    changes = dict(noise_seed=0, parameter_seed=0)
    if any(imp.noise_std):
        changes["noise_std"] = tuple(1.0 for _ in imp.noise_std)
    if imp.saturation:
        changes["saturation"] = _placeholder(imp.saturation)
    if imp.rate_limit:
        changes["rate_limit"] = _placeholder(imp.rate_limit)
    if imp.rate_limit or imp.actuator_time_constant:
        changes["actuator_time_constant"] = 1.0 if imp.actuator_time_constant else 0.0
        changes["rate_limit_time_constant"] = 1.0
    if imp.input_delay:
        samples = delay_samples(imp.input_delay, rate) if rate is not None else 1
        changes["input_delay"] = float(samples)
    if imp.measurement_delay and rate is not None:
        changes["measurement_delay"] = float(delay_samples(imp.measurement_delay, rate))
    if imp.parameter_uncertainty:
        changes["parameter_uncertainty"] = 0.5
    if imp.gust_factor not in (0.0, 1.0):
        changes["gust_factor"] = 2.0
    return dataclasses.replace(imp, **changes)


def structure_key(scenario: Scenario):
    """What decides the generated code: every Scenario field but :data:`RUN_TIME_FIELDS`
    (x(0), final time, simulator settings, divergence bound, ...) and the run-time
    magnitudes of :func:`structural_imperfections` (the sample rate too: only whether the
    controller is discrete). x(0) is part of it when the measurement delay is a Pade
    approximation (its initial state is the steady state of y(0) = C x(0), written into the
    block's default state)."""
    imperfections = scenario.imperfections
    key = []
    for f in dataclasses.fields(scenario):
        if f.name in RUN_TIME_FIELDS:
            continue
        value = getattr(scenario, f.name)
        if f.name == "imperfections":
            value = structural_imperfections(scenario)
        elif f.name == "controller" and value.sample_rate is not None:
            value = dataclasses.replace(value, sample_rate=1.0)
        key.append((f.name, value))
    if imperfections.measurement_delay and scenario.controller.sample_rate is None:
        key.append(("initial_state", scenario.initial_state))
    return tuple(key)


_SOURCES: dict = {}
_SCENARIOS: list = []  # one scenario per loaded structure


def loaded_structures() -> list:
    """A scenario of every structure whose compiled code this process has loaded."""
    return list(_SCENARIOS)


def compiled_loop(scenario: Scenario):
    """The :class:`~drake_osprey.engine.build.CompiledLoop` of ``scenario``'s structure
    (generated once per process and structure, compiled once per machine)."""
    from drake_osprey.engine.build import load, loop_source
    from drake_osprey.symbolic.codegen import Untranslatable

    key = structure_key(scenario)
    try:
        hash(key)
    except TypeError:
        key = scenario.replace(initial_state=tuple(0.0 for _ in scenario.initial_state))
        key = key.to_yaml()
    if key not in _SOURCES:
        try:
            _SOURCES[key] = load(loop_source(scenario))
            _SCENARIOS.append(scenario)
        except Untranslatable as err:
            raise EngineUnsupported(f"not expressible: {err}") from None
    return _SOURCES[key]


def stop_times(scenario: Scenario) -> np.ndarray:
    """0, every reference switching time and the gust onset inside (0, T), and T (all s)."""
    T = scenario.final_time
    times = {0.0, float(T)}
    times.update(float(s) for s in scenario.reference_command.switching_times() if 0 < s < T)
    gust = scenario.gust
    if gust.enabled and 0 < gust.onset_time < T:
        times.add(float(gust.onset_time))
    return np.array(sorted(times))


def _periodic(period: float, final_time: float) -> np.ndarray:
    """Drake's periodic event times in [0, T): k * period (offset 0), as Drake computes
    them (``offset + k * period`` in double; float(k) is exact)."""
    count = int(math.ceil(final_time / period)) + 1
    times = np.arange(count, dtype=float) * period
    return times[times < final_time]


def event_times(scenario: Scenario, source) -> tuple[np.ndarray, np.ndarray]:
    """(stops, kinds): :func:`stop_times` plus every sample time of the discrete update
    (kind bit 1, every 1 / ``controller.sample_rate``) and of the held noise (bit 2, every
    1 / ``imperfections.noise_rate``) in [0, T) (``dopri5_template.py``); times in s. The
    periods are the scenario's, not the code's: the sample rate is a run-time input."""
    T = float(scenario.final_time)
    times = [stop_times(scenario)]
    bits = [np.zeros(times[0].size, dtype=np.int64)]
    sample = None if source.sample_period is None else 1.0 / scenario.controller.sample_rate
    noise = None if source.noise_period is None else 1.0 / scenario.imperfections.noise_rate
    for period, bit in ((sample, 1), (noise, 2)):
        if period is not None:
            times.append(_periodic(period, T))
            bits.append(np.full(times[-1].size, bit, dtype=np.int64))
    stops, where = np.unique(np.concatenate(times), return_inverse=True)
    kinds = np.zeros(stops.size, dtype=np.int64)
    np.bitwise_or.at(kinds, where, np.concatenate(bits))
    return stops, kinds


def noise_table(scenario: Scenario, final_time: float | None = None) -> np.ndarray:
    """The held sensor-noise samples of a run (rows of m, before ``noise_std``): row 0 the
    one drawn by ``SetRandomContext`` (seen at initialization), row j + 1 the one drawn at
    t = j / noise_rate. They come from Drake itself: the same ``RandomSource`` as
    :func:`~drake_osprey.loop.imperfect.add_imperfect_loop`, seeded the same way
    (``RandomGenerator(noise_seed)``), simulated alone (C++ only, a few ms). ``final_time``
    (s) defaults to the scenario's; the samples are dimensionless (unit variance)."""
    from pydrake.common import RandomDistribution, RandomGenerator
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import LogVectorOutput, RandomSource

    imperfections = scenario.imperfections
    T = float(scenario.final_time if final_time is None else final_time)
    m = scenario.model.m
    builder = DiagramBuilder()
    period = 1.0 / imperfections.noise_rate
    source = builder.AddSystem(RandomSource(RandomDistribution.kGaussian, m, period))
    logger = LogVectorOutput(source.get_output_port(), builder)  # at every event
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    generator = RandomGenerator(int(imperfections.noise_seed))
    source.SetRandomContext(source.GetMyMutableContextFromRoot(context), generator)
    simulator.Initialize()
    rows = len(_periodic(period, T)) + 1
    simulator.AdvanceTo(rows * period)
    data = logger.FindLog(context).data().T
    return np.array(data[:rows], dtype=float, order="C")  # a writable copy


def _fastest_entry(loop, t, z, p) -> str:
    xdot = np.empty_like(z)
    loop.rhs(t, z, p, xdot)
    rate = np.abs(xdot) / np.maximum(1.0, np.abs(z))
    rate = np.where(np.isfinite(rate), rate, np.inf)
    return loop.source.entry_names[int(np.argmax(rate))]


def simulate_compiled(
    scenario: Scenario, parameters: EngineParameters | None = None, *, loop=None
):
    """Runs ``scenario`` on the compiled engine (see module docstring)."""
    from drake_osprey.engine.build import run_parameters
    from drake_osprey.result import RESULT_SIGNALS, SimulationError, SimulationResult

    parameters = EngineParameters() if parameters is None else parameters
    loop = compiled_loop(scenario) if loop is None else loop
    source = loop.source
    module = loop.module
    config = scenario.simulator
    z0 = source.z0.copy()
    n = scenario.model.n
    z0[source.state_slices["plant"]] = scenario.initial_state_vector
    z0[source.state_slices["reference_model"]] = scenario.reference_model.initial_state_vector(n)
    if source.imperfect:
        # p of the imperfect loop: the run's numeric parameters (the imperfections'
        # magnitudes, build.run_parameters); e(0) is state there, set at initialization
        p = run_parameters(scenario, source.parameter_groups)
        table = np.zeros((1, 1))
        if source.noise_period is not None:
            std = np.array(scenario.imperfections.noise_std, dtype=float)
            table = np.ascontiguousarray(noise_table(scenario) * std)  # the gain, at run time
            z0[source.noise_slice] = table[0]
        before = z0
        z0 = np.empty_like(before)
        module.initialize(0.0, before, p, z0)
        stops, kinds = event_times(scenario, source)
    else:
        # p of the continuous loop is e(0) = y(0) - y_m(0), from the signal expressions (y
        # and y_m do not read e(0))
        first = np.empty(module.N_SIGNALS)
        module.signals(0.0, z0, np.zeros(source.m), first)
        p = first[source.signal_slices["output"]] - first[source.signal_slices["reference_output"]]
        stops = stop_times(scenario)
        kinds = np.zeros(stops.size, dtype=np.int64)
        table = np.zeros((1, 1))
    final_time = float(scenario.final_time)
    h_min = scenario.minimum_step_size or parameters.step_floor * max(1.0, final_time)
    bound = float(scenario.divergence_bound)
    start = time.perf_counter()
    ts, zs, counters, status, bad, moments = module.integrate_events(
        z0,
        p,
        stops,
        kinds,
        table,
        int(source.integrated),
        float(config.max_step_size),
        float(h_min),
        float(config.accuracy),
        float(config.accuracy),
        bound,
        bool(source.has_gust_guard),
        parameters.event_tolerance * float(config.accuracy),
        int(parameters.max_steps),
        parameters.safety,
        parameters.factor_min,
        parameters.factor_max,
        parameters.beta,
        float(parameters.sample_spacing),
    )
    wall = time.perf_counter() - start
    stacked = module.signals_at(ts, zs, p)
    # views of the one stacked array (a copy per signal cost about 4 ms of a 20 ms study run)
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
    elif status == 3:
        signal = "engine.max_steps"
        message = (
            f"integrator failed at t = {t_end:.6g} s in {signal}: the step budget of "
            f"{parameters.max_steps} steps is used up"
        )
    result = SimulationResult(
        scenario=scenario,
        backend="compiled",
        t=ts,
        steps=accepted,
        derivative_evaluations=evaluations,
        wall_time_s=wall,
        failure=message,
        engine="compiled",
        rejected_steps=rejected,
        python_callbacks=0,
        moments=moments,
        **{key: data[s] for key, s in RESULT_SIGNALS.items()},
    )
    result.extras.update(
        integrator_scheme=SCHEME,
        event_retries=retries,
        guard_evaluations=guard_calls,
        compile_time_s=loop.compile_time_s,
        compiled_from_cache=loop.from_cache,
    )
    if message is not None:
        result.extras.update(failure_time=t_end, failure_signal=signal)
        raise SimulationError(message, t_end, signal, result)
    return result
