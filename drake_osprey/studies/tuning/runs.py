"""Runs with logged gains, and the per-run metrics of the tuner.

:func:`simulate_with_gains` runs a scenario like :func:`drake_osprey.simulate` and also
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
from drake_osprey.loop.result import SimulationError
from drake_osprey.scenario import Scenario

__all__ = ["GainLog", "gains_of", "simulate_with_gains", "control_rate", "run_metrics"]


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
        return self.gains[:, : self.m]

    @property
    def beta(self):
        return self.gains[:, self.m : 2 * self.m]

    @property
    def Lambda(self):
        return self.gains[:, 2 * self.m :]

    def final(self) -> np.ndarray:
        return self.gains[-1].copy()


def _gain_port(builder, loop):
    """An output port with the gains, or None for a fixed-gain controller."""
    scenario = loop.scenario
    if scenario.controller.self_tuning is None:
        return None
    if loop.fused is None:
        return loop.controller.get_gains_output_port()
    m = scenario.model.m
    cut = loop.fused.state_slices["controller"]
    layout = loop.state_layouts()["controller"]
    size = loop.fused.system.num_continuous_states()
    selector = np.zeros((3 * m, size))
    rows = []
    for g in ("K", "beta", "Lambda"):
        s = layout.slice(g)
        rows += list(range(cut.start + s.start, cut.start + s.stop))
    selector[np.arange(3 * m), rows] = 1.0
    offset = loop.fused.constant_offset[rows]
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


def _settling_time(t, e, band: float) -> float:
    """The last time any |e_i| exceeds ``band`` (0 when never)."""
    outside = np.flatnonzero(np.any(np.abs(e) > band, axis=1))
    return float(t[outside[-1]]) if outside.size else 0.0


def run_metrics(result, settling_band: float = 0.02) -> dict:
    """What the tuner needs of one run: ise = int e^T Q e dt, J_u, settling_time, RMS and
    steady-state errors, peak |u_i| and |du_i/dt|."""
    from drake_osprey.metrics import performance_index  # noqa: F401 (same integrals)

    s = result.scenario
    Q = s.weights.Q_matrix
    q = np.einsum("ni,ij,nj->n", result.e, Q, result.e)
    ise = float(np.trapezoid(q, result.t)) if result.t.size > 1 else None
    return {
        "ise": ise,
        "J_u": result.performance_index("u"),
        "settling_time": _settling_time(result.t, result.e, settling_band),
        "rms_error": list(result.rms_error().values()),
        "max_steady_state_error": list(result.max_steady_state_error().values()),
        "peak_abs_u": np.max(np.abs(result.u), axis=0).tolist(),
        "peak_abs_du_dt": np.max(np.abs(control_rate(result)), axis=0).tolist(),
        "final_time": float(result.t[-1]) if result.t.size else 0.0,
    }
