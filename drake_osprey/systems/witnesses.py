"""Witness functions and latches shared by the hybrid blocks and the fused loop.

Each witness carries a no-op *unrestricted update* event that succeeds. Drake asks a
system for its witness functions again only after such an update, so a block that stops
offering a witness once it can no longer trigger (a switch already passed, a gust already
over) really stops its guard from being evaluated (a publish event does not make Drake
ask again). Every guard counts its calls (``guard_evaluations``), a cheap
diagnostic for the benchmark and for tests of the pruning.

A guard that finds no accuracy in the context raises one line naming the fix: with an
error-controlled integrator Drake cannot isolate a witness without it, and its own
message does not say what to call.
"""

from __future__ import annotations

import bisect

from pydrake.systems.framework import (
    EventStatus,
    LeafSystem_,
    UnrestrictedUpdateEvent_,
    WitnessFunctionDirection,
)

from drake_osprey.equations import gust_end_guard, gust_onset_guard
from drake_osprey.scalar import as_vector
from drake_osprey.systems.template import define_system

__all__ = [
    "GustWitnesses",
    "GustWitnesses_",
    "InitialValueLatch",
    "InitialValueLatch_",
    "GuardCounter",
    "SwitchingTimeWitnesses",
    "SwitchingTimeWitnesses_",
    "as_float",
    "time_as_float",
]

#: the message of a guard evaluated in a context without accuracy
NO_ACCURACY = (
    "the context has no accuracy, so Drake cannot isolate the switching times: call "
    "drake_osprey.configure_simulator(simulator, loop) (or "
    "simulator.get_mutable_context().SetAccuracy(accuracy)) before AdvanceTo"
)


def _re_ask(context, event, state):
    """No-op unrestricted update: makes Drake ask for the pending witnesses again."""
    return EventStatus.Succeeded()


def _open_window(context, state):
    """No-op periodic unrestricted update: a switching window opens, ask again."""
    return EventStatus.Succeeded()


def as_float(value) -> float:
    """A float, AutoDiffXd or constant Expression as a float (used only to pick witnesses)."""
    for attr in ("value", "Evaluate"):
        if hasattr(value, attr):
            return float(getattr(value, attr)())
    return float(value)


def time_as_float(context) -> float:
    """The context time as a float for any scalar type."""
    return as_float(context.get_time())


class GuardCounter:
    """Wraps guards so each call is counted and a missing context accuracy is named.
    (A plain attribute, not context state: a diagnostic, summed over every context.)"""

    def __init__(self):
        self.guard_evaluations = 0
        self.other_calls = 0  # witness queries and no-op events (Python callbacks too)

    @property
    def python_calls(self) -> int:
        """Every Python callback counted: guards, witness queries, no-op events."""
        return self.guard_evaluations + self.other_calls

    def counted(self, function):
        """``function`` with each call counted in ``other_calls``."""

        def call(*args):
            self.other_calls += 1
            return function(*args)

        return call

    def guarded(self, guard):
        """``guard(context)`` with each call counted in ``guard_evaluations``; raises
        RuntimeError (:data:`NO_ACCURACY`) when the context has no accuracy."""

        def wrapped(context):
            self.guard_evaluations += 1
            if context.get_accuracy() is None:
                raise RuntimeError(NO_ACCURACY)
            return guard(context)

        return wrapped


def _witness(system, counter, name, guard, T):
    return system.MakeWitnessFunction(
        name,
        WitnessFunctionDirection.kNegativeThenNonNegative,
        counter.guarded(guard),
        UnrestrictedUpdateEvent_[T](counter.counted(_re_ask)),
    )


def make_switch_witnesses(system, counter, times, T):
    """One witness per switching time t_k (guard t - t_k, negative then non-negative)."""

    def guard(t_switch):
        return lambda context: context.get_time() - t_switch

    return [_witness(system, counter, f"u_m switch at t = {t:g} s", guard(t), T) for t in times]


def pending_after(times, witnesses, t: float):
    """The witnesses whose switching time is still ahead of ``t`` (times sorted; all in s).

    Offering just the next one is not enough: Drake 1.51 then missed the isolation of
    later switches, so all pending ones are offered.
    """
    return witnesses[bisect.bisect_right(times, t) :]


