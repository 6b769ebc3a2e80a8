"""The compiled study engine: the same closed loop, compiled to machine code with numba.

The right-hand side, the signals and the gust guard are generated from the Python blocks'
``ToSymbolic()`` form (:mod:`drake_osprey.engine.build`), never written by hand; the
integrator is an adaptive Dormand-Prince 5(4) with PI step control whose steps end at the
reference switching times and the gust onset, with the gust end located as an event.
Imperfections and the discrete-time controller run on it too: the Drake path's imperfect
Diagram is converted the same way, with its periodic discrete update and initialization
events, and the seeded sensor noise comes in as a table drawn by Drake's own
``RandomSource``. ``simulate(scenario, engine="compiled")`` uses it; studies use it by default
(:func:`drake_osprey.studies.engines.study_engines`). Needs numba (the ``fast`` extra);
without it every run falls back to Drake with a one-line note.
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
