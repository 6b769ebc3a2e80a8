"""The reference model of eq. (3)-(4) as a Drake LeafSystem.

xdot_m = A_m x_m + B_m u_m, y_m = C x_m, with A_m Hurwitz (checked when the scenario is
built). The default state is the parameters' x_m(0).

Ports: input ``reference_command`` (u_m, m); outputs ``reference_output`` (y_m, m) and
``reference_state`` (x_m, n).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector_, LeafSystem_

from drake_osprey.equations import reference_model_derivatives
from drake_osprey.scalar import as_vector
from drake_osprey.scenario import ReferenceModelParameters
from drake_osprey.systems.layout import HasStateLayout, reference_model_layout
from drake_osprey.systems.template import Port, define_system

__all__ = ["ReferenceModel", "ReferenceModel_"]


PORTS = (
    Port(
        "input",
        "reference_command",
        "m",
        "input units of the reference model",
        "u_m of eq. (53)",
    ),
    Port("output", "reference_output", "m", "output units", "y_m = C x_m of eq. (4)"),
    Port("output", "reference_state", "n", "state units", "x_m of eq. (3)"),
)


@define_system("ReferenceModel_", PORTS)
def ReferenceModel_(T):
    class Impl(LeafSystem_[T], HasStateLayout):
        """Eq. (3)-(4): the stable linear model the aircraft output must follow."""

        def _construct(self, parameters: ReferenceModelParameters, C, converter=None):
            """The reference model x_m' = A_m x_m + B_m u_m, y_m = C x_m.

            Args:
                parameters: A_m (n x n, Hurwitz) and B_m (n x m), [1/s] and [state units/s
                    per input unit].
                C: the plant's output matrix, m x n [output units per state unit].
            """
            LeafSystem_[T].__init__(self, converter=converter)
            C = np.array(C, dtype=float)
            if C.ndim != 2:
                raise ValueError(f"C: must be an m x n matrix, got shape {C.shape}")
            m, n = C.shape
            self._layout = reference_model_layout(n)
            self._parameters = parameters
            self._A_m = parameters.A_m_matrix
            self._B_m = parameters.B_m_matrix
            self._C = C
            self._x0 = parameters.initial_state_vector(n)
            self._command = self.DeclareVectorInputPort("reference_command", m)
            # the model value is the default state (a Python SetDefaultState override is
            # not called by Drake)
            index = self.DeclareContinuousState(BasicVector_[T](self._x0))
            self._output = self.DeclareVectorOutputPort(
                "reference_output", m, self._calc_output, {self.xc_ticket()}
            )
            self._state = self.DeclareStateOutputPort("reference_state", index)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._parameters, other._C, converter=converter)

        def get_reference_command_input_port(self):
            """u_m, the reference command of eq. (53): m entries [input units of the reference
            model].
            """
            return self._command

        def get_reference_output_port(self):
            """y_m = C x_m of eq. (4): m entries [output units]."""
            return self._output

        def get_reference_state_output_port(self):
            """x_m, the reference model's state of eq. (3): n entries [state units]."""
            return self._state

        def _calc_output(self, context, output):
            x_m = context.get_continuous_state_vector().CopyToVector()
            output.SetFromVector(as_vector(self._C @ x_m))

        def DoCalcTimeDerivatives(self, context, derivatives):
            x_m = context.get_continuous_state_vector().CopyToVector()
            u_m = self._command.Eval(context)
            derivatives.get_mutable_vector().SetFromVector(
                reference_model_derivatives(self._A_m, self._B_m, x_m, u_m)
            )

    return Impl


ReferenceModel = ReferenceModel_[None]
# TemplateSystem does not keep the decorated function's docstring
ReferenceModel_.__doc__ = """The reference model of eq. (3)-(4) for a scalar type T (float,
AutoDiffXd, Expression): ``ReferenceModel_[T](parameters, C)``; ``ReferenceModel`` is the float
one.
"""
