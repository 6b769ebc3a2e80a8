"""The robustness envelope study (`drake-osprey robustness`)."""

from drake_osprey.studies.robustness.parameters import (
    FULL,
    IMPERFECTIONS,
    QUICK,
    RobustnessParameters,
    Specification,
)
from drake_osprey.studies.robustness.study import run_robustness

__all__ = [
    "FULL",
    "IMPERFECTIONS",
    "QUICK",
    "RobustnessParameters",
    "Specification",
    "run_robustness",
]
