"""The paper's equations as plain functions, generic over the scalar type.

Each function works on floats, ``AutoDiffXd`` and ``symbolic.Expression`` (numpy object
arrays), so the LeafSystems call them in their calc methods, and the fused loop
(:mod:`drake_osprey.loop.fused`) and the compiled engine (:mod:`drake_osprey.engine`) are
generated from the very same functions evaluated on symbolic variables. Branches use
:func:`~drake_osprey.scalar.where`, which becomes ``if_then_else`` for expressions.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from pydrake.math import cos, sin, tanh
from pydrake.symbolic import Expression, if_then_else

from drake_osprey.lemma1 import sdu_factorize
from drake_osprey.scalar import as_vector, both, in_window, where
from drake_osprey.scenario import (
    AircraftModel,
    ControllerParameters,
    GustParameters,
    ReferenceModelParameters,
    ReferenceSchedule,
    Weights,
)

# ---------------------------------------------------------------- plant, eq. (1), (50)


def state_disturbance(model: AircraftModel, x) -> np.ndarray:
    """f1(x) of eq. (50): the sum of the model's coefficient * sin(x[state_index]) terms. x: n
    entries [state units]; returns n entries [state units/s] (a part of xdot).
    """
    f = [0.0 * x[0] for _ in range(model.n)]
    for term in model.disturbance_terms:
        f[term.row] = f[term.row] + term.coefficient * sin(x[term.state_index])
    return as_vector(f)


def plant_derivatives(A, B, model: AircraftModel, x, u, d) -> np.ndarray:
    """Eq. (1): xdot = A x + f1(x) + B u + d, with d the time-dependent part (the gust). x: n
    entries [state units], u: m entries [input units], d: n entries [state units/s]; returns
    xdot [state units/s].
    """
    return as_vector(A @ x + state_disturbance(model, x) + B @ u + d)


# ---------------------------------------------------------------- gust, eq. (51)


def gust_is_active(gust: GustParameters, t, distance):
    """True while the gust integrates: t >= t1 and d_g < 2H (t in s, d_g in the unit of H)."""
    return both(t >= gust.onset_time, distance < 2.0 * gust.gust_length)


def gust_distance_rate(gust: GustParameters, t, distance, velocity):
    """d(d_g)/dt [m/s]: v (or V0 + v) while the gust is active, else 0 (eq. 51, d_g = int v dt);
    always 0 for a disabled gust. t in s, velocity v in m/s.
    """
    if not gust.enabled:
        return 0.0 * velocity
    rate = velocity + gust.entry_velocity if gust.distance_rate == "airspeed" else velocity
    return where(gust_is_active(gust, t, distance), rate, 0.0 * velocity)


def gust_onset_guard(gust: GustParameters, t):
    """Witness guard of the gust onset [s]: t - t1, crosses zero at t = t1."""
    return t - gust.onset_time


def gust_end_guard(gust: GustParameters, distance):
    """Witness guard of the gust end: crosses zero at d_g = 2H."""
    return distance - 2.0 * gust.gust_length


def gust_profile(gust: GustParameters, t, distance, design_gust_velocity=None):
    """The scalar factor U_ds / (2 V0) [1 - cos(pi d_g / H)] on 0 <= d_g <= 2H, after t1 [s]
    (dimensionless: U_ds and V0 are both speeds). ``design_gust_velocity`` (m/s, any scalar
    type) replaces the parameters' U_ds.
    """
    H = gust.gust_length
    U_ds = gust.design_gust_velocity if design_gust_velocity is None else design_gust_velocity
    value = U_ds / (2.0 * gust.entry_velocity) * (1.0 - cos(np.pi * distance / H))
    inside = both(t >= gust.onset_time, both(distance >= 0.0, distance <= 2.0 * H))
    return where(inside, value, 0.0 * distance)


def gust_disturbance(gust: GustParameters, t, distance, design_gust_velocity=None) -> np.ndarray:
    """g of eq. (51) as an n-vector [state units/s]: gust_profile times the direction vector, at
    time t [s] and distance penetrated d_g; ``design_gust_velocity`` (m/s) replaces U_ds.
    """
    if not gust.enabled:
        return as_vector([0.0 * distance for _ in gust.direction])
    scale = gust_profile(gust, t, distance, design_gust_velocity)
    return as_vector([c * scale for c in gust.direction])


# ---------------------------------------------------------------- reference, eq. (3), (53)


def reference_command(schedule: ReferenceSchedule, t) -> np.ndarray:
    """u_m(t) of eq. (53) at time t [s]: per channel, the sum of its active segments (m entries,
    the reference model's input units).
    """
    out = []
    for channel in schedule.channels:
        total = 0.0 * t
        for seg in channel:
            value = seg.offset + seg.amplitude * sin(seg.frequency * t + seg.phase)
            total = total + where(in_window(t, seg.start, seg.end), value, 0.0 * t)
        out.append(total)
    return as_vector(out)


def reference_model_derivatives(A_m, B_m, x_m, u_m) -> np.ndarray:
    """Eq. (3): xdot_m = A_m x_m + B_m u_m, x_m: n entries [state units], returns state units/s."""
    return as_vector(A_m @ x_m + B_m @ u_m)


# ---------------------------------------------------------------- controller, eq. (23)-(25)


def sgn(v, mode: str, width: float):
    """Sgn of eq. (24): ``exact`` signum (Sgn(0) = 0) or ``boundary_layer`` tanh(v / width)."""
    if mode == "boundary_layer":
        return tanh(v / width)
    if isinstance(v, Expression):
        return if_then_else(
            v > 0, Expression(1.0), if_then_else(v < 0, Expression(-1.0), Expression(0.0))
        )
    zero = 0.0 * v  # keeps the scalar type (AutoDiffXd) of v
    return zero + (1.0 if v > 0 else (-1.0 if v < 0 else 0.0))


def K_from_eq25(k_g: float, k_d) -> tuple[tuple[float, ...], ...]:
    """Eq. (25): K = I + k_g I + diag(k_d,1, ..., k_d,m-1, 0), with positive gains."""
    k_d = [float(v) for v in k_d]
    if not (math.isfinite(k_g) and k_g > 0):
        raise ValueError(f"k_g: must be positive, got {k_g}")
    for i, v in enumerate(k_d):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"k_d[{i}]: must be positive, got {v}")
    diagonal = [1.0 + k_g + v for v in k_d] + [1.0 + k_g]
    m = len(diagonal)
    return tuple(tuple(diagonal[i] if i == j else 0.0 for j in range(m)) for i in range(m))


@dataclass(frozen=True)
class ControllerMatrices:
    """What the robust controller may know: D (Lemma 1), R^-1, K, beta, Lambda. Not A, B, f."""

    D: np.ndarray
    R_inv: np.ndarray
    K: np.ndarray
    beta: np.ndarray
    Lambda: np.ndarray
    sign: str
    width: float
    include_optimal_term: bool

    @staticmethod
    def from_parameters(D, controller: ControllerParameters, weights: Weights):
        """The matrices from the scenario's parameters: D = diag(+-1) of Lemma 1, R^-1 of the
        weights, K, beta, Lambda and the Sgn mode of the controller parameters.
        """
        return ControllerMatrices(
            D=np.array(D, dtype=float),
            R_inv=np.linalg.inv(weights.R_matrix),
            K=np.array(controller.K, dtype=float),
            beta=np.array(controller.beta, dtype=float),
            Lambda=np.array(controller.Lambda, dtype=float),
            sign=controller.sign,
            width=controller.boundary_layer_width,
            include_optimal_term=controller.kind != "robust",
        )


def robust_controller(c: ControllerMatrices, y, y_m, integral_e, integral_sgn, e0):
    """Eq. (23)-(24). Returns (u, w_hat, e, d/dt integral_e, d/dt integral_sgn).

    w_hat = K [e - e(0) + Lambda int e] + beta int Sgn(e); u = -D w_hat - D R^-1 e. y, y_m, e0:
    m entries [output units]; u: m entries [input units].
    """
    e = as_vector(y - y_m)
    w_hat = as_vector(c.K @ (e - e0 + c.Lambda @ integral_e) + c.beta @ integral_sgn)
    u = -c.D @ w_hat
    if c.include_optimal_term:
        u = u - c.D @ (c.R_inv @ e)
    sgn_e = as_vector([sgn(ei, c.sign, c.width) for ei in e])
    return as_vector(u), w_hat, e, e, sgn_e


def u_bar(R_inv, e):
    """The auxiliary input of eq. (19), u_bar = -R^-1 e, for e [output units] of shape (m,) or
    time-major (N, m): what J of eq. (12) weighs with R.
    """
    return -np.asarray(e) @ np.asarray(R_inv).T


# ---------------------------------------------------------------- analytic, eq. (8), (9), (19)


@dataclass(frozen=True)
class AnalyticMatrices:
    """Constant matrices of eq. (8) from the true model and Lemma 1's CB = S D U."""

    MCA: np.ndarray
    MC: np.ndarray
    MCA_m: np.ndarray
    MCB_m: np.ndarray
    C: np.ndarray
    D: np.ndarray
    R_inv: np.ndarray
    N_solve: np.ndarray  # (I + D (U - I) D)^-1
    N: np.ndarray  # D (U - I) D, strictly upper triangular
    S: np.ndarray
    U: np.ndarray

    @staticmethod
    def from_parameters(
        model: AircraftModel,
        reference: ReferenceModelParameters,
        weights: Weights,
        lemma1=None,
    ):
        """``lemma1``: (S, D, U) of C B (Lemma 1), factorised here when None."""
        C = model.C_matrix
        S, D, U = sdu_factorize(C @ model.B_matrix) if lemma1 is None else lemma1
        M = np.linalg.inv(S)
        m = model.m
        N = D @ (U - np.eye(m)) @ D
        return AnalyticMatrices(
            MCA=M @ C @ model.A_matrix,
            MC=M @ C,
            MCA_m=M @ C @ reference.A_m_matrix,
            MCB_m=M @ C @ reference.B_m_matrix,
            C=C,
            D=D,
            R_inv=np.linalg.inv(weights.R_matrix),
            N_solve=np.linalg.inv(np.eye(m) + N),
            N=N,
            S=np.asarray(S, dtype=float),
            U=np.asarray(U, dtype=float),
        )


#: the AnalyticMatrices fields that follow the plant's A and B (C and R^-1 do not): what
#: :func:`analytic_parameters` stacks, in this order
MODEL_DEPENDENT = ("MCA", "MC", "MCA_m", "MCB_m", "D", "N_solve", "N")


def analytic_parameters(a: AnalyticMatrices) -> np.ndarray:
    """The entries of ``a``'s :data:`MODEL_DEPENDENT` matrices, stacked row-major."""
    return np.concatenate(
        [np.asarray(getattr(a, f), dtype=float).reshape(-1) for f in MODEL_DEPENDENT]
    )


def with_analytic_parameters(a: AnalyticMatrices, values) -> AnalyticMatrices:
    """``a`` with its :data:`MODEL_DEPENDENT` matrices read from ``values`` (stacked as by
    :func:`analytic_parameters`, any scalar type)."""
    values = np.asarray(values)
    changes, start = {}, 0
    for f in MODEL_DEPENDENT:
        shape = np.shape(getattr(a, f))
        size = int(np.prod(shape))
        changes[f] = values[start : start + size].reshape(shape)
        start += size
    return dataclasses.replace(a, **changes)


def analytic_controller(a: AnalyticMatrices, model: AircraftModel, x, x_m, u_m, d):
    """Eq. (8) solved for w with u = u* of eq. (9), (19). Returns (w, u*).

    w = w0 + D (U - I) u, u = -D (w + R^-1 e), w0 = M C (A x + f - A_m x_m - B_m u_m), so (I +
    N) w = w0 - N R^-1 e with N = D (U - I) D strictly upper triangular. x, x_m: n entries
    [state units]; u_m: m entries; d: n entries [state units/s]; u*: m entries [input units].
    """
    f = state_disturbance(model, x) + d
    e = a.C @ x - a.C @ x_m
    w0 = a.MCA @ x + a.MC @ f - a.MCA_m @ x_m - a.MCB_m @ u_m
    w = a.N_solve @ (w0 - a.N @ (a.R_inv @ e))
    u_star = -a.D @ (w + a.R_inv @ e)
    return as_vector(w), as_vector(u_star)


# ---------------------------------------------------------------- self-tuning gains
#
# The paper tunes K and beta with "the self tuning algorithm in [3] and [4]" (section 5),
# which our copy does not contain; these laws are our choice (README, "Self-tuning"):
# growth laws of adaptive sliding-mode / RISE-type controllers (gain rate proportional to
# e_i^2 or |e_i|, Huang, Kuo & Chang, IEEE TSMC-B 38(2), 2008; Plestan et al., IJC 83(9),
# 2010) made robust with a dead zone, an optional sigma-modification towards the lower
# bound and a projection onto [lower, upper] (Ioannou & Sun, Robust Adaptive Control,
# 1996, sections 8.4-8.5).


def dead_zone_measure(e_i, power: int, dead_zone: float):
    """phi(e_i) = (|e_i| - delta)^p for |e_i| > delta, else 0 (p = 1 or 2, delta >= 0).

    Continuous in e_i, zero on the dead zone |e_i| <= delta."""
    excess = where(
        e_i > dead_zone, e_i - dead_zone, where(e_i < -dead_zone, -e_i - dead_zone, 0.0 * e_i)
    )
    return excess * excess if power == 2 else excess


def project_rate(gain, rate, lower: float, upper: float):
    """Projection onto [lower, upper]: 0 when the rate would push the gain out, else rate."""
    outward = both(gain >= upper, rate > 0.0)
    inward = both(gain <= lower, rate < 0.0)
    zero = 0.0 * rate
    return where(outward, zero, where(inward, zero, rate))


def gain_rate(gain, e_i, gamma: float, power: int, dead_zone: float, sigma: float, lower, upper):
    """The adaptive gain law: g_dot = Proj_[lower, upper]( gamma phi(e_i) - sigma (g - lower) ),
    phi of :func:`dead_zone_measure`. gamma = 0 and sigma = 0 freeze the gain."""
    if gamma == 0.0 and sigma == 0.0:
        return 0.0 * gain + 0.0 * e_i
    rate = gamma * dead_zone_measure(e_i, power, dead_zone) - sigma * (gain - lower)
    return project_rate(gain, rate, lower, upper)


def self_tuning_controller(
    c: ControllerMatrices, y, y_m, integral_e, integral_sgn, e0, correction, k, b, lam, laws
):
    """Eq. (23)-(24) with diagonal gains K = diag(k), beta = diag(b), Lambda = diag(lam) that
    are states, adapted by ``laws`` (a tuple of (gamma, power) per gain, with dead_zone,
    sigma and bounds: :class:`SelfTuningLaws`).

    w_hat = K [e - e(0) + Lambda int e] + beta int Sgn(e) + c, with the correction c chosen
    so that w_hat_dot = K (e_dot + Lambda e) + beta Sgn(e), eq. (24) differentiated with the
    current gains: c_dot = -K_dot [e - e(0) + Lambda int e] - K Lambda_dot int e
    - beta_dot int Sgn(e). With frozen gains c stays 0 and this is eq. (24) exactly.
    Returns (u, w_hat, e, d/dt int e, d/dt int Sgn(e), c_dot, k_dot, b_dot, lam_dot).
    Units: y, y_m and e in output units, u and w_hat in input units, the gain rates in
    their gain's units per s.
    """
    e = as_vector(y - y_m)
    m = len(e)
    a = [e[i] - e0[i] + lam[i] * integral_e[i] for i in range(m)]
    w_hat = as_vector([k[i] * a[i] + b[i] * integral_sgn[i] + correction[i] for i in range(m)])
    u = -c.D @ w_hat
    if c.include_optimal_term:
        u = u - c.D @ (c.R_inv @ e)
    sgn_e = as_vector([sgn(ei, c.sign, c.width) for ei in e])
    k_dot = as_vector([laws.rate("K", k[i], e[i]) for i in range(m)])
    b_dot = as_vector([laws.rate("beta", b[i], e[i]) for i in range(m)])
    lam_dot = as_vector([laws.rate("Lambda", lam[i], e[i]) for i in range(m)])
    c_dot = as_vector(
        [
            -k_dot[i] * a[i] - k[i] * lam_dot[i] * integral_e[i] - b_dot[i] * integral_sgn[i]
            for i in range(m)
        ]
    )
    return as_vector(u), w_hat, e, e, sgn_e, c_dot, k_dot, b_dot, lam_dot


@dataclass(frozen=True)
class SelfTuningLaws:
    """The constants of :func:`gain_rate` per gain ("K", "beta", "Lambda"), from
    :class:`~drake_osprey.scenario.tuning.SelfTuningParameters`."""

    gamma: dict  # gain -> gamma (0: not adapted)
    power: dict  # gain -> 1 (|e_i|) or 2 (e_i^2)
    bounds: dict  # gain -> (lower, upper)
    dead_zone: float
    sigma: float

    @staticmethod
    def from_parameters(p) -> SelfTuningLaws:
        """The laws of ``controller.self_tuning`` (SelfTuningParameters); adapt: false
        sets every gamma to 0 (frozen gains)."""
        gamma = {"K": p.gamma_K, "beta": p.gamma_beta, "Lambda": p.gamma_Lambda}
        if not p.adapt:
            gamma = dict.fromkeys(gamma, 0.0)
        return SelfTuningLaws(
            gamma=gamma,
            power={"K": 2, "beta": 1, "Lambda": 2},
            bounds={
                "K": tuple(p.K_bounds),
                "beta": tuple(p.beta_bounds),
                "Lambda": tuple(p.Lambda_bounds),
            },
            dead_zone=p.dead_zone,
            sigma=p.sigma if p.adapt else 0.0,
        )

    def rate(self, name: str, gain, e_i):
        """g_dot of gain ``name`` (:func:`gain_rate`)."""
        lower, upper = self.bounds[name]
        sigma = self.sigma if self.gamma[name] != 0.0 else 0.0
        return gain_rate(
            gain, e_i, self.gamma[name], self.power[name], self.dead_zone, sigma, lower, upper
        )
