"""drake-osprey: the robust optimal output-tracking controller of Tanyer, Tatlicioglu and
Zergeroglu for the Osprey UAV, as Drake systems you can wire into your own diagrams.

``import drake_osprey as osp; osp.simulate(osp.paper_scenario())`` runs the paper's
closed loop; :func:`add_closed_loop` adds it to your own ``DiagramBuilder`` and
:func:`configure_simulator` prepares a plain ``Simulator`` for it.

The public names of :data:`__all__` are loaded on first use (a module ``__getattr__``,
PEP 562): ``from drake_osprey import X`` and ``drake_osprey.X`` work as before, and a
command that needs only some of them (``drake-osprey simulate``) does not import the
rest (the LQR, discrete-time and self-tuning blocks).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

__version__ = "0.1.0"

from drake_osprey._lazy import lazy_exports  # noqa: E402

#: public name -> the module it is defined in (imported on first access)
_EXPORTS = {
    "K_from_eq25": "drake_osprey.equations",
    "u_bar": "drake_osprey.equations",
    "sdu_factorize": "drake_osprey.lemma1",
    **dict.fromkeys(
        (
            "BACKENDS",
            "CONNECTIONS",
            "SIGNALS",
            "ClosedLoop",
            "InitialStateDistribution",
            "add_closed_loop",
            "build_closed_loop",
            "configure_simulator",
            "simulate_diagram",
        ),
        "drake_osprey.loop",
    ),
    **dict.fromkeys(("SimulationError", "SimulationResult"), "drake_osprey.result"),
    "simulate": "drake_osprey.simulation",
    "linearize": "drake_osprey.analysis.linearization",
    "loop_margins": "drake_osprey.analysis.margins",
    "loop_transfer": "drake_osprey.analysis.control_bridge",
    **dict.fromkeys(("Scenario", "load_scenario", "paper_scenario"), "drake_osprey.scenario"),
    **dict.fromkeys(
        (
            "AircraftPlant",
            "AnalyticOptimalController",
            "DiscreteGust",
            "DiscreteLqrController",
            "DiscreteRobustController",
            "LqrController",
            "ReferenceCommand",
            "ReferenceModel",
            "RobustOptimalController",
            "SelfTuningController",
        ),
        "drake_osprey.systems",
    ),
}

if TYPE_CHECKING:  # the same names for static tools; at run time __getattr__ loads them
    from drake_osprey.analysis.control_bridge import loop_transfer
    from drake_osprey.analysis.linearization import linearize
    from drake_osprey.analysis.margins import loop_margins
    from drake_osprey.equations import K_from_eq25, u_bar
    from drake_osprey.lemma1 import sdu_factorize
    from drake_osprey.loop import (
        BACKENDS,
        CONNECTIONS,
        SIGNALS,
        ClosedLoop,
        InitialStateDistribution,
        add_closed_loop,
        build_closed_loop,
        configure_simulator,
        simulate_diagram,
    )
    from drake_osprey.result import SimulationError, SimulationResult
    from drake_osprey.scenario import Scenario, load_scenario, paper_scenario
    from drake_osprey.simulation import simulate
    from drake_osprey.systems import (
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
    "linearize",
    "load_scenario",
    "loop_margins",
    "loop_transfer",
    "paper_scenario",
    "sdu_factorize",
    "simulate",
    "simulate_diagram",
    "u_bar",
]

__getattr__, __dir__ = lazy_exports(globals(), _EXPORTS, __all__)
