"""The result of one run: named signals at the integrator's steps and the paper's metrics."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from drake_osprey.equations import u_bar
from drake_osprey.metrics import (
    max_steady_state_error,
    mean_squared_error,
    mean_squared_from_moments,
    performance_index,
    performance_index_from_moments,
    rms_error,
    rms_from_moments,
)
from drake_osprey.result_access import ResultAccessMixin
from drake_osprey.scenario import Scenario

__all__ = ["RESULT_SIGNALS", "SimulationError", "SimulationResult"]

#: result attribute -> closed-loop signal (drake_osprey.loop.ports.SIGNALS)
RESULT_SIGNALS = {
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
class SimulationResult(ResultAccessMixin):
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
    engine: str = "drake"  # "drake" or "compiled" (drake_osprey.engine)
    rejected_steps: int | None = None  # steps rejected by error control
    python_callbacks: int | None = None  # Python calls from the integration loop, if counted
    #: int s s^T dt over the run for s = [e; u] (2m x 2m; the units of e and u squared,
    #: times s), integrated with the run (the compiled engine on every step's interpolant,
    #: the Drake path as quadrature states; the lean paper loop's e u^T block is NaN: not
    #: integrated); the RMS, MSE and J come from it when it is there, else they are
    #: trapezoids over the samples
    moments: np.ndarray | None = None

    @classmethod
    def from_signals(
        cls,
        scenario: Scenario,
        backend: str,
        t: np.ndarray,
        signals: dict,
        *,
        failure: tuple | None = None,
        extras: dict | None = None,
        **counters,
    ) -> SimulationResult:
        """The result of a run of either engine: ``signals`` maps every closed-loop signal
        of :data:`RESULT_SIGNALS` (``SIGNALS`` names) to its samples at times ``t`` (s);
        ``failure``: (message, time in s, signal) of a run that stopped early, recorded in
        ``extras`` as ``failure_time`` and ``failure_signal``; ``counters``: steps,
        derivative_evaluations, wall_time_s, engine, rejected_steps, python_callbacks,
        moments. Raise :meth:`SimulationError.of` for a failed result."""
        result = cls(
            scenario=scenario,
            backend=backend,
            t=t,
            failure=None if failure is None else failure[0],
            **{key: signals[signal] for key, signal in RESULT_SIGNALS.items()},
            **counters,
        )
        result.extras.update(extras or {})
        if failure is not None:
            result.extras.update(failure_time=failure[1], failure_signal=failure[2])
        return result

    @property
    def failed(self) -> bool:
        """Whether the run stopped early (diverged or the integrator failed; see ``failure``)."""
        return self.failure is not None

    @property
    def output_names(self) -> tuple[str, ...]:
        """The m output labels of the model (``model.output_label``), the keys of the
        per-output metrics."""
        model = self.scenario.model
        return tuple(model.output_label(i) for i in range(model.m))

    @property
    def input_names(self) -> tuple[str, ...]:
        """The m control input labels of the model (``model.input_label``)."""
        model = self.scenario.model
        return tuple(model.input_label(i) for i in range(model.m))

    @property
    def has_duration(self) -> bool:
        """At least two samples spanning a positive time (a run stopped at t = 0 has not)."""
        return self.t.size >= 2 and float(self.t[-1] - self.t[0]) > 0

    def rms_error(self) -> dict[str, float | None]:
        """Per output: RMS of e over the run (time integral, see metrics), in output units;
        None for a run that stopped before any time passed."""
        if not self.has_duration:
            return dict.fromkeys(self.output_names)
        if self.moments is not None:
            values = rms_from_moments(self._moment("e", "e"), self.duration)
        else:
            values = rms_error(self.t, self.e)
        return dict(zip(self.output_names, map(float, values)))

    @property
    def duration(self) -> float:
        """t[-1] - t[0] (s), 0 for a run without samples."""
        return float(self.t[-1] - self.t[0]) if self.t.size else 0.0

    def _moment(self, a: str, b: str) -> np.ndarray:
        """The block int a b^T dt of ``moments`` (a, b in "e", "u")."""
        m = self.scenario.model.m
        rows = slice(0, m) if a == "e" else slice(m, 2 * m)
        cols = slice(0, m) if b == "e" else slice(m, 2 * m)
        return self.moments[rows, cols]

    def max_steady_state_error(self, window: float | None = None) -> dict[str, float | None]:
        """Per output: max |e| over the last ``window`` s (default: the scenario's)."""
        window = self.scenario.steady_state_window if window is None else window
        if self.t.size == 0:
            return dict.fromkeys(self.output_names)
        values = max_steady_state_error(self.t, self.e, window)
        return dict(zip(self.output_names, map(float, values)))

    def mean_squared_error(self) -> float | None:
        """The mean over time and outputs of e_i^2 (Table 4), in output units squared; None
        for a run that stopped before any time passed."""
        if not self.has_duration:
            return None
        if self.moments is not None:
            return mean_squared_from_moments(self._moment("e", "e"), self.duration)
        return mean_squared_error(self.t, self.e)

    def performance_index(self, J_input: str | None = None) -> float | None:
        """Eq. (11)-(12) over the run with u_bar = -R^-1 e (eq. 19) or the applied u."""
        J_input = self.scenario.metrics.J_input if J_input is None else J_input
        if self.t.size == 0:
            return None
        weights = self.scenario.weights
        R = weights.R_matrix
        if J_input not in ("u_bar", "u"):
            raise ValueError(f"J_input: must be 'u_bar' or 'u', got {J_input!r}")
        if self.moments is not None:
            M_ee = self._moment("e", "e")
            if J_input == "u_bar":
                R_inv = np.linalg.inv(R)
                M_vv = R_inv @ M_ee @ R_inv.T
            else:
                M_vv = self._moment("u", "u")
            return performance_index_from_moments(M_ee, M_vv, weights.Q_matrix, R)
        v = u_bar(np.linalg.inv(R), self.e) if J_input == "u_bar" else self.u
        return performance_index(self.t, self.e, v, weights.Q_matrix, R)

    def quadratic_integral(self, signal: str, W) -> float | None:
        """int s^T W s dt over the run (s in the signal's units, t in s) for s = e
        (``signal="e"``) or the applied u (``"u"``): from ``moments`` when the integrator
        took them, else the trapezoid over the samples; None without samples."""
        if signal not in ("e", "u"):
            raise ValueError(f"signal: must be 'e' or 'u', got {signal!r}")
        if self.t.size == 0:
            return None
        W = np.asarray(W, dtype=float)
        if self.moments is not None:
            return float(np.sum(W * self._moment(signal, signal).T))
        values = getattr(self, signal)
        return float(np.trapezoid(((values @ W) * values).sum(axis=1), self.t))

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
            "steady_state_window": self.scenario.steady_state_window,
            "mean_squared_error": self.mean_squared_error(),
            "J": self.performance_index(),
            "J_input": self.scenario.metrics.J_input,
            "J_with_u": self.performance_index("u"),
            "final_time": float(self.t[-1]) if self.t.size else 0.0,
            "wall_time_s": self.wall_time_s,
            "integrator": {
                "scheme": self.extras.get("integrator_scheme", sim.integration_scheme),
                "accuracy": sim.accuracy,
                "max_step_size": sim.max_step_size,
                "use_error_control": sim.use_error_control,
                "minimum_step_size": self.scenario.minimum_step_size,
            },
            "steps": self.steps,
            "derivative_evaluations": self.derivative_evaluations,
            "engine": self.engine,
            "rejected_steps": self.rejected_steps,
            "python_callbacks": self.python_callbacks,
            "step_response": self.step_metrics(),
        }

    def step_metrics(self) -> list[dict]:
        """Rise time, overshoot, 2% settling time per step segment of the reference
        (:func:`drake_osprey.step_metrics.step_metrics`)."""
        from drake_osprey.step_metrics import step_metrics

        return step_metrics(self)


class SimulationError(RuntimeError):
    """A run that diverged or whose integrator failed; ``result`` holds what was logged."""

    def __init__(self, message: str, time: float, signal: str, result=None):
        super().__init__(message)
        self.time = time
        self.signal = signal
        self.result = result

    @classmethod
    def of(cls, result: SimulationResult) -> SimulationError:
        """The error of a failed ``result`` (made by :meth:`SimulationResult.from_signals`)."""
        extras = result.extras
        return cls(result.failure, extras["failure_time"], extras["failure_signal"], result)
