"""A first-order actuator with rate limits, as a Drake LeafSystem.

u_a' = clip((u_c - u_a) / tau, -rate, rate) per channel, u_a(0) = 0 (at rest); tau (s) is
the lag, rate (units/s, inf: none) the rate limit. Both are the block's numeric parameter
[tau, rate_1..rate_m] (default: the constructor's), so that the compiled engine runs every
magnitude of a sweep with one generated code; which channels are rate limited (a finite
rate) is fixed at construction. Ports: input ``command`` (u_c, m),
output ``actuated`` (u_a, m). Continuous state:
:func:`~drake_osprey.systems.layout.actuator_layout`.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector_, LeafSystem_

from drake_osprey.scalar import as_vector, clip
from drake_osprey.systems.layout import HasStateLayout, actuator_layout
from drake_osprey.systems.template import Port, define_system

__all__ = ["Actuator", "Actuator_"]


PORTS = (
    Port("input", "command", "m", "input units", "u_c, the commanded input"),
    Port("output", "actuated", "m", "input units", "u_a, the actuator's output"),
)


@define_system("Actuator_", PORTS)
def Actuator_(T):
    class Impl(LeafSystem_[T], HasStateLayout):
        """u_a' = clip((u_c - u_a) / tau, -rate, rate)."""

        def _construct(self, time_constant: float, rate_limit, converter=None):
            """A first-order lag with rate limits on each of m channels, at rest at t = 0.

            Args:
                time_constant: tau [s], positive.
                rate_limit: the largest |du_a/dt| per channel, m entries [input units per s]; inf:
                    none. Its size sets m.
            """
            LeafSystem_[T].__init__(self, converter=converter)
            tau = float(time_constant)
            rate = np.array(rate_limit, dtype=float).reshape(-1)
            if not (math.isfinite(tau) and tau > 0):
                raise ValueError(f"time_constant: must be positive and finite, got {tau}")
            if rate.size == 0 or np.any(~(rate > 0)):
                raise ValueError(f"rate_limit: must be positive (inf: none), got {rate.tolist()}")
            m = rate.size
            self._args = (tau, tuple(rate))
            self._tau, self._rate = tau, rate
            self._limited = [bool(math.isfinite(r)) for r in rate]
            self._parameter = self.DeclareNumericParameter(
                BasicVector_[T](np.concatenate([[tau], rate]))
            )
            self._layout = actuator_layout(m)
            self._u_c = self.DeclareVectorInputPort("command", m)
            self.DeclareContinuousState(self._layout.size)
            self.DeclareVectorOutputPort(
                "actuated",
                m,
                lambda context, out: out.SetFromVector(
                    context.get_continuous_state_vector().CopyToVector()
                ),
                {self.xc_ticket()},
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, *other._args, converter=converter)

        def DoCalcTimeDerivatives(self, context, derivatives):
            u_a = context.get_continuous_state_vector().CopyToVector()
            u_c = self._u_c.Eval(context)
            parameter = context.get_numeric_parameter(self._parameter).CopyToVector()
            tau = parameter[0]
            rates = []
            for i in range(len(u_a)):
                v = (u_c[i] - u_a[i]) / tau
                r = parameter[1 + i]
                if self._limited[i]:
                    v = clip(v, r)
                rates.append(v)
            derivatives.get_mutable_vector().SetFromVector(as_vector(rates))

    return Impl


Actuator = Actuator_[None]
# TemplateSystem does not keep the decorated function's docstring
Actuator_.__doc__ = """A first-order actuator with a rate limit for a scalar type T (float,
AutoDiffXd, Expression): u_a' = clip((u_c - u_a) / tau, -rate, rate), tau in s, rate in
input units per s; ``Actuator`` is the float one."""
