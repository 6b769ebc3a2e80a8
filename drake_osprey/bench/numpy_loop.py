"""The paper's closed loop written directly in numpy, for the python-control and SciPy
contenders.

Eq. (1)-(4), (23)-(24), (51)-(53) from the same :class:`~drake_osprey.scenario.Scenario`:
every matrix and number comes from the scenario (never retyped). The blocks are written
here the way a user of those libraries would write them, independently of
:mod:`drake_osprey.equations`, so the benchmark's RMS agreement check is also a check of
our blocks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drake_osprey.scenario import Scenario
from drake_osprey.systems.layout import controller_layout

__all__ = ["LoopData"]


@dataclass(frozen=True)
class LoopData:
    """Every number the numpy closed loop needs, taken from a Scenario."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    f_index: np.ndarray  # state index of each sin term of f1 (eq. 50)
    f_matrix: np.ndarray  # n x terms: coefficient placed in the term's row
    A_m: np.ndarray
    B_m: np.ndarray
    seg_start: np.ndarray
    seg_end: np.ndarray
    seg_offset: np.ndarray
    seg_amplitude: np.ndarray
    seg_frequency: np.ndarray
    seg_phase: np.ndarray
    seg_to_channel: np.ndarray  # m x segments, 1 where a segment belongs to a channel
    gust_enabled: bool
    gust_direction: np.ndarray
    gust_scale: float  # U_ds / (2 V0)
    gust_length: float  # H
    gust_onset: float  # t1
    gust_rate_offset: float  # 0 (d_g = int v) or V0 (d_g = int V0 + v)
    velocity_index: int
    D: np.ndarray
    DR_inv: np.ndarray  # D R^-1, or zeros for the "robust" controller
    K: np.ndarray
    beta: np.ndarray
    KLambda: np.ndarray  # K Lambda
    exact_sign: bool
    width: float
    x0: np.ndarray
    x_m0: np.ndarray
    output_names: tuple[str, ...]

    @property
    def n(self) -> int:
        """The number of plant states (rows of A), dimensionless."""
        return self.A.shape[0]

    @property
    def m(self) -> int:
        """The number of outputs and of control inputs (rows of C), dimensionless."""
        return self.C.shape[0]

    @staticmethod
    def from_scenario(scenario: Scenario) -> LoopData:
        """Every number of the loop read from ``scenario`` (matrices, the reference command's
        segments, the gust, the controller's gains, x(0) and x_m(0) in state units); only the
        ``robust_optimal`` and ``robust`` controllers are implemented (ValueError otherwise).
        """
        if scenario.controller.kind not in ("robust_optimal", "robust"):
            raise ValueError(
                "controller.kind: the python-control/SciPy contenders implement "
                f"robust_optimal and robust only, got {scenario.controller.kind!r}"
            )
        model, gust, ctrl = scenario.model, scenario.gust, scenario.controller
        n, m = model.n, model.m
        terms = model.disturbance_terms
        f_matrix = np.zeros((n, len(terms)))
        for j, term in enumerate(terms):
            f_matrix[term.row, j] = term.coefficient
        segments = [(i, s) for i, ch in enumerate(scenario.reference_command.channels) for s in ch]
        seg_to_channel = np.zeros((m, len(segments)))
        for j, (i, _) in enumerate(segments):
            seg_to_channel[i, j] = 1.0

        def seg(attr):
            return np.array([getattr(s, attr) for _, s in segments], dtype=float)

        C = model.C_matrix
        D = scenario.lemma1.D
        K = np.array(ctrl.K, dtype=float)
        R_inv = np.linalg.inv(scenario.weights.R_matrix)
        DR_inv = D @ R_inv if ctrl.kind == "robust_optimal" else np.zeros((m, m))
        return LoopData(
            A=model.A_matrix,
            B=model.B_matrix,
            C=C,
            f_index=np.array([t.state_index for t in terms], dtype=int),
            f_matrix=f_matrix,
            A_m=scenario.reference_model.A_m_matrix,
            B_m=scenario.reference_model.B_m_matrix,
            seg_start=seg("start"),
            seg_end=seg("end"),
            seg_offset=seg("offset"),
            seg_amplitude=seg("amplitude"),
            seg_frequency=seg("frequency"),
            seg_phase=seg("phase"),
            seg_to_channel=seg_to_channel,
            gust_enabled=gust.enabled,
            gust_direction=gust.direction_vector,
            gust_scale=gust.design_gust_velocity / (2.0 * gust.entry_velocity),
            gust_length=gust.gust_length,
            gust_onset=gust.onset_time,
            gust_rate_offset=gust.entry_velocity if gust.distance_rate == "airspeed" else 0.0,
            velocity_index=gust.velocity_index,
            D=D,
            DR_inv=DR_inv,
            K=K,
            beta=np.array(ctrl.beta, dtype=float),
            KLambda=K @ np.array(ctrl.Lambda, dtype=float),
            exact_sign=ctrl.sign == "exact",
            width=ctrl.boundary_layer_width,
            x0=scenario.initial_state_vector,
            x_m0=scenario.reference_model.initial_state_vector(n),
            output_names=tuple(model.output_label(i) for i in range(m)),
        )

    # --- the blocks' equations

    def reference_command(self, t: float) -> np.ndarray:
        """u_m(t), eq. (53), t in s: the sum of each channel's segments active on
        start <= t < end: m entries [input units of the reference model]."""
        active = (self.seg_start <= t) & (t < self.seg_end)
        values = self.seg_offset + self.seg_amplitude * np.sin(
            self.seg_frequency * t + self.seg_phase
        )
        return self.seg_to_channel @ np.where(active, values, 0.0)

    def reference_model_rhs(self, t: float, x_m: np.ndarray) -> np.ndarray:
        """Eq. (3): xdot_m = A_m x_m + B_m u_m(t), with u_m computed from t [s]; x_m in state
        units, the result in state units/s."""
        return self.A_m @ x_m + self.B_m @ self.reference_command(t)

    def plant_rhs(self, x: np.ndarray, u: np.ndarray, d: np.ndarray) -> np.ndarray:
        """Eq. (1), (50): xdot = A x + f1(x) + B u + d [state units/s], for the state x (n
        entries, state units), the control u (m entries, input units) and the gust
        disturbance d (n entries, state units/s)."""
        return self.A @ x + self.f_matrix @ np.sin(x[self.f_index]) + self.B @ u + d

    def gust(self, t: float, distance: float) -> np.ndarray:
        """Eq. (51): U_ds/(2 V0) [1 - cos(pi d_g / H)] direction on 0 <= d_g <= 2H, t >= t1,
        else zeros: the disturbance added to xdot (n entries, state units/s) at time t [s]
        and penetrated distance d_g (``distance``, the unit of H)."""
        H = self.gust_length
        if not self.gust_enabled or t < self.gust_onset or not (0.0 <= distance <= 2.0 * H):
            return np.zeros(self.n)
        return self.gust_scale * (1.0 - np.cos(np.pi * distance / H)) * self.gust_direction

    def gust_rate(self, t: float, distance: float, velocity: float) -> float:
        """d(d_g)/dt [m/s]: the velocity state v [m/s] (+ V0) while t >= t1 and d_g < 2H,
        else 0; t in s."""
        if not self.gust_enabled or t < self.gust_onset or distance >= 2.0 * self.gust_length:
            return 0.0
        return velocity + self.gust_rate_offset

    def control(self, e: np.ndarray, integral_e, integral_sgn, e0) -> np.ndarray:
        """Eq. (23)-(24): u = -D w_hat - D R^-1 e,
        w_hat = K [e - e0 + Lambda int e] + beta int Sgn(e).

        ``e`` and ``e0`` (the tracking error now and at t = 0) in output units,
        ``integral_e`` in output units * s, ``integral_sgn`` in s; u (m entries) in input
        units.
        """
        w_hat = self.K @ (e - e0) + self.KLambda @ integral_e + self.beta @ integral_sgn
        return -self.D @ w_hat - self.DR_inv @ e

    def sign(self, e: np.ndarray) -> np.ndarray:
        """Sgn of eq. (24), dimensionless (m entries in [-1, 1]): exact, or the boundary
        layer tanh(e / eps) with e and eps in output units."""
        return np.sign(e) if self.exact_sign else np.tanh(e / self.width)

    # --- the whole loop as one state vector [x, x_m, int e, int Sgn e, e0, d_g]

    def initial_error(self) -> np.ndarray:
        """e(0) = C x(0) - C x_m(0), m entries in output units."""
        return self.C @ self.x0 - self.C @ self.x_m0

    def controller_state0(self) -> np.ndarray:
        """The controller's state at t = 0 in its layout (systems.layout.controller_layout)."""
        layout = controller_layout(self.m)
        z = np.zeros(layout.size)
        layout.view(z).initial_error[:] = self.initial_error()
        return z

    def initial_state(self) -> np.ndarray:
        """The whole loop's state at t = 0: [x(0), x_m(0), the controller's state, d_g = 0]
        (2n + the controller layout's size + 1 entries)."""
        return np.concatenate([self.x0, self.x_m0, self.controller_state0(), [0.0]])

    def split(self, s):
        """The whole loop's state ``s`` as (x, x_m, int e, int Sgn e, e0, d_g): views of the
        plant and reference states (state units), the controller's integrals (output
        units * s, s), e(0) (output units) and the gust's penetrated distance."""
        n = self.n
        x, x_m = s[:n], s[n : 2 * n]
        z = controller_layout(self.m).view(s[2 * n : -1])
        return x, x_m, z.integral_e, z.integral_sgn_e, z.initial_error, s[-1]

    def closed_loop_rhs(self, t: float, s: np.ndarray) -> np.ndarray:
        """The whole closed loop's derivative ds/dt at time t [s] (one function for
        solve_ivp); ``s`` as in :meth:`split`."""
        x, x_m, ie, isg, e0, distance = self.split(s)
        e = self.C @ x - self.C @ x_m
        u = self.control(e, ie, isg, e0)
        d = self.gust(t, distance)
        rate = self.gust_rate(t, distance, x[self.velocity_index])
        return np.concatenate(
            [
                self.plant_rhs(x, u, d),
                self.reference_model_rhs(t, x_m),
                e,
                self.sign(e),
                np.zeros(self.m),
                [rate],
            ]
        )

    def tracking_error(self, states: np.ndarray) -> np.ndarray:
        """e = C x - C x_m [output units], shape (samples, m), for states of shape
        (samples, 2n + ...)."""
        n = self.n
        return states[:, :n] @ self.C.T - states[:, n : 2 * n] @ self.C.T
