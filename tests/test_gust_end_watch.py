"""The gust-end witness (d_g = 2H, eq. 51) offered only near the end of the gust.

The per-step monitor watches d_g (loop/limits.py GustEndWatch) and arms the witness when
d_g could reach 2H within GUST_END_LOOKAHEAD; a step that crosses 2H unarmed is undone
and taken again armed. These tests check that the step still ends at d_g = 2H (against
the integral of the logged velocity, an independent computation, and against the witness
offered on every step), that a gust which never ends never arms it, and the sample mask.
"""

from __future__ import annotations

import dataclasses
import sys

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

import drake_osprey.loop.limits as limits
from drake_osprey import add_closed_loop, paper_scenario
from drake_osprey.bench.runner import with_final_time
from drake_osprey.loop.limits import keep_latest_samples
from drake_osprey.loop.run import simulate_diagram
from drake_osprey.simulation import simulate

PAPER = paper_scenario()
SIMULATE_MODULE = sys.modules["drake_osprey.loop.run"]


def _gust(scenario, **changes):
    return scenario.replace(gust=dataclasses.replace(scenario.gust, **changes))


#: scenarios whose gust ends early in a short run: a short gust, and d_g at the airspeed
SHORT_GUST = with_final_time(_gust(PAPER, gust_length=2.0), 3.0)
AIRSPEED = with_final_time(_gust(PAPER, distance_rate="airspeed"), 2.0)


def _run(scenario):
    """The default run, plus d_g [m] at every logged sample (raw log, logging order)."""
    builder = DiagramBuilder()
    loop = add_closed_loop(builder, scenario, signal_ports=False)
    loop.add_loggers(builder)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    result = simulate_diagram(diagram, loop, simulator=simulator)
    log = loop.internals.loggers[0][0].FindLog(simulator.get_context())
    cut = loop.internals.fused.state_slices["gust"].start
    distance = log.data()[cut] + loop.internals.fused.constant_offset[cut]
    return result, log.sample_times().copy(), distance


def _isolation_window(scenario, t):
    """Drake's witness isolation window [s] near time t: about 0.01 x the accuracy
    (drake-notes.md, measured), taken relative to max(1, t) to be safe."""
    return 1e-2 * scenario.simulator.accuracy * max(1.0, abs(t))


def _end_sample(result):
    """Index of the last sample with a nonzero gust disturbance d."""
    active = np.any(result.d != 0.0, axis=1)
    return int(np.flatnonzero(active)[-1])


def test_keep_latest_samples_drops_what_a_resume_logged_again():
    t = np.array([0.0, 1.0, 2.0, 3.0, 2.0, 2.5, 3.5])  # undo at 3.0 back to 2.0
    assert keep_latest_samples(t).tolist() == [1, 1, 0, 0, 1, 1, 1]
    t = np.array([0.0, 1.0, 1.0, 2.0])  # a re-initialization logs 1.0 again
    assert keep_latest_samples(t).tolist() == [1, 0, 1, 1]
    assert keep_latest_samples(np.array([])).size == 0


@pytest.mark.parametrize("lookahead", [limits.GUST_END_LOOKAHEAD, 0.0])
@pytest.mark.parametrize("scenario", [SHORT_GUST, AIRSPEED], ids=["short_gust", "airspeed"])
def test_step_ends_at_the_gust_end(monkeypatch, scenario, lookahead):
    """A step ends at d_g = 2H to the witness isolation (the rate of d_g times Drake's
    isolation window), whether the witness was armed ahead (default look-ahead) or only
    by undoing the step that crossed 2H (look-ahead 0). The end time is the one where
    the trapezoidal integral of the logged rate reaches 2H, and the disturbance is zero
    from there on (eq. 51)."""
    monkeypatch.setattr(limits, "GUST_END_LOOKAHEAD", lookahead)
    result, t_log, distance = _run(scenario)
    two_h = 2.0 * scenario.gust.gust_length
    assert result.extras["gust_end_armed"] == 1
    assert result.extras["gust_end_undone_steps"] == (1 if lookahead == 0.0 else 0)
    assert np.all(np.diff(result.t) > 0)
    k = _end_sample(result)
    t_end = result.t[k]
    rate = result.x[:, scenario.gust.velocity_index]
    if scenario.gust.distance_rate == "airspeed":
        rate = rate + scenario.gust.entry_velocity
    isolation = _isolation_window(scenario, t_end)
    tolerance = 2.0 * np.max(np.abs(rate[: k + 1])) * isolation
    at_end = distance[np.flatnonzero(t_log == t_end)[-1]]
    assert abs(at_end - two_h) <= tolerance, (at_end - two_h, tolerance)
    # independent: the trapezoid of the logged rate from t1 to t_end is 2H
    onset = np.searchsorted(result.t, scenario.gust.onset_time)
    integral = np.trapezoid(rate[onset : k + 1], result.t[onset : k + 1])
    assert integral == pytest.approx(two_h, rel=1e-3)
    assert np.all(result.d[k + 1 :] == 0.0) and k + 1 < result.t.size


@pytest.mark.parametrize("scenario", [SHORT_GUST, AIRSPEED], ids=["short_gust", "airspeed"])
def test_same_gust_end_as_the_witness_on_every_step(monkeypatch, scenario):
    """The lazily armed witness ends the step at the same time as the witness offered on
    every step (watch switched off), to the isolation window, with far fewer callbacks."""
    lazy = simulate(scenario)
    monkeypatch.setattr(SIMULATE_MODULE, "watch_gust_end", lambda diagram, loop: None)
    eager = simulate(scenario)
    assert "gust_end_armed" not in eager.extras
    t_end = eager.t[_end_sample(eager)]
    assert abs(lazy.t[_end_sample(lazy)] - t_end) <= _isolation_window(scenario, t_end)
    assert lazy.python_callbacks < eager.python_callbacks
    for name, value in eager.rms_error().items():
        assert lazy.rms_error()[name] == pytest.approx(value, rel=1e-4), name


def test_paper_run_arms_once_and_keeps_its_rms(monkeypatch):
    """The paper run (gust ends at about 9.4 s): armed once, no step undone, the RMS
    errors those of the witness offered on every step to 0.01%."""
    lazy = simulate(PAPER)
    assert lazy.extras["gust_end_armed"] == 1 and lazy.extras["gust_end_undone_steps"] == 0
    monkeypatch.setattr(SIMULATE_MODULE, "watch_gust_end", lambda diagram, loop: None)
    eager = simulate(PAPER)
    for name, value in eager.rms_error().items():
        assert lazy.rms_error()[name] == pytest.approx(value, rel=1e-4), name
    assert lazy.python_callbacks <= 1.2 * lazy.steps < eager.python_callbacks


def test_gust_that_never_ends_never_arms():
    """A gust too long to end in the run: the end guard is never evaluated at all."""
    scenario = with_final_time(_gust(PAPER, gust_length=1e4), 2.0)
    builder = DiagramBuilder()
    loop = add_closed_loop(builder, scenario, signal_ports=False)
    loop.add_loggers(builder)
    diagram = builder.Build()
    result = simulate_diagram(diagram, loop)
    assert result.extras["gust_end_armed"] == 0
    gust = diagram.GetSubsystemByName("gust_witnesses")  # the lean loop adds it to builder
    assert gust.guard_evaluations == 0
    assert result.t[-1] == pytest.approx(scenario.final_time)
