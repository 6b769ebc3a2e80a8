"""Simulating the closed loop with Drake's Simulator and collecting named signals.

:func:`simulate` validates the scenario, builds the diagram (:mod:`drake_osprey.loop.closed_loop`),
applies the scenario's ``SimulatorConfig`` (error-controlled by default), sets the context
accuracy (needed for witness isolation), logs every signal at the integrator's own steps
(a periodic logger would force extra steps) and returns a :class:`SimulationResult`.
A monitor stops a run whose state turns NaN/inf or exceeds ``divergence_bound``.
"""

from __future__ import annotations

import math
import re
import time
from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import LogVectorOutput

from drake_osprey.loop.closed_loop import add_closed_loop
from drake_osprey.loop.fused import fuse_closed_loop
from drake_osprey.metrics import (
    max_steady_state_error,
    mean_squared_error,
    performance_index,
    rms_error,
)
from drake_osprey.scenario import Scenario, paper_scenario, validation_bypassed

__all__ = ["BACKENDS", "SIGNALS", "SimulationError", "SimulationResult", "simulate"]

#: "fused": the whole closed loop's symbolic form as one C++ system (drake_osprey.loop.fused);
#: "cpp": each block in C++ (drake_osprey.loop.compiled); "python": the Python LeafSystems.
BACKENDS = ("fused", "cpp", "python")

#: result attribute -> exported closed-loop port
SIGNALS = {
    "x": "state",
    "y": "output",
    "y_m": "reference_output",
    "x_m": "reference_state",
    "u_m": "reference_command",
    "d": "disturbance",
    "e": "tracking_error",
    "u": "control",
    "w_hat": "w_hat",
    "w": "w",
    "u_star": "optimal_control",
}


@dataclass
class SimulationResult:
    """Named signals of one run, sampled at the integrator's steps.

    Arrays are time-major: ``t`` has shape (N,), every signal (N, size). ``x`` is the
    plant state, ``y``/``y_m`` the output and reference output, ``e = y - y_m``, ``u`` the
    applied control, ``w_hat`` the estimator of eq. (24), ``w`` and ``u_star`` the analytic
    eq. (8) and (9), ``x_m``/``u_m`` the reference state and command, ``d`` the gust.
    """

    scenario: Scenario
    backend: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    y_m: np.ndarray
    x_m: np.ndarray
    u_m: np.ndarray
    d: np.ndarray
    e: np.ndarray
    u: np.ndarray
    w_hat: np.ndarray
    w: np.ndarray
    u_star: np.ndarray
    steps: int
    derivative_evaluations: int
    wall_time_s: float
    failure: str | None = None
    extras: dict = field(default_factory=dict)

    @property
    def failed(self) -> bool:
        return self.failure is not None

    @property
    def output_names(self) -> tuple[str, ...]:
        model = self.scenario.model
        return tuple(model.output_label(i) for i in range(model.m))

    @property
    def input_names(self) -> tuple[str, ...]:
        model = self.scenario.model
        return tuple(model.input_label(i) for i in range(model.m))

    @property
    def has_duration(self) -> bool:
        """At least two samples spanning a positive time (a run stopped at t = 0 has not)."""
        return self.t.size >= 2 and float(self.t[-1] - self.t[0]) > 0

    def rms_error(self) -> dict[str, float | None]:
        """Per output: RMS of e over the run (time integral, see metrics); None for a run
        that stopped before any time passed."""
        if not self.has_duration:
            return dict.fromkeys(self.output_names)
        return dict(zip(self.output_names, map(float, rms_error(self.t, self.e))))

    def max_steady_state_error(self, window: float | None = None) -> dict[str, float | None]:
        """Per output: max |e| over the last ``window`` s (default: the scenario's)."""
        window = self.scenario.metrics.steady_state_window if window is None else window
        if self.t.size == 0:
            return dict.fromkeys(self.output_names)
        values = max_steady_state_error(self.t, self.e, window)
        return dict(zip(self.output_names, map(float, values)))

    def mean_squared_error(self) -> float | None:
        if not self.has_duration:
            return None
        return mean_squared_error(self.t, self.e)

    def performance_index(self, J_input: str | None = None) -> float | None:
        """Eq. (11)-(12) over the run with u_bar = -R^-1 e (eq. 19) or the applied u."""
        J_input = self.scenario.metrics.J_input if J_input is None else J_input
        if self.t.size == 0:
            return None
        weights = self.scenario.weights
        R = weights.R_matrix
        if J_input == "u_bar":
            v = -self.e @ np.linalg.inv(R).T
        elif J_input == "u":
            v = self.u
        else:
            raise ValueError(f"J_input: must be 'u_bar' or 'u', got {J_input!r}")
        return performance_index(self.t, self.e, v, weights.Q_matrix, R)

    def summary(self) -> dict:
        """The numbers of ``summary.json`` (see README)."""
        sim = self.scenario.simulator
        return {
            "failed": self.failed,
            "failure": self.failure,
            "failure_time": self.extras.get("failure_time"),
            "failure_signal": self.extras.get("failure_signal"),
            "backend": self.backend,
            "controller": self.scenario.controller.kind,
            "sign": self.scenario.controller.sign,
            "rms_error": self.rms_error(),
            "max_steady_state_error": self.max_steady_state_error(),
            "steady_state_window": self.scenario.metrics.steady_state_window,
            "mean_squared_error": self.mean_squared_error(),
            "J": self.performance_index(),
            "J_input": self.scenario.metrics.J_input,
            "J_with_u": self.performance_index("u"),
            "final_time": float(self.t[-1]) if self.t.size else 0.0,
            "wall_time_s": self.wall_time_s,
            "integrator": {
                "scheme": sim.integration_scheme,
                "accuracy": sim.accuracy,
                "max_step_size": sim.max_step_size,
                "use_error_control": sim.use_error_control,
                "minimum_step_size": self.scenario.minimum_step_size,
            },
            "steps": self.steps,
            "derivative_evaluations": self.derivative_evaluations,
        }


