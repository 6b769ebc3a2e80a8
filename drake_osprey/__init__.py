"""drake-osprey: the robust optimal output-tracking controller of Tanyer, Tatlicioglu and
Zergeroglu for the Osprey UAV, as Drake systems you can wire into your own diagrams.

``import drake_osprey as osp; osp.simulate(osp.paper_scenario())`` runs the paper's
closed loop; :func:`add_closed_loop` adds it to your own ``DiagramBuilder`` and
:func:`configure_simulator` prepares a plain ``Simulator`` for it.
"""

__version__ = "0.1.0"

import drake_osprey._import_speed  # noqa: E402, F401  (before any template system)
from drake_osprey.equations import K_from_eq25, u_bar  # noqa: E402
from drake_osprey.lemma1 import sdu_factorize  # noqa: E402
from drake_osprey.loop import (  # noqa: E402
    BACKENDS,
    CONNECTIONS,
    SIGNALS,
    ClosedLoop,
    InitialStateDistribution,
    SimulationError,
    SimulationResult,
    add_closed_loop,
    build_closed_loop,
    configure_simulator,
    simulate,
    simulate_diagram,
)
from drake_osprey.scenario import Scenario, load_scenario, paper_scenario  # noqa: E402
from drake_osprey.systems import (  # noqa: E402
    AircraftPlant,
    AnalyticOptimalController,
    DiscreteGust,
    DiscreteLqrController,
    DiscreteRobustController,
    LqrController,
    ReferenceCommand,
    ReferenceModel,
    RobustOptimalController,
    SelfTuningController,
)

__all__ = [
    "BACKENDS",
    "CONNECTIONS",
    "SIGNALS",
    "AircraftPlant",
    "AnalyticOptimalController",
    "ClosedLoop",
    "DiscreteGust",
    "DiscreteLqrController",
    "DiscreteRobustController",
    "LqrController",
    "SelfTuningController",
    "InitialStateDistribution",
    "K_from_eq25",
    "ReferenceCommand",
    "ReferenceModel",
    "RobustOptimalController",
    "Scenario",
    "SimulationError",
    "SimulationResult",
    "add_closed_loop",
    "build_closed_loop",
    "configure_simulator",
    "load_scenario",
    "paper_scenario",
    "sdu_factorize",
    "simulate",
    "simulate_diagram",
    "u_bar",
]
