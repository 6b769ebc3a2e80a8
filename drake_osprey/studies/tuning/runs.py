"""Runs with logged gains, and the per-run metrics of the tuner.

:func:`simulate_with_gains` runs a scenario like :func:`drake_osprey.simulation` and also
logs the controller's gains [diag K, diag beta, diag Lambda] at the integrator's steps: on
the python backend from the self-tuning block's ``gains`` port, on the fused backend from
the controller's slice of the fused state z' (z = z' + z(0), the gains' z(0) is constant).
Fixed-gain runs log the constant gains.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import AffineSystem, LogVectorOutput

from drake_osprey.equations import state_disturbance
from drake_osprey.loop import add_closed_loop, simulate_diagram
from drake_osprey.result import SimulationError
from drake_osprey.scenario import Scenario

__all__ = [
    "GainLog",
    "control_rate",
    "du_dt_definition",
    "gains_of",
    "peak_control_rate",
    "run_metrics",
    "sampled_control_rate",
    "simulate_with_gains",
]


def gains_of(controller) -> np.ndarray:
    """[diag K, diag beta, diag Lambda] of ControllerParameters."""
    return np.concatenate(
        [np.diag(np.array(getattr(controller, g))) for g in ("K", "beta", "Lambda")]
    )


class GainLog:
    """t (N,) and gains (N, 3m) of a run; ``K``, ``beta``, ``Lambda`` as (N, m)."""

    def __init__(self, t, gains, m):
        self.t, self.gains, self.m = np.asarray(t), np.asarray(gains), m

    @property
    def K(self):
        """diag K over time, (N, m), input units per output unit."""
        return self.gains[:, : self.m]

    @property
    def beta(self):
        """diag beta over time, (N, m), input units per s."""
        return self.gains[:, self.m : 2 * self.m]

    @property
    def Lambda(self):
        """diag Lambda over time, (N, m), 1/s."""
        return self.gains[:, 2 * self.m :]

    def final(self) -> np.ndarray:
        """The last logged [diag K, diag beta, diag Lambda] (a copy)."""
        return self.gains[-1].copy()


def _gain_port(builder, loop):
    """An output port with the gains, or None for a fixed-gain controller."""
    scenario = loop.scenario
    if scenario.controller.self_tuning is None:
        return None
    if loop.internals.fused is None:
        return loop.controller.get_gains_output_port()
    m = scenario.model.m
    cut = loop.internals.fused.state_slices["controller"]
    layout = loop.state_layouts()["controller"]
    size = loop.internals.fused.system.num_continuous_states()
    selector = np.zeros((3 * m, size))
    rows = []
    for g in ("K", "beta", "Lambda"):
        s = layout.slice(g)
        rows += list(range(cut.start + s.start, cut.start + s.stop))
    selector[np.arange(3 * m), rows] = 1.0
    offset = loop.internals.fused.constant_offset[rows]
    # the fused diagram's "signals" output starts with the raw state z'
    signals = loop.system.GetOutputPort("signals")
    pad = np.zeros((3 * m, signals.size() - size))
    gain = builder.AddNamedSystem(
        "gain_readout", AffineSystem(D=np.hstack([selector, pad]), y0=offset)
    )
    builder.Connect(signals, gain.get_input_port())
    return gain.get_output_port()


def simulate_with_gains(scenario: Scenario, backend: str = "fused"):
    """(SimulationResult, GainLog). Raises SimulationError like ``simulate`` (with
    ``err.gains`` set to the log up to the failure)."""
    builder = DiagramBuilder()
    loop = add_closed_loop(builder, scenario, backend=backend)
    port = _gain_port(builder, loop)
    logger = LogVectorOutput(port, builder) if port is not None else None
    loop.add_loggers(builder)
    diagram = builder.Build()
    simulator = Simulator(diagram)

    def log():
        m = scenario.model.m
        if logger is None:
            t = simulator.get_context().get_time()
            return GainLog([0.0, t], np.tile(gains_of(scenario.controller), (2, 1)), m)
        data = logger.FindLog(simulator.get_context())
        return GainLog(data.sample_times().copy(), data.data().T.copy(), m)

    try:
        result = simulate_diagram(diagram, loop, simulator=simulator)
    except SimulationError as err:
        err.gains = log()
        raise
    return result, log()


def control_rate(result) -> np.ndarray:
    """du/dt (N, m) of a fixed-gain run, exact from eq. (23)-(24) differentiated:
    u_dot = -D [K (e_dot + Lambda e) + beta Sgn(e)] - D R^-1 e_dot (with the optimal term),
    e_dot = C (A x + f(x) + B u + d) - C (A_m x_m + B_m u_m) from the logged signals."""
    from drake_osprey.equations import ControllerMatrices, sgn

    s = result.scenario
    model, ref = s.model, s.reference_model
    C = model.C_matrix
    x_dot = (
        result.x @ model.A_matrix.T
        + np.array([state_disturbance(model, x) for x in result.x])
        + result.u @ model.B_matrix.T
        + result.d
    )
    x_m_dot = result.x_m @ ref.A_m_matrix.T + result.u_m @ ref.B_m_matrix.T
    e_dot = x_dot @ C.T - x_m_dot @ C.T
    c = ControllerMatrices.from_parameters(s.lemma1.D, s.controller, s.weights)
    sgn_e = np.vectorize(lambda v: sgn(v, c.sign, c.width))(result.e)
    w_hat_dot = (e_dot + result.e @ c.Lambda.T) @ c.K.T + sgn_e @ c.beta.T
    u_dot = -w_hat_dot @ c.D.T
    if c.include_optimal_term:
        u_dot = u_dot - e_dot @ c.R_inv.T @ c.D.T
    return u_dot


def sampled_control_rate(result) -> np.ndarray:
    """du/dt (K, m) of a run with the discrete-time controller (``controller.sample_rate``
    = f_s, Hz): f_s (u(t_{k+1}^-) - u(t_k^-)), the change of the applied u over each sample
    period, in units of u per s. u(t_k^-) is the first logged sample at or after the sample
    instant t_k = k / f_s (the logger records every integrator step and every sample
    instant ends a step, before the controller's update). With a zero-order hold (also
    through a discrete delay or saturation) u is piecewise constant, and these are its
    sample-to-sample jumps times f_s; with an actuator lag, the mean rate over a period."""
    rate = float(result.scenario.controller.sample_rate)
    h = 1.0 / rate
    t, u = np.asarray(result.t), np.asarray(result.u)
    if t.size < 2:
        return np.zeros((0, u.shape[1] if u.ndim == 2 else 0))
    count = int(np.floor(t[-1] * rate * (1 + 1e-12))) + 1
    instants = np.arange(count) * h
    idx = np.searchsorted(t, instants - 1e-6 * h, side="left")
    idx = idx[idx < t.size]
    return np.diff(u[idx], axis=0) * rate


def du_dt_definition(scenario) -> str | None:
    """Which peak |du/dt| :func:`peak_control_rate` computes for ``scenario``: "sampled"
    (discrete-time controller), "exact" (continuous controller, no imperfections), or None
    (continuous controller with imperfections: neither formula holds)."""
    if scenario.controller.sample_rate is not None:
        return "sampled"
    if scenario.imperfections.any:
        return None
    return "exact"


def peak_control_rate(result):
    """Peak |du_i/dt| per input (units of u per s) or None (:func:`du_dt_definition`):
    :func:`sampled_control_rate` for the discrete-time controller, else the exact
    :func:`control_rate` of eq. (23)-(24) differentiated."""
    kind = du_dt_definition(result.scenario)
    if kind is None:
        return None
    rate = sampled_control_rate(result) if kind == "sampled" else control_rate(result)
    if rate.shape[0] == 0:
        return [0.0] * result.u.shape[1]
    return np.max(np.abs(rate), axis=0).tolist()


def _settling_time(t, e, band: float) -> float:
    """The last time any |e_i| exceeds ``band`` (0 when never)."""
    outside = np.flatnonzero(np.any(np.abs(e) > band, axis=1))
    return float(t[outside[-1]]) if outside.size else 0.0


def run_metrics(result, settling_band: float = 0.02) -> dict:
    """What the tuner needs of one run: ise = int e^T Q e dt, J_u, settling_time, RMS and
    steady-state errors, peak |u_i| (applied u) and |du_i/dt| (:func:`peak_control_rate`,
    None when it is not defined)."""
    Q = result.scenario.weights.Q_matrix
    ise = result.quadratic_integral("e", Q) if result.t.size > 1 else None
    return {
        "ise": ise,
        "J_u": result.performance_index("u"),
        "settling_time": _settling_time(result.t, result.e, settling_band),
        "rms_error": list(result.rms_error().values()),
        "max_steady_state_error": list(result.max_steady_state_error().values()),
        "peak_abs_u": np.max(np.abs(result.u), axis=0).tolist(),
        "peak_abs_du_dt": peak_control_rate(result),
        "final_time": float(result.t[-1]) if result.t.size else 0.0,
        "engine": result.engine,  # "drake" or "compiled"
    }
