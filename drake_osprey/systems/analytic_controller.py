"""The analytic optimal controller of eq. (9) with eq. (19), as a Drake LeafSystem.

u* = -D (w + R^-1 e) with w of eq. (8) computed from the true model (A, B, f, Lemma 1's
S D U of CB) and the full state. Eq. (8) has u on both sides through D (U - I) u; with
u = u* it is solved exactly, since U - I is strictly upper triangular (see
:func:`drake_osprey.equations.analytic_controller`). This is the reference the robust
controller converges to (Theorem 2); it can also drive the plant.

``lemma1``: Lemma 1's (S, D, U) of C B (``scenario.lemma1``); factorised here when omitted.
``model_parameters``: the matrices that follow the model's A and B are a numeric parameter
of the block, not constants (a loop whose plant draws A and B per run: the generated code
then reads them per run, as it reads the plant's).

Ports: inputs ``state`` (x, n), ``reference_state`` (x_m, n), ``reference_command``
(u_m, m), ``disturbance`` (d, n); outputs ``w`` (m) and ``optimal_control`` (u*, m).
"""

from __future__ import annotations

from pydrake.systems.framework import BasicVector_, LeafSystem_

from drake_osprey.equations import (
    AnalyticMatrices,
    analytic_controller,
    analytic_parameters,
    with_analytic_parameters,
)
from drake_osprey.scenario import AircraftModel, ReferenceModelParameters, Weights
from drake_osprey.systems.template import Port, define_system

__all__ = ["AnalyticOptimalController", "AnalyticOptimalController_"]


PORTS = (
    Port("input", "state", "n", "state units", "x, the plant's state"),
    Port("input", "reference_state", "n", "state units", "x_m of eq. (3)"),
    Port(
        "input",
        "reference_command",
        "m",
        "input units of the reference model",
        "u_m of eq. (53)",
    ),
    Port("input", "disturbance", "n", "state units/s", "d of eq. (1)"),
    Port("output", "w", "m", "input units", "w of eq. (8)"),
    Port("output", "optimal_control", "m", "input units", "u* of eq. (9)"),
)


@define_system("AnalyticOptimalController_", PORTS)
def AnalyticOptimalController_(T):
    class Impl(LeafSystem_[T]):
        """Eq. (8), (9), (19): the full-knowledge optimal controller."""

        def _construct(
            self,
            model: AircraftModel,
            reference: ReferenceModelParameters,
            weights: Weights,
            lemma1=None,
            model_parameters: bool = False,
            converter=None,
        ):
            """The full-knowledge optimal controller u* of eq. (9), w of eq. (8) solved exactly.

            Args:
                model: the aircraft model (A, B, C, f of eq. 50): this block knows the model.
                reference: the reference model (A_m, B_m of eq. 3).
                weights: Q and R of eq. (11)-(12).
                lemma1: Lemma 1's factors (S, D, U) of C B; None: computed from ``model``.
                model_parameters: the matrices of eq. (8) that depend on A and B
                    (:data:`~drake_osprey.equations.MODEL_DEPENDENT`) are a numeric
                    parameter (default False: constants).
            """
            LeafSystem_[T].__init__(self, converter=converter)
            n, m = model.n, model.m
            self._model = model
            self._a = AnalyticMatrices.from_parameters(model, reference, weights, lemma1)
            self._args = (
                model,
                reference,
                weights,
                (self._a.S, self._a.D, self._a.U),
                bool(model_parameters),
            )
            self._parameter = None
            if model_parameters:
                self._parameter = self.DeclareNumericParameter(
                    BasicVector_[T](analytic_parameters(self._a))
                )
            self._x = self.DeclareVectorInputPort("state", n)
            self._x_m = self.DeclareVectorInputPort("reference_state", n)
            self._u_m = self.DeclareVectorInputPort("reference_command", m)
            self._d = self.DeclareVectorInputPort("disturbance", n)
            depends = {self.all_input_ports_ticket()}
            self._w = self.DeclareVectorOutputPort("w", m, self._calc_w, depends)
            self._u_star = self.DeclareVectorOutputPort(
                "optimal_control", m, self._calc_u_star, depends
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, *other._args, converter=converter)

        @property
        def matrices(self) -> AnalyticMatrices:
            """The matrices of eq. (8), (9), (19) (Lemma 1's S, D, U of C B and the Riccati
            solution), computed once at construction.
            """
            return self._a

        def get_state_input_port(self):
            """x, the plant's state: n entries [state units]."""
            return self._x

        def get_reference_state_input_port(self):
            """x_m, the reference model's state of eq. (3): n entries [state units]."""
            return self._x_m

        def get_reference_command_input_port(self):
            """u_m, the reference command of eq. (53): m entries [input units of the reference
            model].
            """
            return self._u_m

        def get_disturbance_input_port(self):
            """d, the time-dependent disturbance of eq. (1): n entries [state units/s]."""
            return self._d

        def get_w_output_port(self):
            """w of eq. (8), the term the robust controller's w_hat estimates: m entries [input
            units, as D^-1 u].
            """
            return self._w

        def get_optimal_control_output_port(self):
            """u* = -D (w + R^-1 e) of eq. (9): m entries [input units; the paper states none]."""
            return self._u_star

        def _evaluate(self, context):
            a = self._a
            if self._parameter is not None:
                values = context.get_numeric_parameter(self._parameter).CopyToVector()
                a = with_analytic_parameters(a, values)
            return analytic_controller(
                a,
                self._model,
                self._x.Eval(context),
                self._x_m.Eval(context),
                self._u_m.Eval(context),
                self._d.Eval(context),
            )

        def _calc_w(self, context, output):
            output.SetFromVector(self._evaluate(context)[0])

        def _calc_u_star(self, context, output):
            output.SetFromVector(self._evaluate(context)[1])

    return Impl


AnalyticOptimalController = AnalyticOptimalController_[None]
# TemplateSystem does not keep the decorated function's docstring
AnalyticOptimalController_.__doc__ = """The analytic optimal controller of eq. (8), (9), (19) for a
scalar type T (float, AutoDiffXd, Expression): ``AnalyticOptimalController_[T](model, reference,
weights, lemma1=None)``; ``AnalyticOptimalController`` is the float one.
"""
