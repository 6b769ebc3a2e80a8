"""Every run ends: the wall-clock limit, the minimum step size and Ctrl-C during a run.

:class:`RunLimits` wraps the simulator's monitor (called after every integrator step):
the run stops cleanly, as an integrator failure with its partial result, when its wall time
exceeds ``scenario.wall_clock_limit``, when it has taken ``scenario.max_logged_steps`` steps
(each one logged) or when SIGINT arrives (a second SIGINT raises
``KeyboardInterrupt`` at once), or when the step stays below ``scenario.minimum_step`` for
:data:`COLLAPSED_STEPS` steps (the floor that
:func:`~drake_osprey.loop.simulator.configure_simulator` gives the integrator), so that a
collapsing step is an integrator failure instead of a step that shrinks forever.

:class:`GustEndWatch` (on the default lean fused loop) lets the gust-end witness
(d_g = 2H, eq. 51) be offered only near the end: the monitor, which runs after every step
anyway, reads d_g and stops ``AdvanceTo`` (a termination, not a failure) when d_g could
reach 2H within :data:`GUST_END_LOOKAHEAD`; the caller then arms the witness and resumes
(:meth:`GustEndWatch.resume`). Should a step end at d_g >= 2H while the witness was not yet
armed, that step is undone (time and state set back to the previous step's end) and taken
again with the witness armed, so every step in which a per-step witness would see
d_g - 2H change sign is taken with the witness offered, and ends exactly at d_g = 2H.
"""

from __future__ import annotations

import math
import signal
import threading
import time

import numpy as np
from pydrake.systems.framework import EventStatus

__all__ = ["GUST_END_LOOKAHEAD", "GustEndWatch", "RunLimits", "watch_gust_end"]

#: failure_signal of a run stopped by its wall-clock limit / by SIGINT
WALL_CLOCK = "wall_clock_limit"
INTERRUPTED = "interrupted"
#: failure_signal of a run stopped by the bound of its step log
STEP_LOG = "max_logged_steps"
#: this many consecutive steps shorter than the minimum step are a collapsed step size
#: (Drake's own check misses a NaN error estimate; a few short steps near an event are fine)
COLLAPSED_STEPS = 100
#: the wall-clock limit is read every this many steps (a clock read costs a fraction of a
#: step, and the limit is overshot by at most this many steps)
CLOCK_EVERY = 16

_SUCCEEDED = EventStatus.Succeeded()

#: the gust-end witness is armed when d_g + max(rate, 0) * GUST_END_LOOKAHEAD >= 2H, with
#: the rate of d_g [unit of H per s] from the last two step ends (s; a named choice, not
#: the paper's: 0.25 s is five maximum steps of 0.05 s, long enough that the step which
#: crosses 2H is almost never taken unarmed, and short enough that the guard runs on a few
#: dozen steps only; a step that does cross unarmed is undone and taken again)
GUST_END_LOOKAHEAD = 0.25


def _watchable_types() -> tuple:
    """The leaf types of the lean fused loop whose state the undo restores or that have
    none that changes (exact types: a subclass, e.g. LinearSystem, is not one of them)."""
    from pydrake.systems.primitives import AffineSystem, SymbolicVectorSystem, VectorLogSink

    from drake_osprey.systems.witnesses import (
        GustWitnesses,
        InitialValueLatch,
        SwitchingTimeWitnesses,
    )

    return (
        SymbolicVectorSystem,
        AffineSystem,
        VectorLogSink,
        InitialValueLatch,
        SwitchingTimeWitnesses,
        GustWitnesses,
    )


