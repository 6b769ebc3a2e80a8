"""The aircraft plant of eq. (1)-(2) as a Drake LeafSystem.

xdot = A x + f1(x) + B u + d,  y = C x, where f1 is the state-dependent disturbance of
eq. (50) and d the time-dependent one (the gust of eq. 51, fed to the ``disturbance``
input). Any n > m aircraft model (:class:`~drake_osprey.scenario.AircraftModel`) plugs in.

Ports: inputs ``control`` (u, m) and ``disturbance`` (d, n); outputs ``output`` (y = C x, m)
and ``state`` (x, n). The default state is ``initial_state``, so a default context starts
at x(0). With ``initial_state_input=True`` the plant also has an input ``initial_state``
(n) and copies it into x at ``Simulator.Initialize()`` (an initialization event): a
random x(0) from a ``RandomSource`` that ``SetRandomContext`` draws, as Drake's
``MonteCarloSimulation`` needs. A and B are the block's numeric parameters ``A`` (n x n,
row-major) and ``B`` (n x m, row-major), default the model's: the compiled engine runs every
draw of a parametric-uncertainty study with one generated code.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector_, EventStatus, LeafSystem_

from drake_osprey.equations import plant_derivatives
from drake_osprey.scalar import as_vector
from drake_osprey.scenario import AircraftModel
from drake_osprey.systems.layout import HasStateLayout, plant_layout
from drake_osprey.systems.template import Port, define_system

__all__ = ["AircraftPlant", "AircraftPlant_"]

PORTS = (
    Port("input", "control", "m", "input units", "u, the control of eq. (1)"),
    Port("input", "disturbance", "n", "state units/s", "d, added to xdot (the gust, eq. 51)"),
    Port(
        "input",
        "initial_state",
        "n",
        "state units",
        "x(0), copied into x at initialization",
        "initial_state_input",
    ),
    Port("output", "output", "m", "output units (rad/s, m/s)", "y = C x of eq. (2)"),
    Port("output", "state", "n", "state units", "x of eq. (1), ``model.state_names``"),
)


@define_system("AircraftPlant_", PORTS)
def AircraftPlant_(T):
    class Impl(LeafSystem_[T], HasStateLayout):
        """Eq. (1)-(2): the linear aircraft model plus additive disturbances."""

        def _construct(
            self,
            model: AircraftModel,
            initial_state=None,
            initial_state_input: bool = False,
            converter=None,
        ):
            """The plant of ``model`` (any n > m).

            Args:
                model: the aircraft model (A, B, C, the disturbance terms of eq. 50).
                initial_state: x(0), n entries [state units]; None: zeros. The default
                    state of the block's context.
                initial_state_input: when True, an input port ``initial_state`` (n entries
                    [state units]) copied into x at ``Simulator.Initialize()``.
            """
            LeafSystem_[T].__init__(self, converter=converter)
            self._model = model
            self._initial_state_input = bool(initial_state_input)
            n, m = model.n, model.m
            self._layout = plant_layout(model)
            self._A = model.A_matrix
            self._B = model.B_matrix
            self._C = model.C_matrix
            x0 = np.zeros(n) if initial_state is None else np.asarray(initial_state, float)
            if x0.shape != (n,):
                raise ValueError(f"initial_state: must have {n} entries, got shape {x0.shape}")
            self._initial_state = x0
            self._A_parameter = self.DeclareNumericParameter(BasicVector_[T](self._A.reshape(-1)))
            self._B_parameter = self.DeclareNumericParameter(BasicVector_[T](self._B.reshape(-1)))
            self._control = self.DeclareVectorInputPort("control", m)
            self._disturbance = self.DeclareVectorInputPort("disturbance", n)
            # the model value is the default state (a Python SetDefaultState override is
            # not called by Drake)
            index = self.DeclareContinuousState(BasicVector_[T](self._initial_state))
            self._output = self.DeclareVectorOutputPort(
                "output", m, self._calc_output, {self.xc_ticket()}
            )
            self._state = self.DeclareStateOutputPort("state", index)
            self._x0_input = None
            if self._initial_state_input:
                self._x0_input = self.DeclareVectorInputPort("initial_state", n)
                self.DeclareInitializationUnrestrictedUpdateEvent(self._copy_initial_state)

        def _construct_copy(self, other, converter=None):
            Impl._construct(
                self,
                other._model,
                other._initial_state,
                other._initial_state_input,
                converter=converter,
            )

        @property
        def model(self) -> AircraftModel:
            """The aircraft model (A, B, C, f1 of eq. 50) this plant simulates."""
            return self._model

        def get_control_input_port(self):
            """u, the control of eq. (1): m entries [input units; the paper states none]."""
            return self._control

        def get_disturbance_input_port(self):
            """d, the time-dependent disturbance added to xdot in eq. (1) (the gust of eq. 51): n
            entries [state units/s].
            """
            return self._disturbance

        def get_output_port_y(self):
            """y = C x, the measured output of eq. (2): m entries [output units: rad/s or m/s for
            the paper's model].
            """
            return self._output

        def get_state_output_port(self):
            """x, the aircraft state of eq. (1): n entries [state units, ``model.state_names``]."""
            return self._state

        def get_initial_state_input_port(self):
            """x(0), copied into x at initialization (only with ``initial_state_input``): n entries
            [state units]. Raises RuntimeError when the plant has no such input.
            """
            if self._x0_input is None:
                raise RuntimeError("initial_state: this plant has no initial_state input")
            return self._x0_input

        def _copy_initial_state(self, context, state):
            value = self._x0_input.Eval(context)
            state.get_mutable_continuous_state().SetFromVector(value)
            return EventStatus.Succeeded()

        def set_initial_state(self, context, x0):
            """Sets x in ``context`` (this system's context) to ``x0``: n entries [state units]."""
            context.SetContinuousState(np.asarray(x0, dtype=float))

        def _calc_output(self, context, output):
            x = context.get_continuous_state_vector().CopyToVector()
            output.SetFromVector(as_vector(self._C @ x))

        def DoCalcTimeDerivatives(self, context, derivatives):
            x = context.get_continuous_state_vector().CopyToVector()
            u = self._control.Eval(context)
            d = self._disturbance.Eval(context)
            n, m = self._model.n, self._model.m
            A = context.get_numeric_parameter(self._A_parameter).CopyToVector().reshape(n, n)
            B = context.get_numeric_parameter(self._B_parameter).CopyToVector().reshape(n, m)
            derivatives.get_mutable_vector().SetFromVector(
                plant_derivatives(A, B, self._model, x, u, d)
            )

    return Impl


AircraftPlant = AircraftPlant_[None]
# TemplateSystem does not keep the decorated function's docstring
AircraftPlant_.__doc__ = """The aircraft plant of eq. (1)-(2) for a scalar type T (float,
AutoDiffXd, Expression): ``AircraftPlant_[T](model, initial_state=None,
initial_state_input=False)``; ``AircraftPlant`` is the float one.
"""