class SimulationError(RuntimeError):
    """A run that diverged or whose integrator failed; ``result`` holds what was logged."""

    def __init__(self, message: str, time: float, signal: str, result=None):
        super().__init__(message)
        self.time = time
        self.signal = signal
        self.result = result


def _block_entry_names(scenario: Scenario) -> dict:
    """Block name -> (label, function naming entry i of the block's continuous state)."""
    model = scenario.model
    m = model.m
    controller = (
        [f"int_e[{i}]" for i in range(m)]
        + [f"int_sgn_e[{i}]" for i in range(m)]
        + [f"e0[{i}]" for i in range(m)]
    )
    return {
        "plant": ("plant state", model.state_label),
        "reference_model": ("reference model state", lambda i: f"x_m[{i}]"),
        "controller": ("controller state", lambda i: controller[i]),
        "gust": ("gust distance", lambda i: "d_g"),
    }


def _state_entry_names(diagram, scenario: Scenario, loop) -> list[str]:
    """A name for every entry of the root context's continuous state vector.

    Fused backend: the fused system's state slices. Otherwise the root vector concatenates
    the subsystems' states in the order they were added.
    """
    blocks = _block_entry_names(scenario)
    if hasattr(loop, "state_slices"):  # FusedClosedLoop
        names = [""] * diagram.num_continuous_states()
        for block, cut in loop.state_slices.items():
            label, entry = blocks[block]
            for k, index in enumerate(range(cut.start, cut.stop)):
                names[index] = f"{label} {entry(k)!r}"
        return [name or f"state [{i}]" for i, name in enumerate(names)]
    by_id = {id(getattr(loop, block)): value for block, value in blocks.items()}
    names: list[str] = []
    for system in diagram.GetSystems():
        size = system.num_continuous_states()
        label, entry = by_id.get(id(system), (system.get_name(), lambda i: f"[{i}]"))
        names += [f"{label} {entry(i)!r}" for i in range(size)]
    return names


def _integrator_culprit(diagram, names, root_context) -> str:
    """The state entry changing fastest relative to its size (|xdot_i| / max(1, |x_i|)) at
    the failing time: the one that drives the step size down. Drake's Python bindings do
    not expose the integrator's error estimate."""
    try:
        x = root_context.get_continuous_state_vector().CopyToVector()
        xdot = diagram.EvalTimeDerivatives(root_context).CopyToVector()
    except RuntimeError:
        return "integrator"
    rate = np.abs(xdot) / np.maximum(1.0, np.abs(x))
    if rate.size != len(names) or rate.size == 0:
        return "integrator"
    rate = np.where(np.isfinite(rate), rate, np.inf)
    return names[int(np.argmax(rate))]


def _find_bad_signal(names, x, bound: float):
    """Names the first non-finite or too-large entry of the state vector ``x``, or None."""
    for name, value in zip(names, x):
        if not math.isfinite(value):
            return name, f"{value}"
        if abs(value) > bound:
            return name, f"{value:.6g} (|.| > divergence_bound {bound:g})"
    return None


