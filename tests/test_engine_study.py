"""Studies on the compiled engine: engine choice, the first-run cross-check, callbacks."""

from __future__ import annotations

import dataclasses
import importlib

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import EventStatus
from pydrake.systems.primitives import LinearSystem

import drake_osprey.studies.engines as engine_study
from drake_osprey import paper_scenario
from drake_osprey.bench.callbacks import count_python_callbacks
from drake_osprey.simulation import simulate
from drake_osprey.studies.engines import EngineMismatch, cross_check
from drake_osprey.studies.runner import Variation, run_study

pytest.importorskip("numba")

# the module whose simulate_compiled drake_osprey.simulation.simulate calls
engine_run = importlib.import_module("drake_osprey.engine.run")


@pytest.fixture(scope="module")
def short():
    return paper_scenario().replace(final_time=8.0)


def variations(scenario, count):
    rng = np.random.default_rng(3)
    runs = []
    for i in range(count):
        x0 = scenario.initial_state_vector + rng.uniform(-0.02, 0.02, scenario.model.n)
        runs.append(Variation(f"run{i}", scenario.replace(initial_state=tuple(x0))))
    return runs


def scaled_error(result, factor: float):
    """``result`` with e scaled by ``factor``: its samples and the integrals of e e^T and
    e u^T its RMS comes from (``moments``, s = [e; u])."""
    m = result.scenario.model.m
    scale = np.ones(2 * m)
    scale[:m] = factor
    return dataclasses.replace(
        result, e=factor * result.e, moments=result.moments * np.outer(scale, scale)
    )


def perturbed(scenario):
    """The compiled engine with e (and so its RMS) scaled by 1.002: must be caught."""
    return scaled_error(engine_run.simulate_compiled(scenario), 1.002)


def test_cross_check_passes_and_catches_a_perturbed_engine(short):
    pairs = cross_check(short)
    assert set(pairs) == set(short.model.output_label(i) for i in range(short.model.m))
    with pytest.raises(EngineMismatch, match=r"^engine: the compiled engine's first run"):
        cross_check(short, simulate_compiled=perturbed)


def test_a_perturbed_engine_sends_its_structure_to_drake_with_one_warning(
    short, monkeypatch, tmp_path, capsys
):
    original = engine_run.simulate_compiled
    monkeypatch.setattr(
        engine_run,
        "simulate_compiled",
        lambda scenario: scaled_error(original(scenario), 1.002),
    )
    runs = variations(short, 3)
    study = run_study(runs, tmp_path, max_workers=1, engine="compiled", progress=False)
    assert all(r.ok and r.metrics["engine"] == "drake" for r in study.records)
    expected = run_study(runs, max_workers=1, engine="drake", progress=False)
    for a, b in zip(study.records, expected.records):
        assert a.metrics["rms_error"] == b.metrics["rms_error"]
    warnings = [line for line in capsys.readouterr().err.splitlines() if "warning" in line]
    assert len(warnings) == 1 and "differs from Drake in the RMS error" in warnings[0]
    assert warnings[0].endswith("this structure runs on Drake for the rest of the study")
    (mismatch,) = engine_study.engine_mismatches()
    assert mismatch["run"] == "run0" and "RMS error" in mismatch["message"]


def test_study_engines(short):
    runs = variations(short, 3)
    compiled = run_study(runs, max_workers=1, engine="compiled")
    drake = run_study(runs, max_workers=1, engine="drake")
    auto = run_study(runs, max_workers=1)  # few runs of one structure: already loaded here
    for a, b, c in zip(compiled.records, drake.records, auto.records):
        assert a.ok and b.ok and c.ok
        assert a.metrics["engine"] == "compiled" and b.metrics["engine"] == "drake"
        assert c.metrics["engine"] == "compiled"  # the code is loaded in this process
        for output, value in b.metrics["rms_error"].items():
            assert abs(a.metrics["rms_error"][output] - value) <= max(1e-3 * value, 1e-6)
    with pytest.raises(ValueError, match=r"^engine: must be one of auto, drake, compiled"):
        run_study(runs, max_workers=1, engine="fast")


