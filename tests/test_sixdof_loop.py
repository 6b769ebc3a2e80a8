"""The paper's controller around the nonlinear 6-DOF aircraft: to first order it is the loop
around the linearized aircraft (small commands), and it is not for large ones; the shipped
scenario runs from the command line."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest

from drake_osprey.loop.sixdof import SHIPPED_SCENARIO
from drake_osprey.scenario import ReferenceSchedule, load_scenario
from drake_osprey.simulation import SimulationError, simulate


def _scaled(scenario, k: float):
    channels = tuple(
        tuple(dataclasses.replace(s, offset=s.offset * k, amplitude=s.amplitude * k) for s in c)
        for c in scenario.reference_command.channels
    )
    return scenario.replace(reference_command=ReferenceSchedule(channels=channels))


@pytest.fixture(scope="module")
def base():
    # trim fed forward and no actuators: the 6-DOF loop starts where the linear one does
    return load_scenario(
        SHIPPED_SCENARIO,
        overrides=[
            "plant.trim_feedforward=true",
            "plant.actuator_limits=false",
            "final_time=6.0",
            "metrics.steady_state_window=1.0",
        ],
    )


def _difference(scenario):
    """Per output (q, Va, p): max |y_6dof - y_linear| / max |y_m| over the run."""
    linear = simulate(scenario.replace(plant=dataclasses.replace(scenario.plant, kind="linear")))
    nonlinear = simulate(scenario)
    grid = np.linspace(0.0, scenario.final_time, 601)

    def on_grid(result, signal):
        values = getattr(result, signal)
        return np.array([np.interp(grid, result.t, values[:, i]) for i in range(3)])

    gap = np.abs(on_grid(nonlinear, "y") - on_grid(linear, "y")).max(axis=1)
    return gap / np.abs(on_grid(linear, "y_m")).max(axis=1)


def test_small_commands_match_the_linearized_loop(base):
    assert np.all(_difference(_scaled(base, 0.1)) < 0.03)


def test_large_commands_depart_from_the_linearized_loop(base):
    difference = _difference(_scaled(base, 10.0))
    assert difference[0] > 0.15  # pitch rate (about 0.24; 0.006 at a tenth of the command)
    # thirty times the command pitches the aircraft past 80 deg: the 6-DOF run stops
    with pytest.raises(SimulationError, match="pitch angle"):
        simulate(_scaled(base, 30.0))


def test_simulate_command_flies_the_shipped_scenario(tmp_path):
    out = tmp_path / "run"
    subprocess.run(
        [sys.executable, "-m", "drake_osprey.cli", "simulate", "--scenario", "aerosonde_6dof",
         "--final-time", "6", "--out", str(out)],
        check=True,
        timeout=300,
        capture_output=True,
    )  # fmt: skip
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenario"]["plant"]["kind"] == "fixed_wing_6dof"
    assert (out / "figure_1_velocity.png").is_file() and (out / "trajectory.csv").is_file()


def test_initial_state_is_a_deviation_from_trim(base):
    from drake_osprey.loop.sixdof import trim_of

    x0 = (1.0, 0.0, 0.1, 0.0, 0.0, 0.05, 0.0, 0.02)  # u, w, q, theta, v, p, r, phi
    scenario = base.replace(initial_state=x0).shortened(0.5)
    result = simulate(scenario)
    full = result.extras["aircraft_state"][0]
    trim = trim_of(scenario)
    np.testing.assert_allclose(result.x[0], x0, atol=1e-12)
    assert full[3] == pytest.approx(trim.x[3] + 1.0) and full[6] == pytest.approx(0.02)
    assert result.y[0][0] == pytest.approx(0.1)  # q deviation