class GustEndWatch:
    """The per-step watch of d_g for a lazily offered gust-end witness (module docstring).

    ``gust_system``: the loop's :class:`~drake_osprey.systems.witnesses.GustWitnesses`;
    ``index``: where d_g lies in the root continuous state, ``offset`` its z(0) entry
    (d_g = state[index] + offset); ``lookahead`` [s]: default :data:`GUST_END_LOOKAHEAD`
    (read when the watch is made; 0 arms only by undoing the crossing step)."""

    def __init__(self, gust_system, index: int, offset: float, lookahead: float | None = None):
        self.system = gust_system
        self.index = int(index)
        self.offset = float(offset)
        self.two_h = 2.0 * float(gust_system.gust.gust_length)
        self.lookahead = GUST_END_LOOKAHEAD if lookahead is None else float(lookahead)
        gust_system.lazy_end = True
        gust_system.armed = False
        self.pending = None  # None, "arm" or "undo": what resume() has to do
        self.arms = 0  # times the witness was armed (0 or 1)
        self.undone_steps = 0  # steps taken again because they crossed 2H unarmed
        self._done = False  # armed, or the run began beyond 2H: nothing left to watch
        self._previous = None  # (t [s], root continuous state, d_g) at the last step end

    def check(self, root_context, t: float | None = None, x=None) -> bool:
        """Called by the monitor after each step: True when ``AdvanceTo`` must stop so
        that the witness is armed (``pending`` says how). ``t`` [s] and ``x`` (a copy of
        the root continuous state) when the monitor has read them already."""
        if self._done:
            return False
        if t is None:
            t = root_context.get_time()
        if x is None:
            x = root_context.get_continuous_state_vector().CopyToVector()
        d = x.item(self.index) + self.offset  # a Python float: cheaper arithmetic
        two_h = self.two_h
        previous = self._previous
        if d >= two_h:
            if previous is not None and previous[2] < two_h:
                self.pending = "undo"  # this step crossed 2H unarmed: take it again
                return True
            self._done = True  # began at or beyond 2H: no end to locate
            return False
        rate = 0.0
        if previous is not None and t > previous[0]:
            rate = (d - previous[2]) / (t - previous[0])
        self._previous = (t, x, d)
        if rate > 0.0 and d + rate * self.lookahead >= two_h:
            self.pending = "arm"
            return True
        return False

    def resume(self, simulator) -> None:
        """After ``AdvanceTo`` stopped for :attr:`pending`: undoes the last step if it
        crossed 2H, arms the witness and re-initializes the simulator (initialization
        events suppressed, so latched values stay) so that Drake asks for the witnesses
        again; the caller then calls ``AdvanceTo`` again."""
        from pydrake.systems.analysis import InitializeParams

        context = simulator.get_mutable_context()
        if self.pending == "undo":
            t, x, _ = self._previous
            context.SetTime(t)
            context.SetContinuousState(x)
            self.undone_steps += 1
        self.pending = None
        self.system.armed = True
        self._done = True  # armed: the witness itself locates the end from here on
        self.arms += 1
        simulator.Initialize(InitializeParams(suppress_initialization_events=True))


def keep_latest_samples(t) -> np.ndarray:
    """Mask of the logged samples to keep after a resume: a sample logged before an undo
    or a re-initialization at time tau is dropped when a later sample has a time <= its
    own (t in s, in logging order); the result's times strictly increase."""
    t = np.asarray(t, dtype=float)
    if t.size == 0:
        return np.ones(0, dtype=bool)
    later_min = np.minimum.accumulate(t[::-1])[::-1]  # min over samples i..end
    keep = np.ones(t.size, dtype=bool)
    keep[:-1] = t[:-1] < later_min[1:]
    return keep


def watch_gust_end(diagram, loop) -> GustEndWatch | None:
    """A :class:`GustEndWatch` for ``diagram`` when it is the default lean fused loop
    (only the leaf types of :func:`_watchable_types`, one enabled gust, a fixed x(0)), else None
    (the end witness is then offered on every step while d_g < 2H, as before)."""
    from drake_osprey.loop.simulator import _leaves, state_entry_names
    from drake_osprey.systems.witnesses import GustWitnesses

    fused = loop.internals.fused
    if fused is None or fused.initial_state_latch is not None:
        return None
    leaves = list(_leaves(diagram))
    watchable = _watchable_types()
    if any(type(s) not in watchable for s in leaves):
        return None
    gusts = [s for s in leaves if isinstance(s, GustWitnesses)]
    if len(gusts) != 1 or not gusts[0].gust.enabled:
        return None
    _, fused_at = state_entry_names(diagram, loop)
    if len(fused_at) != 1 or diagram.num_continuous_states() != fused_at[0][0].stop:
        return None
    where = fused_at[0][0].start + fused.state_slices["gust"].start
    offset = fused.constant_offset[fused.state_slices["gust"].start]
    return GustEndWatch(gusts[0], where, offset)


