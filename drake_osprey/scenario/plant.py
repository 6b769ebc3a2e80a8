"""Which plant a scenario flies: :class:`PlantParameters` (``plant:`` in a scenario file).

``kind: linear`` (default) is the paper's model of eq. (1)-(2), ``Scenario.model``.
``kind: fixed_wing_6dof`` is the nonlinear 6-DOF aircraft
(:class:`~drake_osprey.systems.aircraft6dof.FixedWingAircraft`, the Aerosonde of Beard and
McLain 2012 unless ``aircraft`` names another parameter file), trimmed in level flight at
``airspeed`` and ``altitude``; ``Scenario.model`` is then its linearization at that trim
(what the LQR baseline is designed on and where Lemma 1's D comes from), and the controller
tracks deviations of the outputs from trim.
"""

from __future__ import annotations

from dataclasses import dataclass

from drake_osprey.scenario.checks import _array, _boolean, _choice, _integer, _number, _positive

__all__ = ["PLANT_KINDS", "TURBULENCE_LEVELS", "PlantParameters"]

PLANT_KINDS = ("linear", "fixed_wing_6dof")
TURBULENCE_LEVELS = ("none", "light", "moderate", "severe")


@dataclass(frozen=True)
class PlantParameters:
    """The plant and, for the 6-DOF aircraft, its trim, wind and actuators.

    ``aircraft``: a YAML file of :class:`~drake_osprey.aircraft.parameters.AircraftParameters`
    ("" = the shipped Aerosonde). ``airspeed`` (m/s) and ``altitude`` (m): the level-flight
    trim. ``steady_wind`` (north, east, down; m/s). The 1-cos gust of eq. (51) uses
    ``Scenario.gust`` (U_ds, H, onset, ``enabled``; the distance is flown at the trim
    airspeed) along ``gust_direction`` in body axes (default (1, 0, 0): along the flight
    path, a positive gust lowering the airspeed, as the paper's gust does). ``turbulence``:
    Dryden (MIL-F-8785C low altitude) "none", "light", "moderate" or "severe", seeded with
    ``turbulence_seed``, white noise held ``turbulence_sample_period`` s, its intensities
    sigma_u, sigma_v, sigma_w multiplied by ``turbulence_intensity`` (dimensionless, >= 0;
    default 1: the standard's; the scale lengths are kept).
    ``actuator_limits``: apply the aircraft's deflection and rate limits (rate limit through
    the first-order actuator with time constant ``actuator_time_constant`` s).
    ``trim_feedforward``: add the trim inputs to the controller's u (default false: the
    controller's integral action finds them).
    """

    kind: str = "linear"
    aircraft: str = ""
    airspeed: float = 25.0
    altitude: float = 100.0
    steady_wind: tuple[float, ...] = (0.0, 0.0, 0.0)
    gust_direction: tuple[float, ...] = (1.0, 0.0, 0.0)
    turbulence: str = "none"
    turbulence_seed: int = 0
    turbulence_sample_period: float = 0.01
    turbulence_intensity: float = 1.0
    actuator_limits: bool = True
    actuator_time_constant: float = 0.02
    trim_feedforward: bool = False

    @property
    def is_6dof(self) -> bool:
        """True for the nonlinear 6-DOF aircraft."""
        return self.kind == "fixed_wing_6dof"

    def validate(self, path: str = "plant") -> PlantParameters:
        """Checks every field; ValueError naming the dotted path."""
        _choice(self.kind, f"{path}.kind", PLANT_KINDS)
        if not isinstance(self.aircraft, str):
            raise ValueError(f"{path}.aircraft: must be a file name or empty, got {self.aircraft}")
        _positive(self.airspeed, f"{path}.airspeed")
        _number(self.altitude, f"{path}.altitude", low=0.0, what="a non-negative height (m)")
        _array(self.steady_wind, f"{path}.steady_wind", (3,))
        _array(self.gust_direction, f"{path}.gust_direction", (3,))
        _choice(self.turbulence, f"{path}.turbulence", TURBULENCE_LEVELS)
        _integer(self.turbulence_seed, f"{path}.turbulence_seed", 0)
        _positive(self.turbulence_sample_period, f"{path}.turbulence_sample_period")
        _number(
            self.turbulence_intensity,
            f"{path}.turbulence_intensity",
            low=0.0,
            what="a non-negative factor on the Dryden sigmas",
        )
        _boolean(self.actuator_limits, f"{path}.actuator_limits")
        _positive(self.actuator_time_constant, f"{path}.actuator_time_constant")
        _boolean(self.trim_feedforward, f"{path}.trim_feedforward")
        if self.kind == "linear" and self.turbulence != "none":
            raise ValueError(f"{path}.turbulence: needs kind fixed_wing_6dof, got kind linear")
        return self
