"""The model-based baseline: an LQR tracking controller with integral action.

Designed on the nominal linear model (A, B of eq. 1; f(x) and the gust are disturbances
to it, as to the robust controller) augmented with the integral of the tracking error,

    d/dt [x; z] = [A 0; C 0] [x; z] + [B; 0] u,   z = int (y - y_m) dt,

by Drake's ``LinearQuadraticRegulator`` with Q = blkdiag(state_weight I, integral_weight I)
and R = input_weight I (:class:`~drake_osprey.scenario.imperfections.LqrWeights`). States
that A does not feed back and C does not read (zero columns of both: pitch angle and bank
angle of the Osprey) are left out of the design and get zero gain: with them, the
augmented pair is not stabilizable (z_q - theta has derivative -q_m, whatever u does).
u = -K_x x - K_z z. It reads the plant state x (the loop's ``state`` output); the robust
controllers stay output feedback.

Ports: inputs ``output`` (y), ``reference_output`` (y_m), ``state`` (x) [, ``initial_error``,
accepted and unused, so the block has the robust controller's ports]; outputs ``control``
(u), ``w_hat`` (zeros: no estimator) and ``tracking_error`` (e). Continuous state:
:func:`~drake_osprey.systems.layout.lqr_layout`, [int e].

:class:`DiscreteLqrController` is the same law sampled at f_s (``controller.sample_rate``),
discretised like the robust discrete-time controller
(:mod:`drake_osprey.systems.discrete_controller`): at t_k = k / f_s it reads x(t_k), y(t_k),
y_m(t_k), sets u_k = -K_x x_k - K_z z_k and holds it until t_{k+1} (zero-order hold), then
advances z_{k+1} = z_k + h e_k (forward Euler, h = 1 / f_s). The gains are the continuous
design's (no discrete-time re-design: the same controller put on a flight computer, as for
the robust one). Same ports; discrete state
:func:`~drake_osprey.systems.layout.discrete_lqr_layout`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydrake.systems.framework import EventStatus, LeafSystem_

from drake_osprey.scalar import as_vector
from drake_osprey.scenario import AircraftModel
from drake_osprey.scenario.imperfections import LqrWeights
from drake_osprey.systems.controller_ports import (
    CONTROLLER_INPUTS,
    CONTROLLER_OUTPUTS,
    ControllerPorts,
    SampledController,
    checked_lqr_gains,
)
from drake_osprey.systems.layout import discrete_lqr_layout, lqr_layout
from drake_osprey.systems.template import Port, define_system

__all__ = [
    "DiscreteLqrController",
    "DiscreteLqrController_",
    "LqrController",
    "LqrController_",
    "LqrDesign",
    "LqrPorts",
    "lqr_design",
]


class LqrDesign(NamedTuple):
    """K_x (m x n, zero columns for the states left out), K_z (m x m), and the design
    problem (A_aug, B_aug, Q, R) on the kept states, its ARE solution S, the kept indices."""

    K_x: np.ndarray
    K_z: np.ndarray
    A_aug: np.ndarray
    B_aug: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    S: np.ndarray
    kept: tuple[int, ...]


def lqr_design(model: AircraftModel, weights: LqrWeights) -> LqrDesign:
    """The LQR gain of the module docstring, from Drake's ``LinearQuadraticRegulator``."""
    A, B, C = model.A_matrix, model.B_matrix, model.C_matrix
    n, m = model.n, model.m
    kept = tuple(j for j in range(n) if np.any(A[:, j] != 0) or np.any(C[:, j] != 0))
    k = len(kept)
    Ak, Bk, Ck = A[np.ix_(kept, kept)], B[list(kept), :], C[:, list(kept)]
    A_aug = np.block([[Ak, np.zeros((k, m))], [Ck, np.zeros((m, m))]])
    B_aug = np.vstack([Bk, np.zeros((m, m))])
    Q = np.diag([weights.state_weight] * k + [weights.integral_weight] * m)
    R = weights.input_weight * np.eye(m)
    # imported here: pydrake.systems.controllers pulls in multibody, a slow import that a
    # run without the LQR baseline does not need
    from pydrake.systems.controllers import LinearQuadraticRegulator

    try:
        K, S = LinearQuadraticRegulator(A_aug, B_aug, Q, R)
    except RuntimeError as error:  # Drake's Riccati solver: a one-line error naming lqr
        detail = " ".join(str(error).split())
        raise ValueError(
            f"lqr: the Riccati equation has no stabilizing solution ({detail})"
        ) from None
    K_x = np.zeros((m, n))
    K_x[:, list(kept)] = K[:, :k]
    return LqrDesign(K_x, K[:, k:], A_aug, B_aug, Q, R, S, kept)


class LqrPorts(ControllerPorts):
    """What the two LQR controllers share: their gains and their inputs ``output`` (y),
    ``reference_output`` (y_m), ``state`` (x) [and ``initial_error``, accepted and unused]."""

    def _declare_lqr(self, K_x, K_z, layout, initial_error_input: bool) -> int:
        """Keeps the checked gains and ``layout``, declares the inputs; returns m."""
        m, n = K_x.shape
        self._K_x, self._K_z = K_x, K_z
        self._declare_measurements(m, layout)
        self._x = self.DeclareVectorInputPort("state", n)
        if initial_error_input:
            self.DeclareVectorInputPort("initial_error", m)
        return m

    def get_state_input_port(self):
        """x, the plant's state: n entries [state units]."""
        return self._x

    def _law(self, context, integral_e):
        """u = -K_x x - K_z int e at the context's x (input units)."""
        return -(self._K_x @ self._x.Eval(context)) - self._K_z @ integral_e


