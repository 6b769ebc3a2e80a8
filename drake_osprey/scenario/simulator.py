"""The integrator settings of a scenario: Drake's ``SimulatorConfig`` (``Scenario.simulator``),
its default, its checks, and the minimum step rule of ``Scenario.minimum_step``."""

from __future__ import annotations

from pydrake.systems.analysis import SimulatorConfig

from drake_osprey.scenario.checks import _choice, _number, _positive

__all__ = [
    "INTEGRATION_SCHEMES",
    "MINIMUM_STEP_FACTOR",
    "SIMULATOR_CONFIG_FIELDS",
    "TIME_RESOLUTION",
    "check_simulator",
    "copy_simulator_config",
    "default_simulator_config",
]

INTEGRATION_SCHEMES = (
    "bogacki_shampine3",
    "explicit_euler",
    "implicit_euler",
    "radau1",
    "radau3",
    "runge_kutta2",
    "runge_kutta3",
    "runge_kutta5",
    "semi_explicit_euler",
    "velocity_implicit_euler",
)

#: the default minimum step is max(MINIMUM_STEP_FACTOR accuracy, TIME_RESOLUTION final_time)
MINIMUM_STEP_FACTOR = 1e-6
TIME_RESOLUTION = 1e-14

#: every field of Drake's SimulatorConfig
SIMULATOR_CONFIG_FIELDS = (
    "integration_scheme",
    "max_step_size",
    "accuracy",
    "use_error_control",
    "start_time",
    "target_realtime_rate",
    "publish_every_time_step",
)


def default_simulator_config() -> SimulatorConfig:
    """Error-controlled RK3, accuracy 1e-5, maximum step 0.05 s: of the settings whose RMS
    errors match an accuracy-1e-8 reference run within 0.01%, the one with the fewest
    derivative evaluations (``python -m benchmarks.integrator_choice`` prints the
    comparison)."""
    return SimulatorConfig(
        integration_scheme="runge_kutta3",
        accuracy=1e-5,
        max_step_size=0.05,
        use_error_control=True,
        publish_every_time_step=False,
    )


def copy_simulator_config(config: SimulatorConfig) -> SimulatorConfig:
    """A field-by-field copy of a (mutable) SimulatorConfig."""
    return SimulatorConfig(**{name: getattr(config, name) for name in SIMULATOR_CONFIG_FIELDS})


def check_simulator(sim: SimulatorConfig, path: str = "simulator") -> None:
    """Checks the scheme (one of :data:`INTEGRATION_SCHEMES`), the accuracy and maximum step
    (s, positive), a start time of 0 s and a non-negative real-time rate; ValueError
    ``<path>.<field>: ...`` otherwise."""
    _choice(sim.integration_scheme, f"{path}.integration_scheme", INTEGRATION_SCHEMES)
    _positive(sim.accuracy, f"{path}.accuracy")
    _positive(sim.max_step_size, f"{path}.max_step_size")
    if sim.start_time != 0.0:
        raise ValueError(
            f"{path}.start_time: must be 0 (eq. 24 integrates from 0), got {sim.start_time}"
        )
    _number(
        sim.target_realtime_rate,
        f"{path}.target_realtime_rate",
        low=0.0,
        what="a non-negative finite number (0: as fast as possible)",
    )
