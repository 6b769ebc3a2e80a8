"""The wall clock of the compiled integrator: :func:`_clock`, read every
:data:`CLOCK_EVERY` steps by ``dopri5_template.integrate_events`` (its deadline, the
run's ``wall_clock_limit``), and :data:`STOP_REQUESTS`, which stops a run at its next
clock read (Ctrl-C: :mod:`drake_osprey.engine.interrupt`)."""

import math
import time

from numba import njit, objmode, types

__all__ = ["CLOCK_EVERY", "STOP_REQUESTS"]

#: the wall clock is read every this many steps (a read leaves nopython mode, about a
#: microsecond; the deadline is overshot by at most this many steps)
CLOCK_EVERY = 256

#: set STOP_REQUESTS[0] (from Python: a SIGINT handler, :mod:`drake_osprey.engine.interrupt`)
#: to stop a running integration at its next clock read, as if its deadline had passed
STOP_REQUESTS = [False]


@njit(types.float64(), cache=True)
def _clock():
    """time.perf_counter() (s), read from compiled code; +inf once a stop is requested."""
    with objmode(now="float64"):
        now = math.inf if STOP_REQUESTS[0] else time.perf_counter()
    return now
