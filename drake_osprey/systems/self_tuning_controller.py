"""The robust optimal controller of eq. (23)-(24) with self-tuning diagonal gains.

The paper's gains (eq. 54) come from a self-tuning add-on (refs. [3], [4], not in our
copy); here K = diag(k), beta = diag(b) and Lambda = diag(l) are continuous states adapted
from the tracking error by :func:`drake_osprey.equations.gain_rate` (growth with e_i^2 or
|e_i|, dead zone, optional sigma-modification, projection onto bounds), configured by
``controller.self_tuning`` (:class:`~drake_osprey.scenario.tuning.SelfTuningParameters`).
w_hat is eq. (24) plus a correction state c so that w_hat_dot = K (e_dot + Lambda e) +
beta Sgn(e) with the current gains (:func:`~drake_osprey.equations.self_tuning_controller`);
with ``adapt: false`` the gains are frozen and the block is RobustOptimalController.

Ports: the same as :class:`~drake_osprey.systems.robust_controller.RobustOptimalController`
(inputs ``output``, ``reference_output`` [, ``initial_error``]; outputs ``control``,
``w_hat``, ``tracking_error``) plus the output ``gains`` (3m: diag K, diag beta,
diag Lambda). Continuous state:
:func:`~drake_osprey.systems.layout.self_tuning_layout`.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector_, LeafSystem_

from drake_osprey.equations import ControllerMatrices, SelfTuningLaws, self_tuning_controller
from drake_osprey.scalar import as_vector
from drake_osprey.scenario import ControllerParameters, Weights
from drake_osprey.systems.controller_ports import (
    CONTROLLER_INPUTS,
    CONTROLLER_OUTPUTS,
    INITIAL_ERROR_INPUT,
    ControllerPorts,
    checked_D,
)
from drake_osprey.systems.layout import self_tuning_layout
from drake_osprey.systems.template import Port, define_system

__all__ = ["SelfTuningController", "SelfTuningController_"]

GAIN_GROUPS = ("K", "beta", "Lambda")


PORTS = (
    *CONTROLLER_INPUTS,
    INITIAL_ERROR_INPUT,
    *CONTROLLER_OUTPUTS,
    Port("output", "gains", "3m", "K, beta, Lambda units", "[diag K, diag beta, diag Lambda]"),
)


@define_system("SelfTuningController_", PORTS)
def SelfTuningController_(T):
    class Impl(LeafSystem_[T], ControllerPorts):
        """Eq. (23)-(24) with adaptive diagonal gains (module docstring)."""

        def _construct(
            self,
            D,
            controller: ControllerParameters,
            weights: Weights,
            initial_error_input: bool = False,
            converter=None,
        ):
            """Eq. (23)-(24) with the diagonal gains adapted online by ``controller.self_tuning``.

            Args:
                D: D of Lemma 1, m x m diagonal with entries +-1 [dimensionless].
                controller: the initial K, beta, Lambda, the sign mode and ``self_tuning`` (the
                    update laws; must be set).
                weights: Q and R of eq. (11)-(12); the controller uses R^-1.
                initial_error_input: when True, e(0) comes from an input port ``initial_error``
                    (m entries [output units]).
            """
            LeafSystem_[T].__init__(self, converter=converter)
            D = checked_D(D)
            m = D.shape[0]
            if controller.self_tuning is None:
                raise ValueError("controller.self_tuning: must be set for SelfTuningController")
            self._args = (D, controller, weights, bool(initial_error_input))
            layout = self_tuning_layout(m, with_initial_error=not initial_error_input)
            self._declare_robust(D, controller, weights, layout)
            self._laws = SelfTuningLaws.from_parameters(controller.self_tuning)
            initial = np.zeros(layout.size)
            view = layout.view(initial)
            for name in GAIN_GROUPS:
                getattr(view, name)[:] = np.diag(getattr(self._c, name))
            self.DeclareContinuousState(BasicVector_[T](initial))
            self._declare_estimator_outputs(m)
            self._gains = self.DeclareVectorOutputPort(
                "gains", 3 * m, self._calc_gains, {self.xc_ticket()}
            )
            self._declare_initial_error(m, initial_error_input)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, *other._args, converter=converter)

        @property
        def matrices(self) -> ControllerMatrices:
            """D, R^-1 and the initial gains of eq. (23)-(24) (ControllerMatrices)."""
            return self._c

        @property
        def laws(self) -> SelfTuningLaws:
            """The gain update laws (equations.gain_rate) this block integrates."""
            return self._laws

        def get_gains_output_port(self):
            """[diag K, diag beta, diag Lambda], the current gains: 3m entries [K in input
            units per output unit, beta in input units per s, Lambda in 1/s]."""
            return self._gains

        def _evaluate(self, context):
            z = self._layout.view(context.get_continuous_state_vector().CopyToVector())
            return self_tuning_controller(
                self._c,
                self._y.Eval(context),
                self._y_m.Eval(context),
                z.integral_e,
                z.integral_sgn_e,
                self._initial_error(context, z),
                z.correction,
                z.K,
                z.beta,
                z.Lambda,
                self._laws,
            )

        def _calc_gains(self, context, output):
            z = self._layout.view(context.get_continuous_state_vector().CopyToVector())
            output.SetFromVector(as_vector(list(z.K) + list(z.beta) + list(z.Lambda)))

        def DoCalcTimeDerivatives(self, context, derivatives):
            _, _, _, de, dsgn, dc, dk, db, dl = self._evaluate(context)
            self._set_rates(
                derivatives,
                integral_e=de,
                integral_sgn_e=dsgn,
                correction=dc,
                K=dk,
                beta=db,
                Lambda=dl,
            )

    return Impl


SelfTuningController_.__doc__ = """The self-tuning robust optimal controller (eq. 23-24 with
adaptive diagonal gains) for a scalar type T (float, AutoDiffXd, Expression):
``SelfTuningController_[T](D, controller, weights, initial_error_input=False)``;
``SelfTuningController`` is the float one.
"""

SelfTuningController = SelfTuningController_[None]
