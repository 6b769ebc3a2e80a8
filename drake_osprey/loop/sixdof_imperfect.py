"""Imperfections of the 6-DOF loop: the sampled controller, delays and sensor noise.

What :mod:`drake_osprey.loop.sixdof` wires between the aircraft and the controller:

- ``controller.sample_rate`` f_s: the discrete-time controller of the kind
  (:func:`~drake_osprey.systems.controllers.make_discrete_controller`), holding u between
  samples;
- ``imperfections.measurement_delay`` / ``input_delay`` (s): with the sampled controller,
  :class:`~drake_osprey.systems.sampled_delay.SampledDelay` of whole samples (exact: n
  samples apply u_k at t_(k+n)); with the continuous one, ``imperfections.delay_model``'s
  block (:func:`~drake_osprey.loop.imperfect.make_delay`): a true transport delay
  (:class:`~drake_osprey.systems.transport_delay.TransportDelay`, default) or the
  first-order Pade approximation;
- ``imperfections.noise_std`` (per output, output units): Gaussian noise on the y the
  controller sees, from Drake's ``RandomSource`` held 1 / ``noise_rate`` s, seeded with
  ``noise_seed``.

The aircraft's own deflection and rate limits (``plant.actuator_limits``) stand for the
saturation, rate limit and actuator lag of the linear loop, and the gust factor scales the
1-cos gust; parametric uncertainty of the aerodynamic derivatives is not modelled: those
fields are refused with a one-line error.
"""

from __future__ import annotations

import numpy as np

from drake_osprey.scenario import Scenario

__all__ = ["UNSUPPORTED", "add_input_path", "add_measurement_path", "check_imperfections"]

#: imperfections the 6-DOF loop refuses (its aircraft file has the actuator limits)
UNSUPPORTED = ("saturation", "rate_limit", "actuator_time_constant", "parameter_uncertainty")


def check_imperfections(scenario: Scenario) -> None:
    """ValueError naming the first imperfection the 6-DOF loop does not model."""
    imperfections = scenario.imperfections
    for name in UNSUPPORTED:
        if getattr(imperfections, name):
            raise ValueError(
                f"imperfections.{name}: not modelled on the fixed_wing_6dof plant (its "
                "actuator limits are plant.actuator_limits and the aircraft file's)"
            )


def _delay(builder, name: str, scenario: Scenario, seconds: float, before):
    from drake_osprey.loop.imperfect import make_delay

    sample_rate = scenario.controller.sample_rate
    block = make_delay(seconds, sample_rate, before, scenario.imperfections.delay_model)
    return builder.AddNamedSystem(name, block)


def add_measurement_path(builder, scenario: Scenario, y, y0=None):
    """y (output units) -> [+ noise] -> [measurement delay, s]: the y the controller reads,
    and the noise RandomSource (None without noise). ``y0``: y before t = 0 (output units;
    None: zeros), what the measurement delay puts out until the first delayed y arrives."""
    from pydrake.common import RandomDistribution
    from pydrake.systems.primitives import Adder, Gain, RandomSource

    imperfections = scenario.imperfections
    source = None
    if any(imperfections.noise_std):
        m = scenario.model.m
        source = builder.AddNamedSystem(
            "sensor_noise",
            RandomSource(RandomDistribution.kGaussian, m, 1.0 / imperfections.noise_rate),
        )
        scale = builder.AddNamedSystem(
            "sensor_noise_std", Gain(np.array(imperfections.noise_std, dtype=float))
        )
        adder = builder.AddNamedSystem("sensor_noise_adder", Adder(2, m))
        builder.Connect(source.get_output_port(), scale.get_input_port())
        builder.Connect(y, adder.get_input_port(0))
        builder.Connect(scale.get_output_port(), adder.get_input_port(1))
        y = adder.get_output_port()
    if imperfections.measurement_delay > 0:
        m = scenario.model.m
        before = np.zeros(m) if y0 is None else np.asarray(y0, dtype=float)
        delay = _delay(
            builder, "measurement_delay", scenario, imperfections.measurement_delay, before
        )
        builder.Connect(y, delay.get_input_port())
        y = delay.get_output_port()
    return y, source


def add_input_path(builder, scenario: Scenario, u):
    """u (rad; throttle dimensionless) -> [input delay, s]: the command the actuators
    receive."""
    imperfections = scenario.imperfections
    if imperfections.input_delay > 0:
        m = scenario.model.m
        delay = _delay(builder, "input_delay", scenario, imperfections.input_delay, np.zeros(m))
        builder.Connect(u, delay.get_input_port())
        u = delay.get_output_port()
    return u
