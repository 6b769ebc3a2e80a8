"""Every run ends: the wall-clock limit, the minimum step size and Ctrl-C during a run.

:class:`RunLimits` wraps the simulator's monitor (called after every integrator step):
the run stops cleanly, as an integrator failure with its partial result, when its wall time
exceeds ``scenario.wall_clock_limit`` or when SIGINT arrives (a second SIGINT raises
``KeyboardInterrupt`` at once). It also sets the integrator's minimum step size to
``scenario.minimum_step`` (the default is derived from the final time and the accuracy), so
that a collapsing step is an integrator failure instead of a step that shrinks forever.
"""

from __future__ import annotations

import math
import signal
import threading
import time

from pydrake.systems.framework import EventStatus

__all__ = ["RunLimits"]

#: failure_signal of a run stopped by its wall-clock limit / by SIGINT
WALL_CLOCK = "wall_clock_limit"
INTERRUPTED = "interrupted"
#: this many consecutive steps shorter than the minimum step are a collapsed step size
#: (Drake's own check misses a NaN error estimate; a few short steps near an event are fine)
COLLAPSED_STEPS = 100
#: the wall-clock limit is read every this many steps (a clock read costs about 1 us; a
#: step of the default run about 40 us, so the limit is overshot by well under 1 ms)
CLOCK_EVERY = 16

_SUCCEEDED = EventStatus.Succeeded()


class RunLimits:
    """Installs the limits on ``simulator`` (after ``configure_simulator``); use as a
    context manager around ``Initialize``/``AdvanceTo``; ``failure`` is then None or
    (message, signal, time)."""

    def __init__(self, simulator, scenario, monitor=None):
        self.simulator = simulator
        self.limit = float(scenario.wall_clock_limit)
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
        integrator = simulator.get_mutable_integrator()
        if scenario.simulator.use_error_control:
            integrator.set_requested_minimum_step_size(scenario.minimum_step)
            integrator.set_throw_on_minimum_step_size_violation(True)
        simulator.set_monitor(self)

    def __call__(self, root_context):
        """The per-step monitor: the divergence test (the inner monitor's ``quick``
        test when it has one, its full test only when that one cannot tell) and the
        step-size count on every step, the clock every :data:`CLOCK_EVERY` steps."""
        self._calls += 1
        inner = self._inner
        if inner is not None and not (self._quick is not None and self._quick(root_context)):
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