def test_auto_keeps_small_uncompiled_groups_on_drake(short, monkeypatch):
    monkeypatch.setattr(engine_study, "loaded_structures", lambda: [])
    study = run_study(variations(short, 2), max_workers=1)
    assert [r.metrics["engine"] for r in study.records] == ["drake", "drake"]


def test_callback_counter_counts_a_monitor_per_step():
    """A Python monitor is called once per step: the counter sees exactly those calls and
    no others (the system is C++)."""
    system = LinearSystem(A=[[-1.0]], B=np.zeros((1, 0)), C=[[1.0]], D=np.zeros((1, 0)))
    simulator = Simulator(system)
    calls = []

    def monitor(context):
        calls.append(context.get_time())
        return EventStatus.Succeeded()

    simulator.set_monitor(monitor)
    simulator.get_mutable_context().SetContinuousState([1.0])
    simulator.Initialize()
    calls.clear()  # the call at Initialize is outside AdvanceTo
    _, callbacks, counts = count_python_callbacks(lambda: simulator.AdvanceTo(1.0))
    assert callbacks == len(calls) > 0
    assert list(counts) == ["monitor (test_engine_study.py)"]


def test_callbacks_per_step_of_both_engines(short):
    result, callbacks, _ = count_python_callbacks(simulate, short)
    assert 0 < callbacks <= 10 * result.steps  # the default Drake path has Python guards
    result, callbacks, _ = count_python_callbacks(simulate, short, engine="compiled")
    assert callbacks == 0 and result.steps > 0


def test_monte_carlo_row_engines_agree(short):
    """The benchmark's Monte Carlo row on a few runs: both engines ran every run and agree
    within 0.1% on each."""
    from drake_osprey.bench.engine_bench import monte_carlo

    row = monte_carlo(short, runs=3, workers=(1,))
    assert row["runs"] == 3 and set(row["compiled_s"]) == set(row["drake_s"]) == {1}
    assert "compiled_failed" not in row and "drake_failed" not in row
    assert 0 <= row["max_rms_difference"] <= 1e-3
    assert row["plain_loop_s"] > 0


def _failing_check(scenario, name):
    """A deferred cross-check that reports a mismatch (runs in a forked worker)."""
    return f"engine: the compiled engine's {name} differs from Drake (test)"


def test_pool_study_defers_the_check_and_reruns_a_mismatched_structure_on_drake(
    short, monkeypatch, tmp_path
):
    """With workers the first-run check runs in the pool next to the compiled runs; after a
    mismatch every run of that structure is published from Drake, none from the engine."""
    from drake_osprey.studies.runner import available_cpus

    if available_cpus() < 2:
        pytest.skip("needs two CPUs for a worker pool")
    monkeypatch.setattr(engine_study, "cross_check_task", _failing_check)
    study = run_study(
        variations(short, 4), tmp_path, max_workers=2, engine="compiled", progress=False
    )
    assert all(r.ok and r.metrics["engine"] == "drake" for r in study.records)
    assert len(list(tmp_path.glob("*.json"))) == 4
    (mismatch,) = engine_study.engine_mismatches()
    assert mismatch["message"].endswith("differs from Drake (test)")


def test_pool_study_on_the_compiled_engine_matches_one_worker(short):
    """The deferred check passes and 2 workers give the records of 1 worker."""
    runs = variations(short, 4)
    one = run_study(runs, max_workers=1, engine="compiled", progress=False)
    two = run_study(runs, max_workers=2, engine="compiled", progress=False)
    assert [r.name for r in two.records] == [r.name for r in one.records]
    for a, b in zip(one.records, two.records):
        assert a.ok and b.ok and a.metrics["rms_error"] == b.metrics["rms_error"]


@pytest.fixture
def recorded_checks(monkeypatch):
    """studies.engines with no code generation and every cross-check recorded, not run: the
    list of (scenario, name) it was asked to check."""

    checked = []
    monkeypatch.setattr(engine_study, "_RUNS_SEEN", {})
    monkeypatch.setattr(engine_study, "compiled_loop", lambda scenario: None)
    monkeypatch.setattr(
        engine_study, "cross_check", lambda scenario, name: checked.append((scenario, name))
    )
    return checked