def make_gust_witnesses(system, counter, gust, distance, T):
    """The gust's onset (t = t1) and end (d_g = 2H) witnesses; ``distance(context)`` reads
    d_g from the context."""
    onset = _witness(
        system, counter, "gust onset (t = t1)", lambda c: gust_onset_guard(gust, c.get_time()), T
    )
    end = _witness(
        system, counter, "gust end (d_g = 2H)", lambda c: gust_end_guard(gust, distance(c)), T
    )
    return onset, end


def pending_gust_witnesses(gust, t: float, distance: float, onset, end):
    """The gust witnesses that can still trigger at time ``t`` [s] and penetrated distance
    ``distance`` (d_g, the unit of H): the onset before t1, the end while d_g < 2H (once d_g
    has reached 2H the gust is over for good: its rate is then zero)."""
    if not gust.enabled:
        return []
    witnesses = [onset] if t < gust.onset_time else []
    if distance < 2.0 * gust.gust_length:
        witnesses.append(end)
    return witnesses


#: a switching time's witness is offered from t_k - SWITCH_WINDOW on (s); a no-op
#: unrestricted update at that time makes Drake ask for the witnesses again
SWITCH_WINDOW = 0.1
#: period of those one-shot updates (s): far beyond any run, so each fires once
_ONCE = 1e12


def windowed(times, witnesses, t: float, window: float = SWITCH_WINDOW):
    """The witnesses whose switching time t_k is ahead of ``t`` but no further than
    ``window``: t < t_k <= t + window (times sorted; t, t_k and window in s). Outside
    these windows no switching guard is evaluated at all (a Python call per guard and step
    otherwise)."""
    slack = 1e-12 * (1.0 + abs(t))
    start = bisect.bisect_right(times, t)
    stop = bisect.bisect_right(times, t + window + slack)
    return witnesses[start:stop]


@define_system("SwitchingTimeWitnesses_")
def SwitchingTimeWitnesses_(T):
    class Impl(LeafSystem_[T]):
        """One witness function per switching time t_k (guard t - t_k), no ports.

        Each witness is offered only in the window (t_k - SWITCH_WINDOW, t_k]
        (:func:`windowed`); a one-shot no-op unrestricted update at t_k - SWITCH_WINDOW
        makes Drake ask for the witnesses when a window opens, and the witness's own
        no-op update when it has fired."""

        def _construct(self, times, converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            self._counter = GuardCounter()
            self._times = tuple(sorted(float(t) for t in times))
            self._witnesses = make_switch_witnesses(self, self._counter, self._times, T)
            for t_switch in self._times:
                if t_switch - SWITCH_WINDOW > 0.0:
                    self.DeclarePeriodicUnrestrictedUpdateEvent(
                        _ONCE, t_switch - SWITCH_WINDOW, self._counter.counted(_open_window)
                    )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._times, converter=converter)

        @property
        def guard_evaluations(self) -> int:
            """Calls of the witness guards so far (a diagnostic)."""
            return self._counter.guard_evaluations

        @property
        def python_calls(self) -> int:
            """Python callbacks so far: guards, witness queries, no-op events."""
            return self._counter.python_calls

        def DoGetWitnessFunctions(self, context):
            """Drake override: the witnesses whose switching time t_k [s] lies in
            (t, t + SWITCH_WINDOW] at the context time t (:func:`windowed`)."""
            self._counter.other_calls += 1
            return windowed(self._times, self._witnesses, time_as_float(context))

    return Impl


SwitchingTimeWitnesses = SwitchingTimeWitnesses_[None]
SwitchingTimeWitnesses_.__doc__ = """One witness per switching time t_k [s] of the reference
command, for a scalar type T (float, AutoDiffXd, Expression):
``SwitchingTimeWitnesses_[T](times)``; ``SwitchingTimeWitnesses`` is the float one.
"""


