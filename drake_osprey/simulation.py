"""Simulating the closed loop with Drake's Simulator and collecting named signals.

:func:`simulate` validates the scenario, builds the diagram (:mod:`drake_osprey.closed_loop`),
applies the scenario's ``SimulatorConfig`` (error-controlled by default), sets the context
accuracy (needed for witness isolation), logs every signal at the integrator's own steps
(a periodic logger would force extra steps) and returns a :class:`SimulationResult`.
A monitor stops a run whose state turns NaN/inf or exceeds ``divergence_bound``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import LogVectorOutput

from drake_osprey.closed_loop import add_closed_loop
from drake_osprey.fused import fuse_closed_loop
from drake_osprey.metrics import (
    max_steady_state_error,
    mean_squared_error,
    performance_index,
    rms_error,
)
from drake_osprey.scenario import Scenario, paper_scenario

BACKENDS = ("fused", "cpp", "python")

__all__ = ["BACKENDS", "SIGNALS", "SimulationError", "SimulationResult", "simulate"]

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

    def rms_error(self) -> dict[str, float]:
        """Per output: RMS of e over the run (time integral, see metrics)."""
        return dict(zip(self.output_names, map(float, rms_error(self.t, self.e))))

    def max_steady_state_error(self, window: float | None = None) -> dict[str, float]:
        """Per output: max |e| over the last ``window`` s (default: the scenario's)."""
        window = self.scenario.metrics.steady_state_window if window is None else window
        values = max_steady_state_error(self.t, self.e, window)
        return dict(zip(self.output_names, map(float, values)))

    def mean_squared_error(self) -> float:
        return mean_squared_error(self.t, self.e)

    def performance_index(self, J_input: str | None = None) -> float:
        """Eq. (11)-(12) over the run with u_bar = -R^-1 e (eq. 19) or the applied u."""
        J_input = self.scenario.metrics.J_input if J_input is None else J_input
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
            "final_time": float(self.t[-1]),
            "wall_time_s": self.wall_time_s,
            "integrator": {
                "scheme": sim.integration_scheme,
                "accuracy": sim.accuracy,
                "max_step_size": sim.max_step_size,
                "use_error_control": sim.use_error_control,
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


def _entry_names(scenario: Scenario) -> dict:
    """Block -> function naming entry i of its continuous state (for failure messages)."""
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


def _find_bad_signal(blocks, root_context, bound: float, names=None):
    """Names the first non-finite or too-large state entry, or returns None.

    ``blocks``: list of (block name, function root_context -> that block's state vector).
    """
    for block, state_of in blocks:
        for i, value in enumerate(state_of(root_context)):
            if math.isfinite(value) and abs(value) <= bound:
                continue
            label, entry = names[block] if names else (block, str)
            text = (
                f"{value}"
                if not math.isfinite(value)
                else (f"{value:.6g} (|.| > divergence_bound {bound:g})")
            )
            return f"{label} {entry(i)!r}", text
    return None


def _block_states(scenario, loop=None, fused=None):
    """(block, root_context -> state vector) for the monitor's failure message."""
    if fused is not None:

        def cut(block):
            sl = fused.state_slices[block]
            return lambda root: (
                fused.system.GetMyContextFromRoot(root)
                .get_continuous_state_vector()
                .CopyToVector()[sl]
            )

        return [
            (block, cut(block)) for block in ("plant", "reference_model", "controller", "gust")
        ]

    def own(system):
        return lambda root: (
            system.GetMyContextFromRoot(root).get_continuous_state_vector().CopyToVector()
        )

    return [
        (block, own(getattr(loop, block)))
        for block in ("plant", "reference_model", "controller", "gust")
    ]


def simulate(
    scenario: Scenario | None = None, *, backend: str = "fused", final_time: float | None = None
) -> SimulationResult:
    """Runs ``scenario`` (default: the paper's) and returns the logged signals.

    ``backend``: "fused" (default: the whole loop's symbolic form as one C++ system,
    :mod:`drake_osprey.fused`), "cpp" (each block in C++, :mod:`drake_osprey.compiled`) or
    "python" (the Python LeafSystems). All three integrate the same equations.

    Raises ValueError for a bad scenario before anything is built, and
    :class:`SimulationError` (with the partial result) for a run that diverges or whose
    integrator fails.
    """
    scenario = paper_scenario() if scenario is None else scenario
    if final_time is not None:
        scenario = scenario.replace(final_time=final_time)
    scenario.validate()

    if backend not in BACKENDS:
        raise ValueError(f"backend: must be one of {', '.join(BACKENDS)}, got {backend!r}")
    builder = DiagramBuilder()
    if backend == "fused":
        loop = fuse_closed_loop(scenario, builder)
        signals_logger = LogVectorOutput(loop.diagram.GetOutputPort("signals"), builder)
        blocks = _block_states(scenario, fused=loop)
    else:
        loop = add_closed_loop(builder, scenario, backend=backend)
        loggers = {key: LogVectorOutput(loop.port(port), builder) for key, port in SIGNALS.items()}
        blocks = _block_states(scenario, loop=loop)
    diagram = builder.Build()
    diagram.set_name("osprey_closed_loop")

    simulator = Simulator(diagram)
    config = scenario.simulator
    ApplySimulatorConfig(config, simulator)
    context = simulator.get_mutable_context()
    context.SetAccuracy(config.accuracy)  # witness isolation needs the context accuracy
    loop.set_initial_conditions(context)
    bound = scenario.divergence_bound
    failure: dict = {}

    names = _entry_names(scenario)
    state = context.get_continuous_state_vector()

    def monitor(root_context):
        # One numpy reduction per step: NaN fails the comparison, so it is caught too.
        if np.max(np.abs(state.CopyToVector())) <= bound:
            return EventStatus.Succeeded()
        signal, value = _find_bad_signal(blocks, root_context, bound, names) or ("state", "?")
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
            message = f"integrator failed at t = {now:.6g} s: {err}"
            failure_signal, failure_time = "integrator", now
    wall = time.perf_counter() - start
    integrator = simulator.get_integrator()
    if backend == "fused":
        log = signals_logger.FindLog(context)
        t = log.sample_times().copy()
        by_port = loop.split(log.data().T.copy())
        data = {key: by_port[port] for key, port in SIGNALS.items()}
    else:
        logs = {key: logger.FindLog(context) for key, logger in loggers.items()}
        t = logs["x"].sample_times().copy()
        data = {key: log.data().T.copy() for key, log in logs.items()}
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
        raise SimulationError(message, failure_time, failure_signal, result)
    return result