def test_later_groups_are_checked_over_the_horizon(short, recorded_checks):
    """The study's first checked run is compared over its whole final time, the first runs
    of the other groups over LATER_CHECK_HORIZON seconds (with a steady-state window that
    fits), and every group still gets one check."""

    checked = recorded_checks
    other = short.replace(
        controller=dataclasses.replace(short.controller, boundary_layer_width=2e-3)
    )
    scenarios = [short, short, other, other]
    payloads = [{"name": f"run{i}"} for i in range(len(scenarios))]
    engine_study.assign_engines(payloads, scenarios, "compiled")
    assert [p["engine"] for p in payloads] == ["compiled"] * 4
    assert [s.final_time for s, _ in checked] == [8.0, engine_study.LATER_CHECK_HORIZON]
    assert checked[1][0].controller == other.controller
    assert checked[1][0].metrics.steady_state_window <= engine_study.LATER_CHECK_HORIZON
    assert "first 2 s" in checked[1][1]
    assert engine_study.check_scenario(short, 10.0) is short


def test_cross_check_runs_drake_at_the_check_accuracy(short, monkeypatch):
    """Both sides of a check run at CHECK_ACCURACY when the scenario's is coarser (the
    check is of the equations; at 1e-5 Drake's trapezoidal RMS over long steps was the
    less accurate one), at the scenario's own when it is finer."""

    seen = {}

    def fake(scenario, engine):
        seen[engine] = scenario.simulator.accuracy
        return {"pitch_rate": 1.0}, None

    monkeypatch.setattr(engine_study, "_rms_or_failure", fake)
    engine_study.cross_check(short.with_simulator(accuracy=1e-5))
    assert seen == {"drake": engine_study.CHECK_ACCURACY, "compiled": engine_study.CHECK_ACCURACY}
    engine_study.cross_check(short.with_simulator(accuracy=1e-9))
    assert seen == {"drake": 1e-9, "compiled": 1e-9}


def test_a_gap_that_closes_at_the_recheck_accuracy_passes(short, monkeypatch):
    """A check that fails at CHECK_ACCURACY is run again at RECHECK_ACCURACY: a gap that
    closes there (the integrators', on a non-smooth loop) passes, one that stays (the
    equations') fails, naming both accuracies."""

    seen = []

    def fake(scenario, engine):
        accuracy = scenario.simulator.accuracy
        seen.append((engine, accuracy))
        gap = {"closing": 1e3 * accuracy, "staying": 0.01}[kind]  # relative
        return {"pitch_rate": 0.31 * (1.0 + (gap if engine == "compiled" else 0.0))}, None

    monkeypatch.setattr(engine_study, "_rms_or_failure", fake)
    kind = "closing"  # 1% at 1e-5, 0.01% at 1e-7
    engine_study.cross_check(short.with_simulator(accuracy=1e-4))
    check, recheck = engine_study.CHECK_ACCURACY, engine_study.RECHECK_ACCURACY
    assert seen == [
        ("drake", check),
        ("compiled", check),
        ("drake", recheck),
        ("compiled", recheck),
    ]
    kind = "staying"
    with pytest.raises(EngineMismatch, match=rf"at accuracy {recheck:g} \(at {check:g}: "):
        engine_study.cross_check(short.with_simulator(accuracy=1e-4))


def test_cross_check_of_two_unstable_runs_is_inconclusive(short, monkeypatch):
    """Two runs far outside any specification (RMS above INCONCLUSIVE_RMS on both engines)
    are not compared; one stable and one unstable run still stop the study."""

    values = {"drake": 165.0, "compiled": 168.5}
    monkeypatch.setattr(
        engine_study, "_rms_or_failure", lambda s, engine: ({"roll_rate": values[engine]}, None)
    )
    assert engine_study.cross_check(short) == {}
    values["drake"] = 0.5
    with pytest.raises(EngineMismatch):
        engine_study.cross_check(short)


