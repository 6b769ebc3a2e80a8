"""The closed loop: backends, :func:`add_closed_loop`, a configured ``Simulator``, runs."""

from drake_osprey.loop.backends import BACKENDS, DEFAULT_BACKEND
from drake_osprey.loop.closed_loop import (
    CONNECTIONS,
    SIGNALS,
    ClosedLoop,
    InitialStateDistribution,
    add_closed_loop,
    build_closed_loop,
)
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