@define_system("GustWitnesses_")
def GustWitnesses_(T):
    class Impl(LeafSystem_[T]):
        """The gust's witnesses (onset t = t1, end d_g = 2H) on a ``state`` input of which
        entry ``distance_index`` is d_g (the fused loop's raw state).

        With ``lazy_end`` set (only by a simulation whose per-step monitor watches d_g,
        :class:`~drake_osprey.loop.limits.GustEndWatch`), the end witness is offered only
        once ``armed``: its guard is then not evaluated on the steps far from the end (two
        Python calls per step otherwise). Default: offered whenever d_g < 2H."""

        def _construct(self, gust, size: int, distance_index: int, converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            self._counter = GuardCounter()
            self._args = (gust, size, distance_index)
            self._gust = gust
            self._state = self.DeclareVectorInputPort("state", size)
            self._index = distance_index
            self._onset, self._end = make_gust_witnesses(
                self, self._counter, gust, self._distance, T
            )
            # lazy end witness (set by the simulation that watches d_g, see
            # drake_osprey.loop.limits.GustEndWatch): offered only once armed
            self.lazy_end = False
            self.armed = False

        @property
        def gust(self):
            """The gust parameters (eq. 51: onset, length H, amplitude) it locates."""
            return self._gust

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, *other._args, converter=converter)

        @property
        def guard_evaluations(self) -> int:
            """Calls of the witness guards so far (a diagnostic)."""
            return self._counter.guard_evaluations

        @property
        def python_calls(self) -> int:
            """Python callbacks so far: guards, witness queries, no-op events."""
            return self._counter.python_calls

        def _distance(self, context):
            return self._state.Eval(context)[self._index]

        def DoGetWitnessFunctions(self, context):
            """Drake override: the gust witnesses still to fire (onset at t1 [s], end at
            d_g = 2H; :func:`pending_gust_witnesses`), none when the gust is disabled."""
            self._counter.other_calls += 1
            if not self._gust.enabled:
                return []
            pending = pending_gust_witnesses(
                self._gust,
                time_as_float(context),
                as_float(self._distance(context)),
                self._onset,
                self._end,
            )
            if self.lazy_end and not self.armed:
                return [w for w in pending if w is not self._end]
            return pending

    return Impl


GustWitnesses = GustWitnesses_[None]
GustWitnesses_.__doc__ = """The gust's onset (t = t1 [s]) and end (d_g = 2H) witnesses on a
state input, for a scalar type T (float, AutoDiffXd, Expression):
``GustWitnesses_[T](gust, size, distance_index)``; ``GustWitnesses`` is the float one.
"""


@define_system("InitialValueLatch_")
def InitialValueLatch_(T):
    class Impl(LeafSystem_[T]):
        """Holds the value of its input at ``Simulator.Initialize()`` (an initialization
        event), e.g. e(0) = y(0) - y_m(0) of eq. (24) or a drawn x(0).

        Drake applies all initialization unrestricted updates before the discrete ones, each
        group computed from the context before it: ``first=True`` latches in the first
        group (a drawn x(0)), so a default latch (e(0)) sees what it latched.

        Ports: inputs ``plus`` and ``minus`` (size each; ``minus`` may stay unconnected,
        then zero); output ``value`` = plus - minus at initialization. The output depends
        only on the discrete state, so it is cached between events and has no direct
        feedthrough.
        """

        def _construct(self, size: int, first: bool = False, converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            self._size = size
            self._first = bool(first)
            self._plus = self.DeclareVectorInputPort("plus", size)
            self._minus = self.DeclareVectorInputPort("minus", size)
            self._index = self.DeclareDiscreteState(size)
            self.DeclareStateOutputPort("value", self._index)
            if first:
                self.DeclareInitializationUnrestrictedUpdateEvent(self._capture_first)
            else:
                self.DeclareInitializationDiscreteUpdateEvent(self._capture)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._size, other._first, converter=converter)

        @property
        def python_calls(self) -> int:
            """0: its events run in ``Initialize``, its output is a C++ state port, so
            it makes no Python callback while the simulator advances."""
            return 0

        def get_value(self, context):
            """The latched value (this system's context)."""
            return context.get_discrete_state(self._index).CopyToVector()

        def _value(self, context):
            value = self._plus.Eval(context)
            if self._minus.HasValue(context):
                value = value - self._minus.Eval(context)
            return as_vector(value)

        def _capture(self, context, discrete_state):
            discrete_state.get_mutable_vector(self._index).SetFromVector(self._value(context))

        def _capture_first(self, context, state):
            value = self._value(context)
            state.get_mutable_discrete_state().get_mutable_vector(self._index).SetFromVector(value)
            return EventStatus.Succeeded()

    return Impl


InitialValueLatch = InitialValueLatch_[None]
InitialValueLatch_.__doc__ = """Holds plus - minus of its inputs at ``Simulator.Initialize()``
(e.g. e(0) or a drawn x(0)), for a scalar type T (float, AutoDiffXd, Expression):
``InitialValueLatch_[T](size, first=False)``; ``InitialValueLatch`` is the float one.
"""