def test_a_structure_is_checked_once_per_process(short, recorded_checks):
    """A second study (another assign_engines call) of an already checked structure runs
    no second check, another structure is checked, and forget_checks starts over."""

    checked = recorded_checks
    other = short.replace(
        controller=dataclasses.replace(short.controller, boundary_layer_width=2e-3)
    )
    for scenarios in ([short, short], [short, short], [short, other]):
        payloads = [{"name": f"run{i}"} for i in range(len(scenarios))]
        engine_study.assign_engines(payloads, scenarios, "compiled")
        assert [p["engine"] for p in payloads] == ["compiled"] * len(scenarios)
    assert [s.controller for s, _ in checked] == [short.controller, other.controller]
    assert checked[1][0].final_time == engine_study.LATER_CHECK_HORIZON  # not the first
    engine_study.forget_checks()
    engine_study.assign_engines([{"name": "again"}], [short], "compiled")
    assert len(checked) == 3 and checked[2][0].final_time == short.final_time


def test_payload_scenario_pickles_to_an_equal_scenario(short):
    """A worker gets the run's own Scenario through pickle: equal to the one sent (every
    field, the SimulatorConfig's too), and the payload's scenario wins over any text."""
    import pickle

    a = short.replace(controller=dataclasses.replace(short.controller, sample_rate=1000.0))
    b = a.with_simulator(accuracy=1e-7, integration_scheme="runge_kutta5")
    for scenario in (short, a, b):
        back = pickle.loads(pickle.dumps(scenario))
        assert back == scenario and back.to_yaml() == scenario.to_yaml()
        assert back.simulator.integration_scheme == scenario.simulator.integration_scheme
    assert pickle.loads(pickle.dumps(b)) != a  # the simulator settings are compared
    payload = {"scenario": b, "scenario_yaml": a.to_yaml()}
    assert engine_study.scenario_from_payload(payload) is b
    assert engine_study.scenario_from_payload({"scenario_yaml": a.to_yaml()}) == a


def test_auto_compiles_sampled_groups_by_their_sample_events(short, monkeypatch, recorded_checks):
    """Two runs of a discrete-time controller: on Drake when their sample events
    (final_time x f_s, summed) are below SAMPLE_EVENTS_TO_COMPILE, compiled from there on."""

    monkeypatch.setattr(engine_study, "loaded_structures", lambda: [])
    sampled = short.replace(controller=dataclasses.replace(short.controller, sample_rate=200.0))
    assert engine_study.sample_events(sampled) == short.final_time * 200.0
    for threshold, expected in ((4 * short.final_time * 200.0, "drake"), (1.0, "compiled")):
        monkeypatch.setattr(engine_study, "SAMPLE_EVENTS_TO_COMPILE", threshold)
        payloads = [{"name": "a"}, {"name": "b"}]
        engine_study.assign_engines(payloads, [sampled, sampled], "auto")
        assert [p["engine"] for p in payloads] == [expected, expected]


def test_auto_counts_a_structure_over_the_calls_of_a_study(short, monkeypatch, recorded_checks):
    """A study made of several calls (the bisection levels of a sweep, each with fewer
    runs than pay back a compilation): its first call runs on Drake, the first one that
    brings the structure's count to the threshold and every later one on the engine;
    another structure counts from zero, and forget_checks starts over."""

    monkeypatch.setattr(engine_study, "loaded_structures", lambda: [])
    other = short.replace(
        controller=dataclasses.replace(short.controller, boundary_layer_width=2e-3)
    )

    def engines(scenarios):
        payloads = [{"name": f"run{i}"} for i in range(len(scenarios))]
        engine_study.assign_engines(payloads, scenarios, "auto", min_runs=5)
        return [p["engine"] for p in payloads]

    assert engines([short] * 3) == ["drake"] * 3
    assert engines([short] * 2 + [other] * 2) == ["compiled"] * 2 + ["drake"] * 2
    assert engines([short]) == ["compiled"]
    engine_study.forget_checks()
    assert engines([short] * 3) == ["drake"] * 3