PORTS = (
    *CONTROLLER_INPUTS,
    Port("input", "state", "n", "state units", "x, the plant's state"),
    Port(
        "input",
        "initial_error",
        "m",
        "output units",
        "e(0), accepted and unused",
        "initial_error_input",
    ),
    *CONTROLLER_OUTPUTS,
)


@define_system("LqrController_", PORTS)
def LqrController_(T):
    class Impl(LeafSystem_[T], LqrPorts):
        """u = -K_x x - K_z int e (module docstring)."""

        def _construct(self, K_x, K_z, initial_error_input: bool = False, converter=None):
            """The LQR baseline u = -K_x x - K_z int e (gains from :func:`lqr_design`).

            Args:
                K_x: the state gain, m x n [input units per state unit].
                K_z: the integral gain, m x m [input units per output unit and s].
                initial_error_input: when True, an input port ``initial_error`` (m entries [output
                    units]), accepted and unused, so the block has the robust controller's ports.
            """
            LeafSystem_[T].__init__(self, converter=converter)
            K_x, K_z = checked_lqr_gains(K_x, K_z)
            self._args = (K_x, K_z, bool(initial_error_input))
            m = self._declare_lqr(K_x, K_z, lqr_layout(K_x.shape[0]), initial_error_input)
            self.DeclareContinuousState(self._layout.size)
            self.DeclareVectorOutputPort(
                "control", m, self._calc_u, {self.xc_ticket(), self._x.ticket()}
            )
            self._declare_zero_w_hat(m)
            self.DeclareVectorOutputPort(
                "tracking_error", m, self._calc_e, {self.all_input_ports_ticket()}
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, *other._args, converter=converter)

        def _calc_u(self, context, output):
            z = context.get_continuous_state_vector().CopyToVector()
            output.SetFromVector(as_vector(self._law(context, z)))

        def DoCalcTimeDerivatives(self, context, derivatives):
            self._set_rates(derivatives, integral_e=self._tracking_error(context))

    return Impl


LqrController = LqrController_[None]
# TemplateSystem does not keep the decorated function's docstring
LqrController_.__doc__ = """The LQR baseline with integral action, u = -K_x x - K_z int e, for a
scalar type T (float, AutoDiffXd, Expression); ``LqrController`` is the float one."""


@define_system("DiscreteLqrController_", PORTS)
def DiscreteLqrController_(T):
    class Impl(LeafSystem_[T], LqrPorts, SampledController):
        """u_k = -K_x x_k - K_z z_k held over [t_k, t_{k+1}), z by forward Euler, at
        ``sample_rate`` (Hz) (module docstring)."""

        def _construct(
            self, K_x, K_z, sample_rate: float, initial_error_input: bool = False, converter=None
        ):
            """The LQR baseline sampled at ``sample_rate``, with a zero-order hold on u.

            Args:
                K_x: the state gain, m x n [input units per state unit].
                K_z: the integral gain, m x m [input units per output unit and s].
                sample_rate: f_s [Hz]; z advances by forward Euler with h = 1 / f_s [s].
                initial_error_input: when True, an input port ``initial_error`` (m entries [output
                    units]), accepted and unused.
            """
            LeafSystem_[T].__init__(self, converter=converter)
            K_x, K_z = checked_lqr_gains(K_x, K_z)
            sample_rate = self._declare_sampling(sample_rate, T)
            self._args = (K_x, K_z, sample_rate, bool(initial_error_input))
            layout = discrete_lqr_layout(K_x.shape[0])
            m = self._declare_lqr(K_x, K_z, layout, initial_error_input)
            group = self.DeclareDiscreteState(layout.size)
            self._declare_held_outputs(group, ("control", "tracking_error"), m)
            self._declare_zero_w_hat(m)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, *other._args, converter=converter)

        def _write(self, context, discrete_state, advance: bool):
            z = context.get_discrete_state_vector().CopyToVector()
            view = self._layout.view(z)
            e = self._tracking_error(context)
            integral = view.integral_e.copy() if advance else 0.0 * e
            u = self._law(context, integral)
            view.control[:] = u if advance else 0.0 * u  # no command before the first sample
            view.tracking_error[:] = e
            view.integral_e[:] = integral + self._step(context) * e if advance else integral
            discrete_state.get_mutable_vector().SetFromVector(as_vector(z))
            return EventStatus.Succeeded()

        def _initialize(self, context, discrete_state):
            """z = 0 and u = 0 before the first sample (the periodic update at t = 0 writes
            u_0 = -K_x x(0)), so that a delay behind the controller holds 0 until u_0 is due."""
            return self._write(context, discrete_state, advance=False)

        def _sample(self, context, discrete_state):
            return self._write(context, discrete_state, advance=True)

    return Impl


DiscreteLqrController = DiscreteLqrController_[None]
# TemplateSystem does not keep the decorated function's docstring
DiscreteLqrController_.__doc__ = """The LQR baseline sampled at f_s (Hz): u_k = -K_x x_k - K_z z_k
held, z by forward Euler, for a scalar type T (float, AutoDiffXd, Expression);
``DiscreteLqrController`` is the float one."""
