"""The paper's blocks as Drake LeafSystems (TemplateSystem: float, AutoDiffXd, Expression).

Plant (eq. 1-2, 50), discrete gust (eq. 51), reference command (eq. 53), reference model (eq.
3-4), robust optimal controller (eq. 23-25), analytic optimal controller (eq. 8, 9, 19), the
robustness blocks (discrete-time controller, LQR baseline, actuator, Pade, sampled and
transport delays), the self-tuning controller, the nonlinear 6-DOF fixed-wing aircraft
(Beard and McLain 2012), the witness and latch helpers, the named state
layouts (:mod:`drake_osprey.systems.layout`) and the table of which controller blocks each
``controller.kind`` puts in the loop (:mod:`drake_osprey.systems.controllers`).

Each name is imported on first use (a module ``__getattr__``, PEP 562), so a run that
needs only the paper's blocks does not load the robustness and self-tuning ones.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from drake_osprey._lazy import lazy_exports

#: public name -> the module it is defined in (imported on first access)
_EXPORTS = {
    "Actuator": "drake_osprey.systems.actuator",
    "Actuator_": "drake_osprey.systems.actuator",
    "DiscreteRobustController": "drake_osprey.systems.discrete_controller",
    "DiscreteRobustController_": "drake_osprey.systems.discrete_controller",
    "DiscreteLqrController": "drake_osprey.systems.lqr_controller",
    "DiscreteLqrController_": "drake_osprey.systems.lqr_controller",
    "LqrController": "drake_osprey.systems.lqr_controller",
    "LqrController_": "drake_osprey.systems.lqr_controller",
    "PadeDelay": "drake_osprey.systems.pade_delay",
    "PadeDelay_": "drake_osprey.systems.pade_delay",
    "SampledDelay": "drake_osprey.systems.sampled_delay",
    "SampledDelay_": "drake_osprey.systems.sampled_delay",
    "TransportDelay": "drake_osprey.systems.transport_delay",
    "TransportDelay_": "drake_osprey.systems.transport_delay",
    "SelfTuningController": "drake_osprey.systems.self_tuning_controller",
    "SelfTuningController_": "drake_osprey.systems.self_tuning_controller",
    "lqr_design": "drake_osprey.systems.lqr_controller",
    "AircraftPlant": "drake_osprey.systems.plant",
    "AircraftPlant_": "drake_osprey.systems.plant",
    "AnalyticOptimalController": "drake_osprey.systems.analytic_controller",
    "AnalyticOptimalController_": "drake_osprey.systems.analytic_controller",
    "DiscreteGust": "drake_osprey.systems.gust",
    "FixedWingAircraft": "drake_osprey.systems.aircraft6dof",
    "FixedWingAircraft_": "drake_osprey.systems.aircraft6dof",
    "DiscreteGust_": "drake_osprey.systems.gust",
    "GustWitnesses": "drake_osprey.systems.witnesses",
    "InitialValueLatch": "drake_osprey.systems.witnesses",
    "ReferenceCommand": "drake_osprey.systems.reference_command",
    "ReferenceCommand_": "drake_osprey.systems.reference_command",
    "ReferenceModel": "drake_osprey.systems.reference_model",
    "ReferenceModel_": "drake_osprey.systems.reference_model",
    "RobustOptimalController": "drake_osprey.systems.robust_controller",
    "RobustOptimalController_": "drake_osprey.systems.robust_controller",
    "StateLayout": "drake_osprey.systems.layout",
    "SymmetricSaturation": "drake_osprey.systems.saturation",
    "SymmetricSaturation_": "drake_osprey.systems.saturation",
    "SwitchingTimeWitnesses": "drake_osprey.systems.witnesses",
}

if TYPE_CHECKING:  # the same names for static tools; at run time __getattr__ loads them
    from drake_osprey.systems.actuator import Actuator, Actuator_
    from drake_osprey.systems.aircraft6dof import FixedWingAircraft, FixedWingAircraft_
    from drake_osprey.systems.analytic_controller import (
        AnalyticOptimalController,
        AnalyticOptimalController_,
    )
    from drake_osprey.systems.discrete_controller import (
        DiscreteRobustController,
        DiscreteRobustController_,
    )
    from drake_osprey.systems.gust import DiscreteGust, DiscreteGust_
    from drake_osprey.systems.layout import StateLayout
    from drake_osprey.systems.lqr_controller import (
        DiscreteLqrController,
        DiscreteLqrController_,
        LqrController,
        LqrController_,
        lqr_design,
    )
    from drake_osprey.systems.pade_delay import PadeDelay, PadeDelay_
    from drake_osprey.systems.plant import AircraftPlant, AircraftPlant_
    from drake_osprey.systems.reference_command import ReferenceCommand, ReferenceCommand_
    from drake_osprey.systems.reference_model import ReferenceModel, ReferenceModel_
    from drake_osprey.systems.robust_controller import (
        RobustOptimalController,
        RobustOptimalController_,
    )
    from drake_osprey.systems.sampled_delay import SampledDelay, SampledDelay_
    from drake_osprey.systems.saturation import SymmetricSaturation, SymmetricSaturation_
    from drake_osprey.systems.self_tuning_controller import (
        SelfTuningController,
        SelfTuningController_,
    )
    from drake_osprey.systems.transport_delay import TransportDelay, TransportDelay_
    from drake_osprey.systems.witnesses import (
        GustWitnesses,
        InitialValueLatch,
        SwitchingTimeWitnesses,
    )

__all__ = [
    "Actuator",
    "Actuator_",
    "DiscreteRobustController",
    "DiscreteRobustController_",
    "DiscreteLqrController",
    "DiscreteLqrController_",
    "LqrController",
    "LqrController_",
    "PadeDelay",
    "PadeDelay_",
    "SampledDelay",
    "SampledDelay_",
    "SelfTuningController",
    "SelfTuningController_",
    "lqr_design",
    "AircraftPlant",
    "AircraftPlant_",
    "AnalyticOptimalController",
    "AnalyticOptimalController_",
    "DiscreteGust",
    "DiscreteGust_",
    "FixedWingAircraft",
    "FixedWingAircraft_",
    "GustWitnesses",
    "InitialValueLatch",
    "ReferenceCommand",
    "ReferenceCommand_",
    "ReferenceModel",
    "ReferenceModel_",
    "RobustOptimalController",
    "RobustOptimalController_",
    "StateLayout",
    "SymmetricSaturation",
    "SymmetricSaturation_",
    "SwitchingTimeWitnesses",
    "TransportDelay",
    "TransportDelay_",
]

__getattr__, __dir__ = lazy_exports(globals(), _EXPORTS, __all__)
