"""Symmetric actuator saturation with the limits as a numeric parameter, as a LeafSystem.

y_i = clip(u_i, -L_i, L_i) per channel, no state, direct feedthrough: Drake's
``Saturation(-L, L)``, except that L is the block's numeric parameter ``limit`` (m entries,
input units, default the constructor's) instead of a constant. The compiled engine reads
numeric parameters as run-time inputs of its generated code, so one code serves every
saturation level of a sweep. Drake's own variable-limit ``Saturation`` (limits from input
ports) is not bound in pydrake 1.51, which is why this block exists;
``tests/test_runtime_parameters.py`` checks it against Drake's ``Saturation``.
Ports: input ``command`` (u, m), output ``saturated`` (y, m).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector_, LeafSystem_

from drake_osprey.scalar import as_vector, clip
from drake_osprey.systems.template import Port, define_system

__all__ = ["SymmetricSaturation", "SymmetricSaturation_"]


PORTS = (
    Port("input", "command", "m", "input units", "u, the commanded input"),
    Port("output", "saturated", "m", "input units", "clip(u, -L, L)"),
)


@define_system("SymmetricSaturation_", PORTS)
def SymmetricSaturation_(T):
    class Impl(LeafSystem_[T]):
        """y = clip(u, -L, L), L a numeric parameter (input units)."""

        def _construct(self, limit, converter=None):
            """Saturation at +-L on each of m channels.

            Args:
                limit: L, m positive finite entries [input units]; its size sets m.
            """
            LeafSystem_[T].__init__(self, converter=converter)
            limit = np.array(limit, dtype=float).reshape(-1)
            if limit.size == 0 or np.any(~(limit > 0)) or not np.all(np.isfinite(limit)):
                raise ValueError(f"limit: must be positive and finite, got {limit.tolist()}")
            m = limit.size
            self._args = (tuple(limit),)
            self._limit = self.DeclareNumericParameter(BasicVector_[T](limit))
            self._u = self.DeclareVectorInputPort("command", m)
            self.DeclareVectorOutputPort(
                "saturated",
                m,
                self._calc,
                {self.all_input_ports_ticket(), self.all_parameters_ticket()},
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, *other._args, converter=converter)

        def _calc(self, context, output):
            u = self._u.Eval(context)
            limit = context.get_numeric_parameter(self._limit).CopyToVector()
            output.SetFromVector(as_vector([clip(u[i], limit[i]) for i in range(len(u))]))

    return Impl


SymmetricSaturation = SymmetricSaturation_[None]
# TemplateSystem does not keep the decorated function's docstring
SymmetricSaturation_.__doc__ = """Symmetric saturation y = clip(u, -L, L) with the limits L
(input units) as a numeric parameter, for a scalar type T (float, AutoDiffXd, Expression);
``SymmetricSaturation`` is the float one."""
