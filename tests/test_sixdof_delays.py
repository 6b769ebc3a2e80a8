"""The 6-DOF loop's delays are true delays: with the sampled controller, n whole samples
(u_k reaches the aircraft on [t_(k+n), t_(k+n+1))); with the continuous controller,
output(t) = u(t - T). Both read here off the controller's output and the aircraft's control
input in one Drake run."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_osprey.loop.sixdof import SHIPPED_SCENARIO, add_sixdof_loop
from drake_osprey.scenario import load_scenario


def _command_and_applied(overrides, times):
    """The controller's u and the aircraft's control input (both m entries) at ``times``."""
    scenario = load_scenario(
        SHIPPED_SCENARIO, overrides=("plant.actuator_limits=false", *overrides)
    )
    builder = DiagramBuilder()
    loop = add_sixdof_loop(builder, scenario)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    ApplySimulatorConfig(scenario.simulator, simulator)
    context = simulator.get_mutable_context()
    context.SetAccuracy(scenario.simulator.accuracy)  # the reference's witnesses need it
    simulator.Initialize()
    command_port = loop.controller.GetOutputPort("control")
    applied_port = loop.aircraft.get_control_input_port()
    command, applied = [], []
    for t in times:
        simulator.AdvanceTo(t)
        command.append(command_port.Eval(loop.controller.GetMyContextFromRoot(context)))
        applied.append(applied_port.Eval(loop.aircraft.GetMyContextFromRoot(context)))
    return np.array(command), np.array(applied)


def test_sampled_controller_input_delay_is_whole_samples():
    rate, n = 200.0, 3
    h = 1.0 / rate
    times = (np.arange(120) + 0.5) * h  # mid-sample: u_k is held on [t_k, t_(k+1))
    command, applied = _command_and_applied(
        (f"controller.sample_rate={rate:g}", f"imperfections.input_delay={n * h:.9g}"), times
    )
    assert np.abs(command).max() > 1e-3  # the controller acts
    np.testing.assert_array_equal(applied[:n], 0.0)  # u before t = 0
    np.testing.assert_array_equal(applied[n:], command[:-n])


@pytest.mark.parametrize("delay_steps", [13, 40])
def test_continuous_controller_input_delay_is_a_transport_delay(delay_steps):
    dt = 1e-3
    times = np.arange(1, 301) * dt  # the steps end on this grid, so t - T is a recorded point
    command, applied = _command_and_applied(
        (
            f"imperfections.input_delay={delay_steps * dt:.9g}",
            "imperfections.delay_model=transport",
        ),
        times,
    )
    k = delay_steps
    assert np.abs(command).max() > 1e-3
    np.testing.assert_array_equal(applied[: k - 1], 0.0)  # u before t = 0, until t = T
    # output(t_j) = u(t_j - T) = u(t_(j - k)), the cubic through recorded points at a node
    scale = np.abs(command).max()
    np.testing.assert_allclose(applied[k:], command[:-k], rtol=0, atol=1e-9 * scale)
