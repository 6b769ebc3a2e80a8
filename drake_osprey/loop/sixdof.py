"""The paper's controller flying the nonlinear 6-DOF aircraft: :func:`add_sixdof_loop`.

Wiring (every block a Drake system; the controller is the package's, given only D of
Lemma 1 on C B of the linearization, R and its gains, or the LQR baseline designed on the
linearization)::

    reference command -> reference model -> y_m --------------------+
    aircraft output y - y_trim (AffineSystem) ----------------------+-> controller -> u
    u (+ u_trim with trim_feedforward) -> Saturation (deflection limits)
      -> Actuator (first-order, rate limits) -> aircraft control
    steady wind (NED) + 1-cos gust along gust_direction + Dryden turbulence -> aircraft wind

With ``controller.sample_rate``, delays or sensor noise, the sampled controller, the delays
and the noise sit between them (:mod:`drake_osprey.loop.sixdof_imperfect`).
The aircraft starts at the trim plus ``initial_state`` (the 8 linear-model states as
deviations). The controller tracks deviations of the outputs (q, Va, p, r) from trim; without
``trim_feedforward`` its integral action finds the trim inputs. The LQR baseline reads the
8 linear-model states as deviations from trim (an AffineSystem of the 6-DOF state).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from drake_osprey.aircraft.linear import LINEAR_STATES
from drake_osprey.aircraft.parameters import AircraftParameters, aerosonde, load_aircraft
from drake_osprey.aircraft.trim import Trim, trim_level_flight
from drake_osprey.scenario import Scenario

__all__ = ["SHIPPED_SCENARIO", "SixDofLoop", "add_sixdof_loop", "aircraft_of", "trim_of"]

#: the shipped scenario: the paper's controller flying the 6-DOF Aerosonde (package data)
SHIPPED_SCENARIO = str(
    Path(__file__).resolve().parent.parent / "scenario" / "data" / "aerosonde_6dof.yaml"
)


@lru_cache(maxsize=8)
def _aircraft(filename: str) -> AircraftParameters:
    return aerosonde() if filename == "" else load_aircraft(filename)


def aircraft_of(scenario: Scenario) -> AircraftParameters:
    """The aircraft parameters that ``scenario.plant`` names (default: the Aerosonde)."""
    return _aircraft(scenario.plant.aircraft)


@lru_cache(maxsize=32)
def _trim(filename: str, airspeed: float, altitude: float) -> Trim:
    return trim_level_flight(_aircraft(filename), airspeed, altitude)


def trim_of(scenario: Scenario) -> Trim:
    """The level-flight trim of ``scenario.plant`` (cached)."""
    plant = scenario.plant
    return _trim(plant.aircraft, float(plant.airspeed), float(plant.altitude))


@dataclass
class SixDofLoop:
    """The systems of the 6-DOF loop in the builder and the ports each logged signal comes
    from (``signals``: SIGNALS name -> output port); ``turbulence_source``: the Dryden
    RandomSource (None without turbulence), ``actuator``: the Actuator block or None,
    ``noise_source``: the sensor noise RandomSource or None."""

    scenario: Scenario
    trim: Trim
    aircraft: object
    controller: object
    signals: dict = field(default_factory=dict)
    turbulence_source: object = None
    actuator: object = None
    wind: object = None
    noise_source: object = None


def _gust_source(builder, scenario: Scenario, trim: Trim):
    """The 1-cos gust of eq. (51) as a velocity (m/s) along ``plant.gust_direction`` in body
    axes, flown at the trim airspeed: g = U_ds / 2 (1 - cos(pi d / H)), d = V (t - t1) in
    [0, 2H] (U_ds times ``imperfections.gust_factor``). A first-order-hold TrajectorySource
    (C++) on 401 points of the profile."""
    from pydrake.systems.primitives import TrajectorySource
    from pydrake.trajectories import PiecewisePolynomial

    gust = scenario.gust
    direction = np.asarray(scenario.plant.gust_direction, float)
    U = gust.design_gust_velocity * scenario.imperfections.gust_factor
    V, H, t1 = trim.airspeed, gust.gust_length, gust.onset_time
    s = np.linspace(0.0, 2.0 * H / V, 401)
    profile = 0.5 * U * (1.0 - np.cos(np.pi * V * s / H))
    times = np.concatenate([[min(-1.0, t1 - 1.0)], t1 + s, [t1 + s[-1] + 1e9]])
    values = np.concatenate([[0.0], profile, [0.0]])
    samples = np.outer(direction, values)
    trajectory = PiecewisePolynomial.FirstOrderHold(times, samples)
    return builder.AddNamedSystem("gust_1_cos", TrajectorySource(trajectory)).get_output_port()


def _add_wind(builder, scenario: Scenario, trim: Trim):
    """The aircraft's wind input (6): steady NED, then body gust + turbulence."""
    from pydrake.systems.primitives import Adder, ConstantVectorSource, Multiplexer

    from drake_osprey.aircraft.dryden import add_dryden_turbulence

    plant = scenario.plant
    parts = []
    if scenario.gust.enabled and scenario.imperfections.gust_factor > 0:
        parts.append(_gust_source(builder, scenario, trim))
    source = None
    if plant.turbulence != "none":
        port, source = add_dryden_turbulence(
            builder,
            plant.turbulence,
            plant.altitude,
            trim.airspeed,
            plant.turbulence_sample_period,
            plant.turbulence_intensity,
        )
        parts.append(port)
    if not parts:
        parts.append(
            builder.AddNamedSystem("no_gust", ConstantVectorSource(np.zeros(3))).get_output_port()
        )
    if len(parts) == 1:
        body = parts[0]
    else:
        adder = builder.AddNamedSystem("body_gust", Adder(len(parts), 3))
        for i, port in enumerate(parts):
            builder.Connect(port, adder.get_input_port(i))
        body = adder.get_output_port()
    steady = builder.AddNamedSystem(
        "steady_wind", ConstantVectorSource(np.asarray(plant.steady_wind, float))
    )
    mux = builder.AddNamedSystem("wind", Multiplexer([3, 3]))
    builder.Connect(steady.get_output_port(), mux.get_input_port(0))
    builder.Connect(body, mux.get_input_port(1))
    return mux.get_output_port(), source


