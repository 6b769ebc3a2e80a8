"""Ctrl-C during a compiled run: :func:`sigint_stops_engine`.

Compiled code does not see Python's ``KeyboardInterrupt``; while a run integrates, a SIGINT
handler sets ``clock.STOP_REQUESTS``, which the integrator reads with the wall
clock (every ``CLOCK_EVERY`` steps), so the run stops there as it does at its deadline and
is reported as interrupted, with its partial result (as
:class:`~drake_osprey.loop.limits.RunLimits` does on Drake). A second Ctrl-C raises
``KeyboardInterrupt`` at once.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

from drake_osprey.engine import clock

__all__ = ["sigint_stops_engine"]


class _Stop:
    """Whether a SIGINT arrived while the context was open (``requested``)."""

    requested = False


@contextmanager
def sigint_stops_engine():
    """Within the context, SIGINT stops the running integration (module docstring); yields
    an object whose ``requested`` says whether it did. Only in the main thread and when
    SIGINT has Python's default handler; otherwise nothing changes."""
    stop = _Stop()
    clock.STOP_REQUESTS[0] = False
    if threading.current_thread() is not threading.main_thread() or (
        signal.getsignal(signal.SIGINT) is not signal.default_int_handler
    ):
        yield stop
        return

    def on_sigint(signum, frame):
        if stop.requested:
            raise KeyboardInterrupt
        stop.requested = True
        clock.STOP_REQUESTS[0] = True

    previous = signal.signal(signal.SIGINT, on_sigint)
    try:
        yield stop
    finally:
        signal.signal(signal.SIGINT, previous)
        clock.STOP_REQUESTS[0] = False
