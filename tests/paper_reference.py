"""The paper's closed loop written independently in numpy, for tests that check the package
against it (not a test module: pytest puts this folder on sys.path, tests import it).

From the paper's equations, not from the package's code: the plant of eq. (1-2, 50), the 1-cos
gust of eq. (51), the reference model and command of eq. (3-4, 52-53) and the robust optimal
controller of eq. (23-24) with the boundary-layer Sgn; only the scenario's numbers (the YAML
data) are read from the package. :func:`sampled_run` drives it with a sampled controller;
the continuous drivers live in their tests.
"""

from __future__ import annotations

import numpy as np


def lemma1_signs(CB: np.ndarray) -> np.ndarray:
    """D of Lemma 1: the signs of the ratios of consecutive leading principal minors of C B."""
    minors = [1.0] + [np.linalg.det(CB[: i + 1, : i + 1]) for i in range(CB.shape[0])]
    return np.diag(np.sign([minors[i + 1] / minors[i] for i in range(CB.shape[0])]))


class PaperLoop:
    """The continuous part of the loop (x, x_m, d_g) and the sampled controller's matrices."""

    def __init__(self, scenario):
        model, gust = scenario.model, scenario.gust
        self.A, self.B, self.C = model.A_matrix, model.B_matrix, model.C_matrix
        self.terms = [(t.row, t.state_index, t.coefficient) for t in model.disturbance_terms]
        self.A_m = scenario.reference_model.A_m_matrix
        self.B_m = scenario.reference_model.B_m_matrix
        self.channels = scenario.reference_command.channels
        self.gust = gust
        self.direction = np.array(gust.direction, dtype=float)
        c = scenario.controller
        self.K, self.beta, self.Lam = (np.array(v, dtype=float) for v in (c.K, c.beta, c.Lambda))
        self.width = c.boundary_layer_width
        self.R_inv = np.linalg.inv(np.array(scenario.weights.R, dtype=float))
        self.D = lemma1_signs(self.C @ self.B)
        self.n = self.A.shape[0]
        self.x0 = np.array(scenario.initial_state, dtype=float)
        self.xm0 = np.array(scenario.reference_model.initial_state, dtype=float)

    def command(self, t: float, window_time: float) -> np.ndarray:
        """u_m(t) of eq. (53); which segments are on is decided at ``window_time`` (a time
        inside the current RK4 step, so switches on step boundaries are exact)."""
        out = []
        for channel in self.channels:
            total = 0.0
            for s in channel:
                if s.start <= window_time < s.end:
                    total += s.offset + s.amplitude * np.sin(s.frequency * t + s.phase)
            out.append(total)
        return np.array(out)

    def rhs(self, t, z, u, window_time):
        """d/dt [x, x_m, d_g] with the control u held."""
        n, g = self.n, self.gust
        x, x_m, d_g = z[:n], z[n : 2 * n], z[2 * n]
        f = np.zeros(n)
        for row, index, coefficient in self.terms:
            f[row] += coefficient * np.sin(x[index])
        H = g.gust_length
        disturbance = np.zeros(n)
        rate = 0.0
        if g.enabled and t >= g.onset_time:
            if 0.0 <= d_g <= 2.0 * H:
                scale = g.design_gust_velocity / (2.0 * g.entry_velocity)
                disturbance = self.direction * scale * (1.0 - np.cos(np.pi * d_g / H))
            if d_g < 2.0 * H:
                v = x[g.velocity_index]
                rate = v + g.entry_velocity if g.distance_rate == "airspeed" else v
        xdot = self.A @ x + f + self.B @ u + disturbance
        xmdot = self.A_m @ x_m + self.B_m @ self.command(t, window_time)
        return np.concatenate([xdot, xmdot, [rate]])

    def control(self, e, e0, integral_e, integral_sgn):
        """Eq. (23)-(24): u = -D (w_hat + R^-1 e)."""
        w_hat = self.K @ (e - e0 + self.Lam @ integral_e) + self.beta @ integral_sgn
        return -self.D @ (w_hat + self.R_inv @ e)


def sampled_run(
    scenario,
    sample_rate: float,
    final_time: float,
    input_samples: int = 0,
    measurement_samples: int = 0,
    substeps: int = 2,
    every_substep: bool = False,
):
    """(t, e(t)) of the sampled loop: e = y - y_m at every sample up to ``final_time`` (at
    every RK4 substep with ``every_substep``). The controller runs at t_k = k / sample_rate
    with forward-Euler integrals and holds u_k (zero-order hold); an input delay of n
    samples applies u_k on [t_(k+n), t_(k+n+1)), a measurement delay gives the controller
    y(t_(k-n)) at t_k; before t = 0, u = 0 and y = y(0)."""
    loop = PaperLoop(scenario)
    n = loop.n
    h = 1.0 / sample_rate
    steps = int(round(final_time * sample_rate))
    z = np.concatenate([loop.x0, loop.xm0, [0.0]])
    y0 = loop.C @ loop.x0
    measured = [y0] * measurement_samples  # y(t_(k-n)), ..., y(t_(k-1))
    applied = [np.zeros(loop.C.shape[0])] * input_samples  # u_(k-n), ..., u_(k-1)
    e0 = None
    integral_e = integral_sgn = np.zeros(loop.C.shape[0])
    times, errors = [], []
    for k in range(steps + 1):
        t = k * h
        y, y_m = loop.C @ z[:n], loop.C @ z[n : 2 * n]
        times.append(t)
        errors.append(y - y_m)
        if k == steps:
            break
        measured.append(y)
        y_seen = measured.pop(0)
        e_seen = y_seen - y_m
        if e0 is None:
            e0 = e_seen
        u_k = loop.control(e_seen, e0, integral_e, integral_sgn)
        integral_e = integral_e + h * e_seen
        integral_sgn = integral_sgn + h * np.tanh(e_seen / loop.width)
        applied.append(u_k)
        u = applied.pop(0)
        dt = h / substeps
        for j in range(substeps):
            a = t + j * dt
            mid = a + 0.5 * dt
            k1 = loop.rhs(a, z, u, mid)
            k2 = loop.rhs(a + 0.5 * dt, z + 0.5 * dt * k1, u, mid)
            k3 = loop.rhs(a + 0.5 * dt, z + 0.5 * dt * k2, u, mid)
            k4 = loop.rhs(a + dt, z + dt * k3, u, mid)
            z = z + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            if every_substep and j < substeps - 1:
                times.append(a + dt)
                errors.append(loop.C @ z[:n] - loop.C @ z[n : 2 * n])
        if not np.all(np.abs(z) < 1e6):
            break
    return np.array(times), np.array(errors)
