"""The loop a user composes is the loop the package runs: ``add_closed_loop`` in the user's
own builder, a plain Drake ``Simulator`` and ``configure_simulator`` give the same
trajectory as ``osp.simulate`` for every imperfection and for the sampled controller."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

import drake_osprey as osp
from drake_osprey.scenario import load_scenario

FINAL_TIME = 1.5  # s: past the first reference switch (t = 1 s)
SHORT = [("final_time", FINAL_TIME), ("metrics.steady_state_window", 0.5)]

#: one scenario per imperfection (and the discrete-time controller), each alone
CASES = {
    "sample_rate": [("controller.sample_rate", 1000.0)],
    "discrete_input_delay": [
        ("controller.sample_rate", 1000.0),
        ("imperfections.input_delay", 0.002),
    ],
    "discrete_measurement_delay": [
        ("controller.sample_rate", 1000.0),
        ("imperfections.measurement_delay", 0.001),
    ],
    "transport_input_delay": [("imperfections.input_delay", 0.002)],
    "transport_measurement_delay": [("imperfections.measurement_delay", 0.002)],
    "pade_input_delay": [
        ("imperfections.input_delay", 0.002),
        ("imperfections.delay_model", "pade"),
    ],
    "pade_measurement_delay": [
        ("imperfections.measurement_delay", 0.002),
        ("imperfections.delay_model", "pade"),
    ],
    "noise": [("imperfections.noise_std", [1e-3, 1e-2, 1e-3, 1e-3])],
    "saturation": [("imperfections.saturation", [0.01, 100.0, 1.0, 14.0])],
    "rate_limit": [("imperfections.rate_limit", [10.0, 1000.0, 10.0, 140.0])],
    "actuator_lag": [("imperfections.actuator_time_constant", 0.02)],
    "parameter_uncertainty": [("imperfections.parameter_uncertainty", 0.1)],
    "gust_factor": [("imperfections.gust_factor", 2.0)],
}


def _scenario(case: str):
    return load_scenario(overrides=SHORT + CASES[case])


def _composed_run(scenario, backend: str):
    """The user's way: the loop in their own builder, loggers of their own, a plain
    Simulator configured by configure_simulator, AdvanceTo."""
    builder = DiagramBuilder()
    loop = osp.add_closed_loop(builder, scenario, backend=backend)
    loggers = {
        name: LogVectorOutput(loop.get_output_port(name), builder)
        for name in ("state", "control", "tracking_error")
    }
    diagram = builder.Build()
    simulator = Simulator(diagram)
    osp.configure_simulator(simulator, loop)
    simulator.AdvanceTo(scenario.final_time)
    context = simulator.get_context()
    logs = {name: logger.FindLog(context) for name, logger in loggers.items()}
    return logs


#: every case on the default backend, and the continuous-time ones on the Python blocks too
#: (the sampled ones there cost a Python event per sample, and test the same wiring)
RUNS = [(case, "fused") for case in sorted(CASES)] + [
    (case, "python") for case in ("saturation", "pade_input_delay", "parameter_uncertainty")
]


@pytest.mark.parametrize(("case", "backend"), RUNS)
def test_composed_loop_runs_the_scenario_that_simulate_runs(case, backend):
    """The same x(t), applied u(t) and true e(t) at the end of the run, both ways, within
    the integrators' accuracy (both are error-controlled at the scenario's accuracy, with
    different loggers and monitors, so their steps may differ slightly)."""
    scenario = _scenario(case)
    result = osp.simulate(scenario, backend=backend)
    logs = _composed_run(scenario, backend)
    assert logs["state"].sample_times()[-1] == pytest.approx(FINAL_TIME, abs=1e-12)
    for name, ours in (("state", result.x), ("control", result.u), ("tracking_error", result.e)):
        composed = logs[name].data()[:, -1]
        scale = max(1.0, float(np.max(np.abs(ours))))
        np.testing.assert_allclose(composed, ours[-1], rtol=1e-4, atol=1e-5 * scale, err_msg=name)


def test_composed_loop_saturates_the_input():
    """With imperfections.saturation at 0.01 on the elevator, the composed loop's applied
    elevator command never exceeds 0.01 (a property of the saturation, not a comparison),
    and the composed loop is not the unsaturated one (whose elevator goes well past it)."""
    scenario = _scenario("saturation")
    logs = _composed_run(scenario, "fused")
    elevator = logs["control"].data()[0]
    assert np.max(np.abs(elevator)) <= 0.01 + 1e-12
    free = osp.simulate(load_scenario(overrides=SHORT))
    assert np.max(np.abs(free.u[:, 0])) > 0.1


def test_composed_loop_at_100_hz_diverges_as_simulate_does():
    """At 100 Hz the paper's gains are unstable: the composed loop's tracking error grows
    past the divergence bound as simulate's does (simulate stops with SimulationError)."""
    scenario = load_scenario(
        overrides=[
            ("final_time", 1.0),
            ("metrics.steady_state_window", 0.5),
            ("controller.sample_rate", 100.0),
        ]
    )
    with pytest.raises(osp.SimulationError, match="diverged"):
        osp.simulate(scenario)
    with pytest.raises(RuntimeError, match="diverged|divergence_bound"):
        _composed_run(scenario, "fused")


def test_composed_imperfect_loop_refuses_what_it_cannot_build():
    """The control and output_feedback connections carry the imperfections, and the
    imperfect loop designs its controllers on the scenario itself: one-line errors."""
    scenario = _scenario("saturation")
    with pytest.raises(ValueError, match=r"connect: \['control'\] carry the imperfections"):
        osp.add_closed_loop(DiagramBuilder(), scenario, connect={"control": False})
    with pytest.raises(ValueError, match="design: "):
        osp.add_closed_loop(DiagramBuilder(), scenario, design=scenario)


def test_composed_imperfect_loop_leaves_other_connections_open():
    """An imperfect loop still leaves the other connections open for the user's blocks."""
    scenario = _scenario("saturation")
    loop = osp.add_closed_loop(DiagramBuilder(), scenario, connect={"disturbance": False})
    assert loop.open_connections == ("disturbance",)
    assert loop.get_input_port("disturbance").size() == scenario.model.n
