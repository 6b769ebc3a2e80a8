"""A delay of n whole samples in a loop with a sampled controller, as a LeafSystem.

The block holds a buffer b of n samples (each m entries) as discrete state, updated
periodically at t_k = k h, h = 1 / f_s, at the same instants as the discrete-time
controller:

    b <- [b_2, ..., b_n, input(t_k)],      output = b_1 (held until t_(k+1)).

Drake evaluates every update of an instant from the state before it, so inside the loop the
block delays by exactly n samples (the sampled controller's u_k, written at t_k, reaches
the plant on [t_(k+n), t_(k+n+1)); on the measurement path, the controller's read at t_k
sees y(t_(k-n))). Drake's ``DiscreteTimeDelay(h, n)`` keeps n + 1 entries, which behind a
controller updating at the same instants adds one sample; fed by a continuous signal on its
own, this block is a sample-and-hold followed by n - 1 samples of delay. The buffer starts
filled with ``initial_value`` (the signal before t = 0: 0 for u, y(0) for y).
Ports: input ``signal`` (m), output ``delayed`` (m); no direct feedthrough.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector_, EventStatus, LeafSystem_

from drake_osprey.scalar import as_vector
from drake_osprey.systems.template import Port, define_system

__all__ = ["SampledDelay", "SampledDelay_"]

PORTS = (
    Port(
        "input",
        "signal",
        "m",
        "the signal's units",
        "the sampled controller's u or the y it reads",
    ),
    Port("output", "delayed", "m", "the signal's units", "the signal n samples earlier, held"),
)


@define_system("SampledDelay_", PORTS)
def SampledDelay_(T):
    class Impl(LeafSystem_[T]):
        """n whole samples of delay at ``sample_rate`` (Hz) on every channel."""

        def _construct(self, sample_rate: float, samples: int, initial_value, converter=None):
            """n = ``samples`` samples of delay at ``sample_rate``.

            Args:
                sample_rate: f_s (Hz), the sampled controller's rate.
                samples: n, the delay in whole samples (>= 1).
                initial_value: the signal before t = 0 (m entries, the signal's units);
                    the buffer starts filled with it.
            """
            LeafSystem_[T].__init__(self, converter=converter)
            sample_rate = float(sample_rate)
            if not (math.isfinite(sample_rate) and sample_rate > 0):
                raise ValueError(f"sample_rate: must be positive and finite, got {sample_rate}")
            if int(samples) != samples or samples < 1:
                raise ValueError(f"samples: must be a whole number >= 1, got {samples}")
            samples = int(samples)
            before = np.array(initial_value, dtype=float).reshape(-1)
            m = before.size
            self._args = (sample_rate, samples, tuple(before))
            self._m, self._n = m, samples
            self._u = self.DeclareVectorInputPort("signal", m)
            group = self.DeclareDiscreteState(BasicVector_[T](as_vector(np.tile(before, samples))))
            self.DeclarePeriodicDiscreteUpdateEvent(1.0 / sample_rate, 0.0, self._shift)
            self.DeclareVectorOutputPort(
                "delayed", m, self._calc, {self.discrete_state_ticket(group)}
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, *other._args, converter=converter)

        @property
        def samples(self) -> int:
            """n, the delay in whole samples."""
            return self._n

        def _calc(self, context, output):
            buffer = context.get_discrete_state_vector().CopyToVector()
            output.SetFromVector(as_vector(buffer[: self._m]))

        def _shift(self, context, discrete_state):
            buffer = context.get_discrete_state_vector().CopyToVector()
            shifted = np.concatenate([buffer[self._m :], self._u.Eval(context)])
            discrete_state.get_mutable_vector().SetFromVector(as_vector(shifted))
            return EventStatus.Succeeded()

    return Impl


SampledDelay = SampledDelay_[None]
# TemplateSystem does not keep the decorated function's docstring
SampledDelay_.__doc__ = """n whole samples of delay at f_s (Hz) in a loop whose sampled
controller updates at the same instants, for a scalar type T (float, AutoDiffXd, Expression);
``SampledDelay`` is the float one."""
