"""The compiled engine: the same closed loop, compiled to machine code with numba.

The right-hand side, the signals and the gust guard are generated from the symbolic form
of the Diagram that :func:`~drake_osprey.loop.build.add_closed_loop` builds
(:mod:`~drake_osprey.engine.source`, :mod:`~drake_osprey.engine.imperfect_source`), never
written by hand; the integrator is an adaptive Dormand-Prince 5(4) with PI step control
whose steps end at the reference switching times, the gust onset and every sample time,
with the gust end located as an event (``dopri5_template.py``). The seeded sensor noise
comes in as a table drawn by Drake's own ``RandomSource``
(:func:`~drake_osprey.engine.events.noise_table`).
``simulate(scenario, engine="compiled")`` uses it; studies choose it per structure
(:mod:`drake_osprey.studies.engines`). Without numba every run falls back to Drake with a
one-line note.
"""

from drake_osprey.engine.run import (
    EngineParameters,
    EngineUnsupported,
    numba_available,
    simulate_compiled,
)

__all__ = [
    "EngineParameters",
    "EngineUnsupported",
    "numba_available",
    "simulate_compiled",
]
