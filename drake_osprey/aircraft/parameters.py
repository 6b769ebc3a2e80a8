"""The parameters of a fixed-wing aircraft as a frozen dataclass, loaded from YAML.

:func:`aerosonde` gives the Aerosonde small UAV as tabulated in R. W. Beard and
T. W. McLain, *Small Unmanned Aircraft: Theory and Practice*, Princeton University Press,
2012, appendix E (``drake_osprey/aircraft/data/aerosonde.yaml``). Units are SI (kg, m,
kg m^2, kg/m^3, rad); the aerodynamic coefficients are per rad, their rate terms per unit of
the non-dimensional rate (b p / (2 Va), c q / (2 Va), b r / (2 Va)).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, fields

import numpy as np

__all__ = ["AERO_FILE", "ActuatorLimits", "AircraftParameters", "aerosonde", "load_aircraft"]

#: the shipped Aerosonde parameters (package data)
AERO_FILE = os.path.join(os.path.dirname(__file__), "data", "aerosonde.yaml")

#: input order of the aircraft (and of the paper's u): elevator, throttle, aileron, rudder
INPUT_NAMES = ("elevator", "throttle", "aileron", "rudder")


@dataclass(frozen=True)
class ActuatorLimits:
    """Deflection and rate limits per input (elevator, throttle, aileron, rudder): ``lower``
    and ``upper`` in rad (throttle: the fraction in [0, 1]), ``rate`` in rad/s (throttle 1/s).
    """

    lower: tuple[float, ...] = (-0.4363, 0.0, -0.4363, -0.4363)
    upper: tuple[float, ...] = (0.4363, 1.0, 0.4363, 0.4363)
    rate: tuple[float, ...] = (3.49, 2.0, 3.49, 3.49)

    def validate(self, path: str = "actuator_limits") -> ActuatorLimits:
        """Checks four entries each, lower < upper, rate > 0; ValueError naming the field."""
        for name in ("lower", "upper", "rate"):
            value = getattr(self, name)
            if len(value) != 4 or not all(isinstance(v, (int, float)) for v in value):
                raise ValueError(f"{path}.{name}: must be 4 numbers, got {value!r}")
        if not all(lo < hi for lo, hi in zip(self.lower, self.upper)):
            raise ValueError(f"{path}.lower: must be below upper entry by entry, got {self.lower}")
        if not all(r > 0 for r in self.rate):
            raise ValueError(f"{path}.rate: must be positive, got {self.rate}")
        return self


@dataclass(frozen=True)
class AircraftParameters:
    """Mass, inertia (J_xz included), geometry, propeller and aerodynamic derivatives of a
    fixed-wing aircraft in the notation of Beard and McLain (2012), chapter 4."""

    mass: float  # kg
    Jx: float  # kg m^2
    Jy: float
    Jz: float
    Jxz: float
    S: float  # wing area, m^2
    b: float  # span, m
    c: float  # mean chord, m
    S_prop: float  # m^2
    rho: float  # kg/m^3
    k_motor: float  # m/s per unit throttle
    k_T_p: float
    k_Omega: float
    C_prop: float
    gravity: float  # m/s^2
    C_L_0: float
    C_L_alpha: float
    C_L_q: float
    C_L_delta_e: float
    C_D_0: float
    C_D_alpha: float
    C_D_q: float
    C_D_delta_e: float
    C_m_0: float
    C_m_alpha: float
    C_m_q: float
    C_m_delta_e: float
    C_Y_0: float
    C_Y_beta: float
    C_Y_p: float
    C_Y_r: float
    C_Y_delta_a: float
    C_Y_delta_r: float
    C_ell_0: float
    C_ell_beta: float
    C_ell_p: float
    C_ell_r: float
    C_ell_delta_a: float
    C_ell_delta_r: float
    C_n_0: float
    C_n_beta: float
    C_n_p: float
    C_n_r: float
    C_n_delta_a: float
    C_n_delta_r: float
    actuator_limits: ActuatorLimits = field(default_factory=ActuatorLimits)

    def validate(self, path: str = "aircraft") -> AircraftParameters:
        """Checks every number is finite, mass, inertias, geometry and density positive and
        the inertia tensor positive definite; ValueError naming the field otherwise."""
        for f in fields(self):
            if f.name == "actuator_limits":
                continue
            value = getattr(self, f.name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"{path}.{f.name}: must be a finite number, got {value!r}")
        for name in ("mass", "Jx", "Jy", "Jz", "S", "b", "c", "rho", "gravity"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{path}.{name}: must be positive, got {getattr(self, name)}")
        if self.Jx * self.Jz - self.Jxz**2 <= 0:
            raise ValueError(f"{path}.Jxz: Jx Jz - Jxz^2 must be positive, got Jxz = {self.Jxz}")
        self.actuator_limits.validate(f"{path}.actuator_limits")
        return self

    @property
    def inertia(self) -> np.ndarray:
        """The body-axes inertia tensor [[Jx, 0, -Jxz], [0, Jy, 0], [-Jxz, 0, Jz]] (kg m^2)."""
        return np.array(
            [[self.Jx, 0.0, -self.Jxz], [0.0, self.Jy, 0.0], [-self.Jxz, 0.0, self.Jz]]
        )

    def gammas(self) -> tuple[float, ...]:
        """Gamma_1 ... Gamma_8 of Beard and McLain eq. (3.13), the inverse inertia terms."""
        Jx, Jy, Jz, Jxz = self.Jx, self.Jy, self.Jz, self.Jxz
        G = Jx * Jz - Jxz**2
        return (
            Jxz * (Jx - Jy + Jz) / G,
            (Jz * (Jz - Jy) + Jxz**2) / G,
            Jz / G,
            Jxz / G,
            (Jz - Jx) / Jy,
            Jxz / Jy,
            ((Jx - Jy) * Jx + Jxz**2) / G,
            Jx / G,
        )


def load_aircraft(filename: str | None = None, *, data: str | None = None) -> AircraftParameters:
    """Aircraft parameters from a YAML file or string (default: the shipped Aerosonde),
    checked; unknown or missing keys are a one-line ValueError."""
    from pydrake.common.yaml import yaml_load_data

    if filename is None and data is None:
        filename = AERO_FILE
    try:
        if data is None:
            with open(filename, encoding="utf-8") as f:
                data = f.read()
        raw = yaml_load_data(data=data)
    except (OSError, RuntimeError) as err:
        raise ValueError(f"aircraft: {' '.join(str(err).split())}") from None
    if not isinstance(raw, dict):
        raise ValueError(f"aircraft: must be a mapping of parameters, got {type(raw).__name__}")
    raw = dict(raw)
    names = {f.name for f in fields(AircraftParameters)}
    unknown = sorted(set(raw) - names)
    missing = sorted(names - set(raw) - {"actuator_limits"})
    if unknown or missing:
        what = f"unknown keys {unknown}" if unknown else f"missing keys {missing}"
        raise ValueError(f"aircraft: {what}")
    limits = raw.pop("actuator_limits", None)
    if limits is not None:
        if not isinstance(limits, dict) or set(limits) - {"lower", "upper", "rate"}:
            raise ValueError("aircraft.actuator_limits: must map lower, upper, rate to lists")
        raw["actuator_limits"] = ActuatorLimits(**{k: tuple(v) for k, v in limits.items()})
    params = AircraftParameters(**raw)
    return params.validate()


def aerosonde() -> AircraftParameters:
    """The Aerosonde UAV of Beard and McLain (2012), appendix E."""
    return load_aircraft(AERO_FILE)
