"""The robust optimal controller of eq. (23)-(25) in discrete time, as a Drake LeafSystem.

At every sample t_k = k / f_s it reads y(t_k) and y_m(t_k), computes eq. (23)-(24) with
the integrals it holds, then advances them by forward Euler,

    int e        <- int e + h e_k,          h = 1 / f_s,
    int Sgn(e)   <- int Sgn(e) + h Sgn(e_k),

and holds u_k until t_{k+1} (a zero-order hold: u is discrete state, so the output is piecewise
constant and has no direct feedthrough). e(0) = y(0) - y_m(0) is captured by an initialization
event, which also sets u = 0 (the output before the first sample; the first sample, at t = 0,
writes u_0). h is also the block's numeric parameter ``sample_period`` (default 1 / f_s;
Drake's event period is fixed at construction, so change both together: the compiled engine
sets both from the scenario, so that one generated code serves every f_s of a sweep). The error
against the continuous controller is first order in h (forward Euler and the hold's mean delay
of h / 2; ``tests/test_imperfections_blocks.py``).

Ports: inputs ``output`` (y, m), ``reference_output`` (y_m, m); outputs ``control`` (u),
``w_hat`` and ``tracking_error`` (e_k as sampled), each m. Discrete state:
:func:`~drake_osprey.systems.layout.discrete_controller_layout`.
"""

from __future__ import annotations

from pydrake.systems.framework import EventStatus, LeafSystem_

from drake_osprey.equations import robust_controller
from drake_osprey.scalar import as_vector
from drake_osprey.scenario import ControllerParameters, Weights
from drake_osprey.systems.controller_ports import (
    CONTROLLER_INPUTS,
    CONTROLLER_OUTPUTS,
    ControllerPorts,
    SampledController,
    checked_D,
)
from drake_osprey.systems.layout import discrete_controller_layout
from drake_osprey.systems.template import define_system

__all__ = ["DiscreteRobustController", "DiscreteRobustController_"]


PORTS = (*CONTROLLER_INPUTS, *CONTROLLER_OUTPUTS)


@define_system("DiscreteRobustController_", PORTS)
def DiscreteRobustController_(T):
    class Impl(LeafSystem_[T], ControllerPorts, SampledController):
        """Eq. (23)-(24) sampled at ``sample_rate`` (Hz), integrals by forward Euler."""

        def _construct(
            self,
            D,
            controller: ControllerParameters,
            weights: Weights,
            sample_rate: float,
            converter=None,
        ):
            """Eq. (23)-(24) sampled at ``sample_rate``, with a zero-order hold on u.

            Args:
                D: D of Lemma 1, m x m diagonal with entries +-1 [dimensionless].
                controller: K, beta, Lambda and the sign mode, as for RobustOptimalController.
                weights: Q and R of eq. (11)-(12); the controller uses R^-1.
                sample_rate: f_s [Hz]; the sample period h = 1 / f_s [s].
            """
            LeafSystem_[T].__init__(self, converter=converter)
            D = checked_D(D)
            m = D.shape[0]
            sample_rate = self._declare_sampling(sample_rate, T)
            self._args = (D, controller, weights, sample_rate)
            self._declare_robust(D, controller, weights, discrete_controller_layout(m))
            self._declare_gain_parameters(T)
            group = self.DeclareDiscreteState(self._layout.size)
            self._declare_held_outputs(group, ("control", "w_hat", "tracking_error"), m)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, *other._args, converter=converter)

        def _write(self, c, z, e0, integral_e, integral_sgn, y, y_m, discrete_state, advance, h):
            u, w_hat, e, de, dsgn = robust_controller(c, y, y_m, integral_e, integral_sgn, e0)
            view = self._layout.view(z)
            view.control[:] = u if advance else 0.0 * u  # no command before the first sample
            view.w_hat[:] = w_hat
            view.tracking_error[:] = e
            view.initial_error[:] = e0
            if advance:  # forward Euler over [t_k, t_k + h)
                view.integral_e[:] = integral_e + h * de
                view.integral_sgn_e[:] = integral_sgn + h * dsgn
            else:
                view.integral_e[:] = integral_e
                view.integral_sgn_e[:] = integral_sgn
            discrete_state.get_mutable_vector().SetFromVector(as_vector(z))

        def _initialize(self, context, discrete_state):
            """e(0) = y(0) - y_m(0), zero integrals, u = 0: the controller's output before its
            first sample (the periodic update at t = 0 writes u_0 of eq. 23), so that a delay
            behind it holds 0, not u_0, until u_0 is due."""
            y, y_m = self._y.Eval(context), self._y_m.Eval(context)
            z = context.get_discrete_state_vector().CopyToVector()
            zero = 0.0 * (y - y_m)
            c = self._matrices(context)
            self._write(c, z, y - y_m, zero, zero, y, y_m, discrete_state, False, self._h)
            return EventStatus.Succeeded()

        def _sample(self, context, discrete_state):
            z = context.get_discrete_state_vector().CopyToVector()
            view = self._layout.view(z.copy())
            self._write(
                self._matrices(context),
                z,
                view.initial_error,
                view.integral_e,
                view.integral_sgn_e,
                self._y.Eval(context),
                self._y_m.Eval(context),
                discrete_state,
                True,
                self._step(context),
            )
            return EventStatus.Succeeded()

    return Impl


DiscreteRobustController = DiscreteRobustController_[None]
# TemplateSystem does not keep the decorated function's docstring
DiscreteRobustController_.__doc__ = """The robust optimal controller of eq. (23)-(25) sampled
at f_s (Hz), integrals by forward Euler, u held (zero-order hold), for a scalar type T
(float, AutoDiffXd, Expression); ``DiscreteRobustController`` is the float one."""
