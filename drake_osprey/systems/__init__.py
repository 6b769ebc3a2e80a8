"""The paper's blocks as Drake LeafSystems (TemplateSystem: float, AutoDiffXd, Expression).

Plant (eq. 1-2, 50), discrete gust (eq. 51), reference command (eq. 53), reference model
(eq. 3-4), robust optimal controller (eq. 23-25), analytic optimal controller (eq. 8, 9,
19), the robustness blocks (discrete-time controller, LQR baseline, actuator, Pade delay),
the self-tuning controller, the witness and latch helpers, and the named state layouts.
"""

from drake_osprey.systems.actuator import Actuator, Actuator_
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
from drake_osprey.systems.saturation import SymmetricSaturation, SymmetricSaturation_
from drake_osprey.systems.self_tuning_controller import (
    SelfTuningController,
    SelfTuningController_,
)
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
    "SelfTuningController",
    "SelfTuningController_",
    "lqr_design",
    "AircraftPlant",
    "AircraftPlant_",
    "AnalyticOptimalController",
    "AnalyticOptimalController_",
    "DiscreteGust",
    "DiscreteGust_",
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
]
