"""A true transport delay: output(t) = input(t - T), as a LeafSystem with a history buffer.

Drake has no continuous-time transport delay (``DiscreteTimeDelay`` delays whole periods of
a sampled signal), so this block keeps the input's history in an abstract state: a per-step
unrestricted update records (t_n, input(t_n)) at the start of every integrator step, and
the output interpolates the recorded points by the cubic Lagrange polynomial through the
four nearest (third order, the order of the project's default RK3 integrator). A periodic
no-op publish every T seconds makes the integrator end a step at every multiple of T, so no
step is longer than T (the point t - T a step needs is always recorded) and the jump at
t = T, where the input's first value arrives, falls on a step boundary. Before t = T the
output is ``initial_value``, the signal before t = 0. Points older than t - T are dropped
as the run goes, so the buffer stays a few entries long.

The delay T (s) is fixed at construction (it sets the publish period). Ports: input
``signal`` (m), output ``delayed`` (m), no direct feedthrough. For the continuous-time loop;
a sampled loop delays by whole samples
(:class:`~drake_osprey.systems.sampled_delay.SampledDelay`), and
:class:`~drake_osprey.systems.pade_delay.PadeDelay` is the first-order approximation
(``imperfections.delay_model: pade``). The compiled engine runs the same rule on its own
history (:mod:`drake_osprey.engine.delay_parts`): it cuts the block out of the Diagram it
translates and records the signal at more points per step (its steps are longer).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem_

from drake_osprey.systems.template import Port, define_system

__all__ = ["DelayHistory", "TransportDelay", "TransportDelay_"]

PORTS = (
    Port("input", "signal", "m", "the signal's units", "the signal to delay"),
    Port(
        "output",
        "delayed",
        "m",
        "the signal's units",
        "input(t - T); before t = T the initial value",
    ),
)

#: points of the interpolating polynomial (cubic)
INTERPOLATION_POINTS = 4


@dataclass(frozen=True)
class DelayHistory:
    """Recorded (t, input(t)) of a :class:`TransportDelay`: times (k,) in s, values (k, m)."""

    times: np.ndarray
    values: np.ndarray

    def __deepcopy__(self, memo) -> DelayHistory:
        """Itself: a history is never changed in place (Drake copies abstract state often)."""
        return self

    @staticmethod
    def empty(m: int) -> DelayHistory:
        """No point recorded yet."""
        return DelayHistory(np.zeros(0), np.zeros((0, m)))

    def recorded(self, t: float, value: np.ndarray, keep_after: float) -> DelayHistory:
        """This history with (t, value) appended (t in s; replacing a point at the same t)
        and the points before ``keep_after`` (s) dropped, except the INTERPOLATION_POINTS - 1 just
        before it that an interpolation at ``keep_after`` still needs."""
        times, values = self.times, self.values
        if times.size and times[-1] >= t:
            keep = times < t
            times, values = times[keep], values[keep]
        times = np.append(times, t)
        values = np.vstack([values, value])
        first = max(0, int(np.searchsorted(times, keep_after)) - (INTERPOLATION_POINTS - 1))
        return DelayHistory(times[first:], values[first:])

    def at(self, s: float, before: np.ndarray) -> np.ndarray:
        """The signal at time s (s): ``before`` for s < 0 or with nothing recorded, else the
        cubic through the four recorded points nearest s."""
        times = self.times
        if s < 0.0 or times.size == 0:
            return before
        k = times.size
        if k == 1:
            return self.values[0]
        i = int(times.searchsorted(s))  # times[i - 1] < s <= times[i]
        count = min(INTERPOLATION_POINTS, k)
        start = min(max(0, i - count // 2), k - count)
        nodes = times[start : start + count].tolist()
        weights = []
        for j, node in enumerate(nodes):  # Lagrange basis polynomials at s
            weight = 1.0
            for q, other in enumerate(nodes):
                if q != j:
                    weight *= (s - other) / (node - other)
            weights.append(weight)
        return np.dot(weights, self.values[start : start + count])


@define_system("TransportDelay_", PORTS)
def TransportDelay_(T):
    class Impl(LeafSystem_[T]):
        """output(t) = input(t - T) on every channel, from a recorded history."""

        def _construct(self, delay: float, initial_value, converter=None):
            """A delay of ``delay`` seconds.

            Args:
                delay: T (s), positive and finite.
                initial_value: the signal before t = 0 (m entries, the signal's units), the
                    output until t = T.
            """
            LeafSystem_[T].__init__(self, converter=converter)
            delay = float(delay)
            if not (math.isfinite(delay) and delay > 0):
                raise ValueError(f"delay: must be positive and finite, got {delay}")
            before = np.array(initial_value, dtype=float).reshape(-1)
            m = before.size
            self._args = (delay, tuple(before))
            self._T, self._before = delay, before
            self._u = self.DeclareVectorInputPort("signal", m)
            self._history = self.DeclareAbstractState(AbstractValue.Make(DelayHistory.empty(m)))
            self.DeclarePerStepUnrestrictedUpdateEvent(self._record)
            self.DeclarePeriodicPublishEvent(delay, 0.0, self._step_end)
            self.DeclareVectorOutputPort(
                "delayed",
                m,
                self._calc,
                {self.time_ticket(), self.abstract_state_ticket(self._history)},
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, *other._args, converter=converter)

        @property
        def delay(self) -> float:
            """T (s)."""
            return self._T

        @property
        def initial_value(self) -> np.ndarray:
            """The signal before t = 0 (the output until t = T), a copy."""
            return self._before.copy()

        def _calc(self, context, output):
            history = context.get_abstract_state(self._history).get_value()
            s = float(context.get_time()) - self._T
            output.SetFromVector(history.at(s, self._before))

        def _record(self, context, state):
            t = float(context.get_time())
            value = np.array(self._u.Eval(context), dtype=float)
            history = context.get_abstract_state(self._history).get_value()
            state.get_mutable_abstract_state(self._history).set_value(
                history.recorded(t, value, t - self._T)
            )
            return EventStatus.Succeeded()

        def _step_end(self, context):
            """Nothing: the event only makes a step end at every multiple of T."""
            return EventStatus.Succeeded()

    return Impl


TransportDelay = TransportDelay_[None]
# TemplateSystem does not keep the decorated function's docstring
TransportDelay_.__doc__ = """A true transport delay output(t) = input(t - T) (T in s) on every
channel, from a history recorded at every integrator step and interpolated by a cubic, for a
scalar type T (float; the history is numeric); ``TransportDelay`` is the float one."""
