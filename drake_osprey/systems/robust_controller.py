"""The robust optimal controller of eq. (23)-(25) as a Drake LeafSystem.

u = -D w_hat - D R^-1 e,  w_hat = K [e - e(0) + Lambda int e] + beta int Sgn(e),
with e = y - y_m. It needs only D (Lemma 1), R, K, beta and Lambda; never A, B, f or x.
The ``robust`` variant drops -D R^-1 e (the baseline of Table 4). Sgn is the exact signum
of eq. (24) or a boundary layer tanh(e / eps) (``ControllerParameters.sign``).

Ports: inputs ``output`` (y, m) and ``reference_output`` (y_m, m); outputs ``control``
(u, m), ``w_hat`` (m) and ``tracking_error`` (e, m).
Continuous state: :func:`~drake_osprey.systems.layout.controller_layout`, [int e, int Sgn(e),
e(0)] (3m); e(0) has zero derivative and is captured from the inputs by an initialization
event, so ``Simulator.Initialize()`` sets it. With ``initial_error_input=True`` e(0) is an
input ``initial_error`` instead (state [int e, int Sgn(e)]): for a loop whose x(0) is only
known after other initialization events (a drawn x(0)), where a latch captures it.
"""

from __future__ import annotations

from pydrake.systems.framework import LeafSystem_

from drake_osprey.equations import ControllerMatrices, robust_controller
from drake_osprey.scenario import ControllerParameters, Weights
from drake_osprey.systems.controller_ports import (
    CONTROLLER_INPUTS,
    CONTROLLER_OUTPUTS,
    INITIAL_ERROR_INPUT,
    ControllerPorts,
    checked_D,
)
from drake_osprey.systems.layout import controller_layout
from drake_osprey.systems.template import define_system

__all__ = ["RobustOptimalController", "RobustOptimalController_"]


PORTS = (*CONTROLLER_INPUTS, INITIAL_ERROR_INPUT, *CONTROLLER_OUTPUTS)


@define_system("RobustOptimalController_", PORTS)
def RobustOptimalController_(T):
    class Impl(LeafSystem_[T], ControllerPorts):
        """Eq. (23)-(24): output feedback with the uncertainty estimator w_hat."""

        def _construct(
            self,
            D,
            controller: ControllerParameters,
            weights: Weights,
            initial_error_input: bool = False,
            converter=None,
        ):
            """The robust optimal controller of eq. (23)-(24); it knows only D, R and the gains.

            Args:
                D: D of Lemma 1 (C B = S D U), m x m diagonal with entries +-1 [dimensionless].
                controller: K, beta, Lambda (m x m positive diagonal; K in input units per output
                    unit, beta in input units per s, Lambda in 1/s), the sign mode and its eps.
                weights: Q and R of eq. (11)-(12); the controller uses R^-1.
                initial_error_input: when True, e(0) comes from an input port ``initial_error``
                    (m entries [output units]) instead of being captured at initialization.
            """
            LeafSystem_[T].__init__(self, converter=converter)
            D = checked_D(D)
            m = D.shape[0]
            self._args = (D, controller, weights, bool(initial_error_input))
            layout = controller_layout(m, with_initial_error=not initial_error_input)
            self._declare_robust(D, controller, weights, layout)
            self._declare_gain_parameters(T)
            self.DeclareContinuousState(layout.size)
            self._declare_estimator_outputs(m)
            self._declare_initial_error(m, initial_error_input)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, *other._args, converter=converter)

        @property
        def matrices(self) -> ControllerMatrices:
            """What the controller may know (D of Lemma 1, R^-1, K, beta, Lambda; not A, B, f),
            computed once at construction.
            """
            return self._c

        def _evaluate(self, context):
            z = self._layout.view(context.get_continuous_state_vector().CopyToVector())
            return robust_controller(
                self._matrices(context),
                self._y.Eval(context),
                self._y_m.Eval(context),
                z.integral_e,
                z.integral_sgn_e,
                self._initial_error(context, z),
            )

        def DoCalcTimeDerivatives(self, context, derivatives):
            _, _, _, de, dsgn = self._evaluate(context)
            self._set_rates(derivatives, integral_e=de, integral_sgn_e=dsgn)

    return Impl


RobustOptimalController = RobustOptimalController_[None]
# TemplateSystem does not keep the decorated function's docstring
RobustOptimalController_.__doc__ = """The robust optimal controller of eq. (23)-(25) for a scalar
type T (float, AutoDiffXd, Expression): ``RobustOptimalController_[T](D, controller, weights,
initial_error_input=False)``, D = diag(+-1) of Lemma 1; ``RobustOptimalController`` is the float
one.
"""