class RunLimits:
    """Installs the limits on ``simulator`` (after ``configure_simulator``); use as a
    context manager around ``Initialize``/``AdvanceTo``; ``failure`` is then None or
    (message, signal, time)."""

    def __init__(self, simulator, scenario, monitor=None, watch=None):
        self.simulator = simulator
        self.watch = watch  # a GustEndWatch or None
        # with a watch (the lean fused loop) and a quick divergence test, one read of the
        # root state per step serves both (the state object is kept per context)
        self._shared = None
        self._limit_sq = None  # (divergence bound - max |z(0)|)^2, once z(0) is known
        if watch is not None and getattr(monitor, "quick_core", None) is not None:
            self._shared = (None, None)
        self._arm = EventStatus.ReachedTermination(
            simulator.get_system(), "arming the gust-end witness"
        )
        self.limit = float(scenario.wall_clock_limit)
        self.max_logged_steps = int(scenario.max_logged_steps)
        self.failure = None
        self._inner = monitor
        self._quick = getattr(monitor, "quick", None)
        self._interrupted = False
        self._previous_handler = None
        self._deadline = None
        self.minimum_step = float(scenario.minimum_step)
        self._last_time = -math.inf
        self._tiny_steps = 0
        self._calls = 0
        simulator.set_monitor(self)

    def __call__(self, root_context):
        """The per-step monitor: the divergence test (the inner monitor's ``quick``
        test when it has one, its full test only when that one cannot tell), the
        step-size count and the gust-end watch on every step, the clock every
        :data:`CLOCK_EVERY` steps. Returns a failure, a termination (the watch wants the
        gust-end witness armed: :class:`GustEndWatch`) or success."""
        self._calls += 1
        inner = self._inner
        state = None
        if inner is not None:
            if self._shared is not None and (
                self._limit_sq is not None or inner.offset_peak is not None
            ):
                # the lean loop: the root state is the core's z', read once for the
                # quick divergence test and the gust-end watch. |z'|_2 + max|z(0)| <=
                # bound implies max|z| <= bound: a sufficient test, one dot product
                # (NaN and overflow fail it, then the full test decides)
                context, vector = self._shared
                if context is not root_context:  # Drake's state object, kept per context
                    vector = root_context.get_continuous_state_vector()
                    self._shared = (root_context, vector)
                state = vector.CopyToVector()
                if self._limit_sq is None:
                    margin = inner.bound - inner.offset_peak
                    self._limit_sq = margin * margin if margin > 0.0 else -1.0
                fine = state.dot(state) <= self._limit_sq
            else:
                fine = self._quick is not None and self._quick(root_context)
            if not fine:
                status = inner(root_context)
                if status.severity() == EventStatus.Severity.kFailed:
                    return status
        now = root_context.get_time()
        if now - self._last_time < self.minimum_step:
            self._tiny_steps += 1
        else:
            self._tiny_steps = 0
        self._last_time = now
        if (
            self._calls % CLOCK_EVERY
            and not self._interrupted
            and self._tiny_steps < COLLAPSED_STEPS
        ):
            if self.watch is not None and self.watch.check(root_context, now, state):
                return self._arm
            return _SUCCEEDED
        if self._interrupted:
            self.failure = (f"interrupted (SIGINT) at t = {now:.6g} s", INTERRUPTED, now)
        elif time.perf_counter() > self._deadline:
            self.failure = (
                f"wall-clock limit of {self.limit:g} s (wall_clock_limit, --timeout) reached "
                f"at t = {now:.6g} s",
                WALL_CLOCK,
                now,
            )
        elif self._calls >= self.max_logged_steps:
            self.failure = (
                f"step log limit of {self.max_logged_steps} steps (max_logged_steps) "
                f"reached at t = {now:.6g} s",
                STEP_LOG,
                now,
            )
        elif self._tiny_steps >= COLLAPSED_STEPS:
            where = "integrator"
            if self._inner is not None and hasattr(self._inner, "fastest_entry"):
                where = self._inner.fastest_entry(root_context)
            self.failure = (
                f"integrator failed at t = {now:.6g} s in {where}: the step size collapsed "
                f"below the minimum step {self.minimum_step:g} s for {COLLAPSED_STEPS} steps "
                "(minimum_step_size)",
                where,
                now,
            )
        if self.failure is not None:
            return EventStatus.Failed(self.simulator.get_system(), self.failure[0])
        if self.watch is not None and self.watch.check(root_context, now, state):
            return self._arm
        return EventStatus.Succeeded()

    @property
    def calls(self) -> int:
        """Calls of this monitor so far (each a Python callback from the simulator)."""
        return self._calls

    def final_check(self, root_context) -> None:
        """The divergence test on the final state (the monitor runs it only every
        DIVERGENCE_EVERY steps); raises RuntimeError when it fails."""
        if self._inner is not None:
            status = self._inner(root_context)
            if status.severity() == EventStatus.Severity.kFailed:
                raise RuntimeError(status.message())

    def _on_sigint(self, signum, frame):
        if self._interrupted:  # the second Ctrl-C: stop at once
            raise KeyboardInterrupt
        self._interrupted = True

    def __enter__(self) -> RunLimits:
        self._deadline = time.perf_counter() + self.limit
        if threading.current_thread() is threading.main_thread():
            if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
                self._previous_handler = signal.signal(signal.SIGINT, self._on_sigint)
        return self

    def __exit__(self, *exc) -> None:
        if self._previous_handler is not None:
            signal.signal(signal.SIGINT, self._previous_handler)
            self._previous_handler = None
        if self._interrupted and self.failure is None:
            self.failure = ("interrupted (SIGINT)", INTERRUPTED, None)