def _add_actuation(builder, scenario: Scenario, trim: Trim, command):
    """u (+ u_trim) -> Saturation -> Actuator; returns (applied u port, actuator or None)."""
    from pydrake.systems.primitives import AffineSystem, Saturation

    from drake_osprey.systems.actuator import Actuator

    plant = scenario.plant
    if plant.trim_feedforward:
        offset = builder.AddNamedSystem(
            "trim_feedforward", AffineSystem(D=np.eye(4), y0=trim.inputs)
        )
        builder.Connect(command, offset.get_input_port())
        command = offset.get_output_port()
    if not plant.actuator_limits:
        return command, None
    limits = aircraft_of(scenario).actuator_limits
    saturation = builder.AddNamedSystem(
        "deflection_limits", Saturation(np.array(limits.lower), np.array(limits.upper))
    )
    builder.Connect(command, saturation.get_input_port())
    actuator = builder.AddNamedSystem(
        "actuators", Actuator(plant.actuator_time_constant, limits.rate)
    )
    builder.Connect(saturation.get_output_port(), actuator.get_input_port())
    return actuator.get_output_port(), actuator


def add_sixdof_loop(builder, scenario: Scenario) -> SixDofLoop:
    """Adds the 6-DOF loop of ``scenario`` (``plant.kind: fixed_wing_6dof``) to ``builder``."""
    from pydrake.systems.primitives import AffineSystem

    from drake_osprey.systems.aircraft6dof import FixedWingAircraft
    from drake_osprey.systems.controllers import (
        CONTROLLER_BLOCKS,
        make_controller,
        make_discrete_controller,
    )
    from drake_osprey.systems.reference_command import ReferenceCommand
    from drake_osprey.systems.reference_model import ReferenceModel

    if not scenario.plant.is_6dof:
        raise ValueError(f"plant.kind: must be fixed_wing_6dof, got {scenario.plant.kind!r}")
    from drake_osprey.loop.sixdof_imperfect import (
        add_input_path,
        add_measurement_path,
        check_imperfections,
    )

    kind = scenario.controller.kind
    if kind not in ("robust_optimal", "robust", "lqr"):
        raise ValueError(
            f"controller.kind: the 6-DOF loop flies robust_optimal, robust and lqr, got {kind!r}"
        )
    if scenario.controller.self_tuning is not None:
        raise ValueError("controller.self_tuning: not available on the fixed_wing_6dof plant")
    check_imperfections(scenario)
    trim = trim_of(scenario)
    model = scenario.model
    x0 = trim.x.copy()  # the trim plus the scenario's x(0), a deviation of the linear states
    x0[list(LINEAR_STATES)] += scenario.initial_state_vector
    aircraft = builder.AddNamedSystem("aircraft", FixedWingAircraft(aircraft_of(scenario), x0))
    y_trim = aircraft.get_output_port_y().Eval(_context_at_trim(aircraft, trim))
    deviation = builder.AddNamedSystem("output_deviation", AffineSystem(D=np.eye(4), y0=-y_trim))
    builder.Connect(aircraft.get_output_port_y(), deviation.get_input_port())
    command = builder.AddNamedSystem(
        "reference_command", ReferenceCommand(scenario.reference_command)
    )
    reference = builder.AddNamedSystem(
        "reference_model", ReferenceModel(scenario.reference_model, model.C_matrix)
    )
    builder.Connect(command.get_output_port(), reference.get_input_port())
    if scenario.controller.sample_rate is None:
        block = make_controller(scenario)
    else:
        block = make_discrete_controller(scenario)
    controller = builder.AddNamedSystem("controller", block)
    y0 = aircraft.get_output_port_y().Eval(_context_at_start(aircraft, scenario, trim)) - y_trim
    measured, noise = add_measurement_path(builder, scenario, deviation.get_output_port(), y0)
    builder.Connect(measured, controller.GetInputPort("output"))
    builder.Connect(
        reference.GetOutputPort("reference_output"), controller.GetInputPort("reference_output")
    )
    select = np.zeros((model.n, 12))
    select[np.arange(model.n), list(LINEAR_STATES)] = 1.0
    state = builder.AddNamedSystem("linear_state", AffineSystem(D=select, y0=-select @ trim.x))
    builder.Connect(aircraft.get_state_output_port(), state.get_input_port())
    if CONTROLLER_BLOCKS[kind].reads_plant_state:
        builder.Connect(state.get_output_port(), controller.GetInputPort("state"))
    delayed = add_input_path(builder, scenario, controller.GetOutputPort("control"))
    applied, actuator = _add_actuation(builder, scenario, trim, delayed)
    builder.Connect(applied, aircraft.get_control_input_port())
    wind, source = _add_wind(builder, scenario, trim)
    builder.Connect(wind, aircraft.get_wind_input_port())
    signals = {
        "state": state.get_output_port(),
        "output": deviation.get_output_port(),
        "reference_output": reference.GetOutputPort("reference_output"),
        "reference_state": reference.GetOutputPort("reference_state"),
        "reference_command": command.get_output_port(),
        "tracking_error": controller.GetOutputPort("tracking_error"),
        "control": applied,
        "w_hat": controller.GetOutputPort("w_hat"),
        "aircraft_state": aircraft.get_state_output_port(),
        "wind": wind,
    }
    return SixDofLoop(scenario, trim, aircraft, controller, signals, source, actuator, wind, noise)


def _context_at_start(aircraft, scenario: Scenario, trim: Trim):
    """The aircraft's context at t = 0: its x(0), the steady wind (gust and turbulence are
    zero then), the trim inputs (y does not read them)."""
    context = aircraft.CreateDefaultContext()
    aircraft.get_control_input_port().FixValue(context, trim.inputs)
    wind = np.concatenate([np.asarray(scenario.plant.steady_wind, float), np.zeros(3)])
    aircraft.get_wind_input_port().FixValue(context, wind)
    return context


def _context_at_trim(aircraft, trim: Trim):
    context = aircraft.CreateDefaultContext()
    context.SetContinuousState(trim.x)
    aircraft.get_control_input_port().FixValue(context, trim.inputs)
    aircraft.get_wind_input_port().FixValue(context, np.zeros(6))
    return context
