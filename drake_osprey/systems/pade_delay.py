"""A first-order Pade approximation of a transport delay T, per channel, as a LeafSystem.

G(s) = (1 - s T / 2) / (1 + s T / 2): x' = -(2 / T) x + u, y = (4 / T) x - u, with
x(0) = (T / 2) u_before, the steady state of a signal that was u_before before t = 0.
Ports: input ``signal`` (m), output ``delayed`` (m); state x (m,
:func:`~drake_osprey.systems.layout.pade_delay_layout`). For the continuous-time controller
with ``imperfections.delay_model: pade`` (the default is a true transport delay,
:class:`~drake_osprey.systems.transport_delay.TransportDelay`; a discrete-time loop delays
by whole samples, :class:`~drake_osprey.systems.sampled_delay.SampledDelay`). T is the
block's numeric parameter ``delay`` (default: the constructor's; x(0) uses the constructor's),
so that the compiled engine runs every delay of a sweep with one generated code.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector_, LeafSystem_

from drake_osprey.scalar import as_vector
from drake_osprey.systems.layout import HasStateLayout, pade_delay_layout
from drake_osprey.systems.template import Port, define_system

__all__ = ["PadeDelay", "PadeDelay_"]


PORTS = (
    Port("input", "signal", "m", "the signal's unit", "the signal to delay"),
    Port("output", "delayed", "m", "the signal's unit", "it delayed by about T"),
)


@define_system("PadeDelay_", PORTS)
def PadeDelay_(T):
    class Impl(LeafSystem_[T], HasStateLayout):
        """(1 - s T/2) / (1 + s T/2) on every channel."""

        def _construct(self, delay: float, initial_value, converter=None):
            """The first-order Pade approximation of a delay T on each of m channels.

            Args:
                delay: T [s], positive.
                initial_value: the signal before t = 0, m entries (its size sets m) [the signal's
                    unit]; x(0) is the steady state for it.
            """
            LeafSystem_[T].__init__(self, converter=converter)
            delay = float(delay)
            if not (math.isfinite(delay) and delay > 0):
                raise ValueError(f"delay: must be positive and finite, got {delay}")
            before = np.array(initial_value, dtype=float).reshape(-1)
            m = before.size
            self._layout = pade_delay_layout(m)
            self._args = (delay, tuple(before))
            self._T = delay
            self._delay = self.DeclareNumericParameter(BasicVector_[T]([delay]))
            self._u = self.DeclareVectorInputPort("signal", m)
            self.DeclareContinuousState(BasicVector_[T](as_vector(0.5 * delay * before)))
            self.DeclareVectorOutputPort(
                "delayed",
                m,
                self._calc,
                {self.xc_ticket(), self.all_input_ports_ticket(), self.all_parameters_ticket()},
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, *other._args, converter=converter)

        def _seconds(self, context):
            """T (s): the numeric parameter ``delay`` of ``context``."""
            return context.get_numeric_parameter(self._delay).GetAtIndex(0)

        def _calc(self, context, output):
            x = context.get_continuous_state_vector().CopyToVector()
            T_delay = self._seconds(context)
            output.SetFromVector(as_vector((4.0 / T_delay) * x - self._u.Eval(context)))

        def DoCalcTimeDerivatives(self, context, derivatives):
            x = context.get_continuous_state_vector().CopyToVector()
            u = self._u.Eval(context)
            T_delay = self._seconds(context)
            derivatives.get_mutable_vector().SetFromVector(as_vector(-(2.0 / T_delay) * x + u))

    return Impl


PadeDelay = PadeDelay_[None]
# TemplateSystem does not keep the decorated function's docstring
PadeDelay_.__doc__ = """A first-order Pade approximation (1 - s T/2) / (1 + s T/2) of a transport
delay of T seconds on every channel, for a scalar type T (float, AutoDiffXd, Expression);
``PadeDelay`` is the float one."""