def simulate(
    scenario: Scenario | None = None,
    *,
    backend: str = "fused",
    final_time: float | None = None,
    validate: bool = True,
) -> SimulationResult:
    """Runs ``scenario`` (default: the paper's) and returns the logged signals.

    ``backend``: "fused" (default), "cpp" or "python" (:data:`BACKENDS`); all three
    integrate the same equations.

    Raises ValueError for a bad scenario before anything is built, and
    :class:`SimulationError` (with the partial result) for a run that diverges or whose
    integrator fails. ``validate=False`` skips every scenario check, in this function and
    in the blocks (:func:`~drake_osprey.scenario.validation_bypassed`): only for tests that
    inject a failure the checks would stop (an unstable A_m, a negative gain, a maximum
    step below the minimum); a malformed scenario then fails in unspecified ways.
    """
    scenario = paper_scenario() if scenario is None else scenario
    if final_time is not None:
        scenario = scenario.replace(final_time=final_time)
    if backend not in BACKENDS:
        raise ValueError(f"backend: must be one of {', '.join(BACKENDS)}, got {backend!r}")
    if validate:
        scenario.validate()
        diagram, loop, collect = _build(scenario, backend)
    else:
        with validation_bypassed():
            diagram, loop, collect = _build(scenario, backend)
    names = _state_entry_names(diagram, scenario, loop)

    simulator = Simulator(diagram)
    config = scenario.simulator
    ApplySimulatorConfig(config, simulator)
    if scenario.minimum_step_size > 0:
        integrator = simulator.get_mutable_integrator()
        integrator.set_requested_minimum_step_size(scenario.minimum_step_size)
        integrator.set_throw_on_minimum_step_size_violation(True)
    context = simulator.get_mutable_context()
    context.SetAccuracy(config.accuracy)  # witness isolation needs the context accuracy
    loop.set_initial_conditions(context)
    bound = scenario.divergence_bound
    failure: dict = {}

    def monitor(root_context):
        x = root_context.get_continuous_state_vector().CopyToVector()
        # one numpy reduction per step; NaN fails the comparison, so it is caught too
        if np.max(np.abs(x), initial=0.0) <= bound:
            return EventStatus.Succeeded()
        signal, value = _find_bad_signal(names, x, bound) or ("state", "?")
        failure.update(time=root_context.get_time(), signal=signal, value=value)
        return EventStatus.Failed(diagram, f"{signal} = {value}")

    simulator.set_monitor(monitor)
    start = time.perf_counter()
    message = None
    try:
        simulator.Initialize()
        simulator.AdvanceTo(scenario.final_time)
    except RuntimeError as err:
        now = context.get_time()
        if failure:
            message = (
                f"simulation diverged at t = {failure['time']:.6g} s: "
                f"{failure['signal']} = {failure['value']}"
            )
            failure_signal = failure["signal"]
            failure_time = failure["time"]
        else:
            detail = " ".join(str(err).split())
            if "maximum step size is less than the minimum" in detail:
                failure_signal = "simulator.max_step_size"
            else:
                failure_signal = _integrator_culprit(diagram, names, context)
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
    t, data = collect(context)
    result = SimulationResult(
        scenario=scenario,
        backend=backend,
        t=t,
        steps=integrator.get_num_steps_taken(),
        derivative_evaluations=integrator.get_num_derivative_evaluations(),
        wall_time_s=wall,
        failure=message,
        **data,
    )
    if message is not None:
        result.extras.update(failure_time=failure_time, failure_signal=failure_signal)
        raise SimulationError(message, failure_time, failure_signal, result)
    return result


def _build(scenario: Scenario, backend: str):
    """The closed loop with loggers at the integrator's steps (a periodic logger would force
    extra steps). Returns (diagram, loop handles, collect), where ``collect(context)``
    gives (t, {signal: time-major array}) after the run."""
    builder = DiagramBuilder()
    if backend == "fused":
        loop = fuse_closed_loop(scenario, builder)
        # one logger on the stacked signals: one output evaluation per step
        logger = LogVectorOutput(loop.diagram.GetOutputPort("signals"), builder)

        def collect(context):
            log = logger.FindLog(context)
            by_port = loop.split(log.data().T.copy())
            return log.sample_times().copy(), {k: by_port[p] for k, p in SIGNALS.items()}

    else:
        loop = add_closed_loop(builder, scenario, backend=backend)
        loggers = {k: LogVectorOutput(loop.port(p), builder) for k, p in SIGNALS.items()}

        def collect(context):
            logs = {key: logger.FindLog(context) for key, logger in loggers.items()}
            t = logs["x"].sample_times().copy()
            return t, {key: log.data().T.copy() for key, log in logs.items()}

    diagram = builder.Build()
    diagram.set_name("osprey_closed_loop")
    return diagram, loop, collect
