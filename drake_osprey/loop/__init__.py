"""The closed loop as a Drake Diagram: the vocabulary and handle (:mod:`~drake_osprey.loop.ports`),
the one builder (:func:`add_closed_loop`), its backends (``python``, ``fused``), the
imperfections, a configured ``Simulator`` and the Drake run (:func:`simulate_diagram`)."""

from drake_osprey.loop.backends import BACKENDS, DEFAULT_BACKEND
from drake_osprey.loop.build import add_closed_loop, build_closed_loop
from drake_osprey.loop.ports import CONNECTIONS, SIGNALS, ClosedLoop, InitialStateDistribution
from drake_osprey.loop.run import simulate_diagram
from drake_osprey.loop.simulator import DivergenceMonitor, configure_simulator

__all__ = [
    "BACKENDS",
    "CONNECTIONS",
    "DEFAULT_BACKEND",
    "SIGNALS",
    "ClosedLoop",
    "DivergenceMonitor",
    "InitialStateDistribution",
    "add_closed_loop",
    "build_closed_loop",
    "configure_simulator",
    "simulate_diagram",
]
