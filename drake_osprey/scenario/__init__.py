"""Scenario schema (frozen dataclasses), validation, YAML I/O and the paper's data."""

from drake_osprey.scenario.checks import (
    check_hurwitz,
    check_positive_diagonal,
    check_symmetric_positive_definite,
    validation_bypassed,
    validation_is_bypassed,
)
from drake_osprey.scenario.controllers import CONTROLLER_KINDS, ControllerKind
from drake_osprey.scenario.parameters import (
    DISTANCE_RATES,
    J_INPUTS,
    SIGN_MODES,
    AircraftModel,
    ControllerParameters,
    GustParameters,
    Matrix,
    MetricsParameters,
    SinusoidalTerm,
    Vector,
    Weights,
)
from drake_osprey.scenario.reference import ReferenceModelParameters, ReferenceSchedule, Segment
from drake_osprey.scenario.schema import (
    RUN_SETTINGS,
    Lemma1Factors,
    Scenario,
    load_scenario,
    paper_scenario,
)
from drake_osprey.scenario.simulator import (
    INTEGRATION_SCHEMES,
    SIMULATOR_CONFIG_FIELDS,
    copy_simulator_config,
    default_simulator_config,
)

__all__ = [
    "CONTROLLER_KINDS",
    "DISTANCE_RATES",
    "INTEGRATION_SCHEMES",
    "J_INPUTS",
    "Lemma1Factors",
    "RUN_SETTINGS",
    "SIGN_MODES",
    "SIMULATOR_CONFIG_FIELDS",
    "AircraftModel",
    "ControllerKind",
    "ControllerParameters",
    "GustParameters",
    "Matrix",
    "MetricsParameters",
    "ReferenceModelParameters",
    "ReferenceSchedule",
    "Scenario",
    "Segment",
    "SinusoidalTerm",
    "Vector",
    "Weights",
    "check_hurwitz",
    "check_positive_diagonal",
    "check_symmetric_positive_definite",
    "copy_simulator_config",
    "default_simulator_config",
    "load_scenario",
    "paper_scenario",
    "validation_bypassed",
    "validation_is_bypassed",
]
