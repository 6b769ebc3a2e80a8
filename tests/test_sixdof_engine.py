"""The 6-DOF loop on the compiled engine against the Drake path (an independent integrator of
the same Diagram, with the TrajectorySource gust and the RandomSource turbulence), the gust's
closed form against eq. (51) evaluated here, and the domain stop on hand-built states."""

import dataclasses
import math

import numpy as np
import pytest

pytest.importorskip("numba")

from drake_osprey.loop.sixdof import SHIPPED_SCENARIO, trim_of  # noqa: E402
from drake_osprey.scenario import load_scenario  # noqa: E402
from drake_osprey.simulation import engine_unsupported, simulate  # noqa: E402

#: per output: |RMS_compiled - RMS_drake| <= RELATIVE * RMS_drake + ABSOLUTE (rad/s, m/s), both
#: engines at accuracy 1e-5 (the study's first-run cross-check tolerances)
RELATIVE = 1e-3
ABSOLUTE = 1e-6


def _base():
    return load_scenario(SHIPPED_SCENARIO).replace(final_time=5.0)


def _cases():
    base = _base()
    gust = dataclasses.replace(base.gust, enabled=True, onset_time=2.0)
    return {
        "still_air": base,
        "gust": base.replace(gust=gust),
        "moderate_dryden": base.replace(
            plant=dataclasses.replace(base.plant, turbulence="moderate")
        ),
    }


@pytest.mark.parametrize("case", ["still_air", "gust", "moderate_dryden"])
@pytest.mark.slow
def test_sixdof_engine_matches_drake_path(case):
    scenario = _cases()[case]
    assert engine_unsupported(scenario) is None
    compiled = simulate(scenario, engine="compiled")
    drake = simulate(scenario, engine="drake")
    assert compiled.engine == "compiled" and drake.engine != "compiled"
    a, b = compiled.rms_error(), drake.rms_error()
    for output, value in b.items():
        assert value > 0
        assert abs(a[output] - value) <= RELATIVE * value + ABSOLUTE, (output, a[output], value)
    # the 6-DOF state at the end, interpolated to the same time
    end_a = compiled.extras["aircraft_state"][-1]
    end_b = drake.extras["aircraft_state"][-1]
    assert compiled.t[-1] == pytest.approx(drake.t[-1])
    np.testing.assert_allclose(end_a[3:], end_b[3:], rtol=1e-3, atol=1e-4)


def test_gust_expression_is_eq51():
    from pydrake.symbolic import Variable

    from drake_osprey.engine.sixdof_source import gust_expression, gust_stop_times

    scenario = _cases()["gust"]
    t = Variable("t")
    expression = gust_expression(scenario, t)
    V = trim_of(scenario).airspeed
    U, H, t1 = 10.12, 15.24, 2.0
    assert gust_stop_times(scenario) == pytest.approx((t1, t1 + 2 * H / V))
    for time in (0.0, 1.99, 2.0, 2.3, 2.6, t1 + 2 * H / V, 4.0):
        d = V * (time - t1)
        expected = 0.5 * U * (1 - math.cos(math.pi * d / H)) if 0 <= d <= 2 * H else 0.0
        assert expression[0].Evaluate({t: time}) == pytest.approx(expected, abs=1e-12)
        assert expression[1].Evaluate({t: time}) == 0.0


def test_sixdof_stop_finds_the_first_state_out_of_the_domain():
    from drake_osprey.engine.sixdof_run import sixdof_stop

    x = np.zeros((5, 12))
    x[:, 3] = 25.0
    assert sixdof_stop(x, 1e6) is None
    x[3, 7] = math.radians(81.0)
    x[4, 3:6] = 0.5
    assert sixdof_stop(x, 1e6)[0] == 3 and sixdof_stop(x, 1e6)[2] == "theta"
    x[2, 4] = 2e6
    assert sixdof_stop(x, 1e6)[0] == 2 and sixdof_stop(x, 1e6)[2] == "aircraft_state"
    y = np.zeros((3, 12))
    y[:, 3] = 25.0
    y[1, 3] = 0.5
    assert sixdof_stop(y, 1e6)[0] == 1 and sixdof_stop(y, 1e6)[2] == "velocity"


