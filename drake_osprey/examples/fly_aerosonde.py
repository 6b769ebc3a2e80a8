"""Example: the 6-DOF Aerosonde block in your own Drake Diagram (no drake_osprey loop
builder).

Wires by hand, with Drake primitives: :class:`~drake_osprey.systems.aircraft6dof
.FixedWingAircraft` trimmed at 25 m/s, its output minus the trim output (``AffineSystem``),
an airspeed command of +2 m/s (``ConstantVectorSource``), the package's
``RobustOptimalController`` block given only D of Lemma 1 on C B (from Drake's
``Linearize``), the trim inputs added (``AffineSystem``), deflection limits
(``Saturation``) and light Dryden turbulence (``RandomSource`` -> ``LinearSystem``) into
the aircraft's wind port; logs with
``LogVectorOutput`` and prints how the airspeed and the pitch angle settle.

Ports of the block (units): inputs ``control`` (elevator rad, throttle in [0, 1], aileron
rad, rudder rad) and ``wind`` (steady north, east, down m/s; gust along body x, y, z m/s);
outputs ``state`` (p_n, p_e, p_d m; u, v, w m/s; phi, theta, psi rad; p, q, r rad/s) and
``output`` (q rad/s, Va m/s, p rad/s, r rad/s).

Run: ``python -m drake_osprey.examples.fly_aerosonde``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["build", "main"]


def build(airspeed_step: float = 2.0, turbulence: str = "light", seed: int = 0):
    """(diagram, aircraft, loggers, trim): the hand-built loop; ``airspeed_step`` in m/s."""
    from pydrake.common import RandomDistribution
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import (
        AffineSystem,
        ConstantVectorSource,
        LinearSystem,
        LogVectorOutput,
        Multiplexer,
        RandomSource,
        Saturation,
    )

    from drake_osprey.aircraft.dryden import dryden_filters, dryden_turbulence
    from drake_osprey.aircraft.linear import linearize_at_trim
    from drake_osprey.aircraft.parameters import aerosonde
    from drake_osprey.aircraft.trim import trim_level_flight
    from drake_osprey.lemma1 import sdu_factorize
    from drake_osprey.loop.sixdof import SHIPPED_SCENARIO
    from drake_osprey.scenario import load_scenario
    from drake_osprey.systems.aircraft6dof import FixedWingAircraft
    from drake_osprey.systems.robust_controller import RobustOptimalController

    P = aerosonde()
    trim = trim_level_flight(P, 25.0, 100.0)
    lin = linearize_at_trim(P, trim)
    _, D, _ = sdu_factorize(lin.C @ lin.B)  # all the controller knows of the aircraft
    gains = load_scenario(SHIPPED_SCENARIO)  # the Aerosonde's gains and weights

    builder = DiagramBuilder()
    aircraft = builder.AddNamedSystem("aircraft", FixedWingAircraft(P, trim.x))
    y_trim = np.array([0.0, trim.airspeed, 0.0, 0.0])
    deviation = builder.AddNamedSystem("deviation", AffineSystem(D=np.eye(4), y0=-y_trim))
    reference = builder.AddNamedSystem(
        "reference", ConstantVectorSource(np.array([0.0, airspeed_step, 0.0, 0.0]))
    )
    controller = builder.AddNamedSystem(
        "controller", RobustOptimalController(D, gains.controller, gains.weights)
    )
    limits = P.actuator_limits
    saturation = builder.AddNamedSystem(
        "limits", Saturation(np.array(limits.lower), np.array(limits.upper))
    )
    builder.Connect(aircraft.get_output_port_y(), deviation.get_input_port())
    builder.Connect(deviation.get_output_port(), controller.GetInputPort("output"))
    builder.Connect(reference.get_output_port(), controller.GetInputPort("reference_output"))
    # the trim inputs fed forward (your Diagram knows the trim; without them the
    # controller's integral action finds them, at the cost of a pitch-angle offset)
    feedforward = builder.AddNamedSystem("trim_inputs", AffineSystem(D=np.eye(4), y0=trim.inputs))
    builder.Connect(controller.GetOutputPort("control"), feedforward.get_input_port())
    builder.Connect(feedforward.get_output_port(), saturation.get_input_port())
    builder.Connect(saturation.get_output_port(), aircraft.get_control_input_port())
    # wind: no steady wind, Dryden turbulence along the body axes
    period = 0.01
    A, B, C, Dd = dryden_filters(dryden_turbulence(turbulence, 100.0), trim.airspeed)
    noise = builder.AddNamedSystem("noise", RandomSource(RandomDistribution.kGaussian, 3, period))
    filters = builder.AddNamedSystem("dryden", LinearSystem(A, B / np.sqrt(period), C, Dd))
    still = builder.AddNamedSystem("steady_wind", ConstantVectorSource(np.zeros(3)))
    wind = builder.AddNamedSystem("wind", Multiplexer([3, 3]))
    builder.Connect(noise.get_output_port(), filters.get_input_port())
    builder.Connect(still.get_output_port(), wind.get_input_port(0))
    builder.Connect(filters.get_output_port(), wind.get_input_port(1))
    builder.Connect(wind.get_output_port(), aircraft.get_wind_input_port())
    loggers = {
        "output": LogVectorOutput(deviation.get_output_port(), builder),
        "state": LogVectorOutput(aircraft.get_state_output_port(), builder),
        "control": LogVectorOutput(saturation.get_output_port(), builder),
    }
    diagram = builder.Build()
    return diagram, (noise, seed), loggers, trim


def main(final_time: float = 10.0) -> int:
    """Flies the hand-built loop for ``final_time`` s and prints the result; returns 0."""
    from pydrake.common import RandomGenerator
    from pydrake.systems.analysis import Simulator

    diagram, (noise, seed), loggers, trim = build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    noise.SetRandomContext(noise.GetMyMutableContextFromRoot(context), RandomGenerator(seed))
    simulator.get_mutable_integrator().set_target_accuracy(1e-5)
    simulator.AdvanceTo(final_time)
    t = loggers["output"].FindLog(context).sample_times()
    y = loggers["output"].FindLog(context).data()
    x = loggers["state"].FindLog(context).data()
    u = loggers["control"].FindLog(context).data()
    last = t >= final_time - 2.0
    print(f"trim: alpha {trim.alpha:.4f} rad, inputs {np.round(trim.inputs, 4)}")
    print(f"airspeed change over the last 2 s: {y[1, last].mean():+.3f} m/s (command +2)")
    print(f"pitch angle change: {x[7, -1] - trim.x[7]:+.4f} rad; throttle {u[1, -1]:.3f}")
    print(f"{t.size} logged steps")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
