"""The reference input u_m(t) of eq. (53) as a general piecewise schedule.

Each channel is a sum of segments offset + amplitude sin(frequency t + phase) on
start <= t < end (:class:`~drake_osprey.scenario.ReferenceSchedule`). A witness function
at every switching time makes the integrator end a step there, so no step straddles a jump.

Ports: output ``reference_command`` (u_m, m). Stateless.
"""

from __future__ import annotations

from pydrake.systems.framework import LeafSystem_

from drake_osprey.equations import reference_command
from drake_osprey.scenario import ReferenceSchedule
from drake_osprey.systems.template import Port, define_system
from drake_osprey.systems.witnesses import (
    GuardCounter,
    make_switch_witnesses,
    pending_after,
    time_as_float,
)

__all__ = ["ReferenceCommand", "ReferenceCommand_"]


PORTS = (
    Port(
        "output",
        "reference_command",
        "m",
        "input units of the reference model",
        "u_m(t) of eq. (53)",
    ),
)


@define_system("ReferenceCommand_", PORTS)
def ReferenceCommand_(T):
    class Impl(LeafSystem_[T]):
        """Eq. (53): piecewise u_m(t), with one witness per switching time."""

        def _construct(self, schedule: ReferenceSchedule, converter=None):
            """The piecewise reference command of ``schedule``.

            Args:
                schedule: per channel, the segments of eq. (53) (start and end times in s,
                    constant, step and sinusoid terms, frequencies in rad/s).
            """
            LeafSystem_[T].__init__(self, converter=converter)
            m = len(schedule.channels)
            self._schedule = schedule
            self._times = schedule.switching_times()
            self._output = self.DeclareVectorOutputPort(
                "reference_command", m, self._calc, {self.time_ticket()}
            )
            self._counter = GuardCounter()
            self._witnesses = make_switch_witnesses(self, self._counter, self._times, T)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._schedule, converter=converter)

        @property
        def schedule(self) -> ReferenceSchedule:
            """The piecewise schedule of eq. (53) the block evaluates."""
            return self._schedule

        @property
        def switching_times(self) -> tuple[float, ...]:
            """Every finite segment boundary of the schedule, sorted [s]: the witnesses' times."""
            return self._times

        @property
        def guard_evaluations(self) -> int:
            """Calls of the witness guards so far (a diagnostic)."""
            return self._counter.guard_evaluations

        def get_reference_command_output_port(self):
            """u_m(t), the reference command of eq. (53): m entries [input units of the reference
            model].
            """
            return self._output

        def DoGetWitnessFunctions(self, context):
            """Drake override: the witnesses of the switching times still ahead of the context's
            time [s].
            """
            return pending_after(self._times, self._witnesses, time_as_float(context))

        def _calc(self, context, output):
            output.SetFromVector(reference_command(self._schedule, context.get_time()))

    return Impl


ReferenceCommand = ReferenceCommand_[None]
# TemplateSystem does not keep the decorated function's docstring
ReferenceCommand_.__doc__ = """The reference command u_m(t) of eq. (53) for a scalar type T (float,
AutoDiffXd, Expression): ``ReferenceCommand_[T](schedule)``; ``ReferenceCommand`` is the float one.
"""