def test_sixdof_transport_delay_stays_on_drake():
    base = _base()
    imperfections = dataclasses.replace(
        base.imperfections, input_delay=0.01, delay_model="transport"
    )
    scenario = base.replace(imperfections=imperfections)
    assert "transport" in engine_unsupported(scenario)


def test_a_sixdof_study_runs_on_the_compiled_engine():
    """The study's engine choice (assign_engines) puts the 6-DOF runs of one structure on the
    engine after its first-run cross-check, and a worker's run of a payload is the engine's."""
    from drake_osprey.studies import engines
    from drake_osprey.studies.worker import run_variation

    engines.forget_checks()
    base = _base()
    other = base.replace(initial_state=(0.5, 0, 0, 0, 0, 0, 0, 0))
    payloads = [{"name": "a"}, {"name": "b"}]
    engines.assign_engines(payloads, [base, other], "compiled")
    assert [p["engine"] for p in payloads] == ["compiled", "compiled"]
    record = {
        **payloads[1],
        "hash": "b",
        "labels": {},
        "backend": "fused",
        "metrics": lambda result: {"engine": result.engine, "rms": result.rms_error()},
    }
    record["scenario"] = other
    out = run_variation(record)
    assert out["status"] == "ok", out["error"]
    assert out["metrics"]["engine"] == "compiled"
    expected = simulate(other, engine="drake").rms_error()
    for output, value in expected.items():
        got = out["metrics"]["rms"][output]
        assert abs(got - value) <= RELATIVE * value + ABSOLUTE


def test_sampled_sixdof_engine_matches_drake_at_the_sample_times():
    """With the controller sampled at 200 Hz both engines end a step at every sample time:
    the tracking errors and inputs there agree, and so do the RMS errors."""
    base = _base()
    controller = dataclasses.replace(base.controller, sample_rate=200.0)
    scenario = base.replace(controller=controller).with_simulator(accuracy=1e-7)
    compiled = simulate(scenario, engine="compiled")
    drake = simulate(scenario, engine="drake")
    assert compiled.engine == "compiled"
    common = np.intersect1d(np.round(compiled.t, 9), np.round(drake.t, 9))
    assert common.size >= 5.0 * 200

    def at_common(result, values):
        rounded = np.round(result.t, 9)
        return np.asarray(values)[[np.flatnonzero(rounded == c)[-1] for c in common]]

    for name in ("e", "u"):
        a = at_common(compiled, getattr(compiled, name))
        b = at_common(drake, getattr(drake, name))
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-6)
    expected = drake.rms_error()
    for output, value in compiled.rms_error().items():
        assert abs(value - expected[output]) <= RELATIVE * expected[output] + ABSOLUTE


@pytest.mark.parametrize("engine", ["compiled", "drake"])
def test_sixdof_run_stops_where_the_drake_monitor_does(engine):
    """A velocity above divergence_bound (the trim's u of about 25 m/s above 20) stops the run
    after its first step on both engines, with the same signal."""
    from drake_osprey.result import SimulationError

    scenario = _base().replace(divergence_bound=20.0)
    with pytest.raises(SimulationError) as caught:
        simulate(scenario, engine=engine)
    assert caught.value.signal == "aircraft_state"
    assert "the 6-DOF state diverged" in str(caught.value)
    assert 0 < caught.value.result.t[-1] <= scenario.simulator.max_step_size


def test_sixdof_gains_are_run_time_inputs_of_one_code():
    """Two gain sets of the robust optimal controller are one structure (the gains are inputs
    p of the code, so a tuning study compiles once), and the run with the other gains still
    matches the Drake path."""
    from drake_osprey.engine.structure import structure_key

    base = _base()
    K = np.array(base.controller.K, dtype=float) * 1.3
    other = base.replace(controller=dataclasses.replace(base.controller, K=tuple(map(tuple, K))))
    assert structure_key(base) == structure_key(other)
    a, b = simulate(other, engine="compiled").rms_error(), simulate(other).rms_error()
    assert a != simulate(base, engine="compiled").rms_error()
    for output, value in b.items():
        assert abs(a[output] - value) <= RELATIVE * value + ABSOLUTE
