"""Whole-sample delays on the closed loop against an independent sampled simulation.

A delay of n samples applies u_k at t_(k+n) (input) and gives the controller y(t_(k-n)) at t_k
(measurement), on the Drake path and on the compiled engine. The reference is the paper's loop
written independently in numpy (``paper_reference.PaperLoop``), driven here: fixed-step RK4
between samples, the robust optimal controller of eq. (23-24) evaluated at every sample
t_k = k h with forward-Euler integrals and its u held (zero-order hold), u_k applied on
[t_(k+n), t_(k+n+1)) (input delay) and y(t_(k-n)) read at t_k (measurement delay); before
t = 0, u = 0 and y = y(0).
"""

from __future__ import annotations

import numpy as np
import pytest
from paper_reference import sampled_run

import drake_osprey as osp
from drake_osprey.result import SimulationError
from drake_osprey.scenario import load_scenario

#: the Drake path's accuracy here: the samples bound its steps, so a tight one costs little
ACCURACY = 1e-7
#: e at the samples, Drake path (error-controlled RK3 at ACCURACY) against the reference:
#: |difference| <= ATOL + RTOL max_i |e_i| at each sample (a diverging loop amplifies the
#: integrators' errors with its growth)
ATOL, RTOL = 1e-6, 1e-3
#: |e| below which both runs are compared (a diverging run is compared until it grows)
COMPARED_UP_TO = 2.0
SHORT = 2.5  # s: past the pitch-rate step at 2 s


def _scenario(
    rate, input_samples=0, measurement_samples=0, final_time=SHORT, window=1.0, accuracy=ACCURACY
):
    return load_scenario(
        overrides=[
            ("controller.sample_rate", float(rate)),
            ("imperfections.input_delay", input_samples / rate),
            ("imperfections.measurement_delay", measurement_samples / rate),
            ("final_time", final_time),
            ("metrics.steady_state_window", window),
            ("simulator.accuracy", accuracy),
        ]
    )


def _run(scenario, engine="drake"):
    """(result, diverged) of the package's run."""
    try:
        return osp.simulate(scenario, engine=engine), False
    except SimulationError as err:
        return err.result, True


def _at_samples(result, times):
    return np.column_stack([np.interp(times, result.t, result.e[:, i]) for i in range(4)])


def _difference(result, times, errors):
    """max over the samples where both runs are still small of
    |e_package - e_reference| / (ATOL + RTOL max_i |e_reference,i|) per sample: below 1 means
    they agree."""
    keep = np.all(np.abs(errors) < COMPARED_UP_TO, axis=1) & (times <= result.t[-1])
    mine = _at_samples(result, times[keep])
    both = np.all(np.abs(mine) < COMPARED_UP_TO, axis=1)
    reference = errors[keep][both]
    return float(
        np.max(
            np.abs(mine[both] - reference)
            / (ATOL + RTOL * np.abs(reference).max(axis=1, keepdims=True))
        )
    )


CASES = [(rate, 0, 0) for rate in (1000.0, 500.0)] + [
    (rate, n_in, n_meas)
    for rate in (1000.0, 500.0)
    for n in (1, 2)
    for n_in, n_meas in ((n, 0), (0, n))
]


@pytest.mark.parametrize(
    "rate, input_samples, measurement_samples",
    CASES,
    ids=[f"{r:g}Hz-input{i}-measurement{m}" for r, i, m in CASES],
)
def test_sampled_loop_with_whole_sample_delays_matches_independent_simulation(
    rate, input_samples, measurement_samples
):
    scenario = _scenario(rate, input_samples, measurement_samples)
    result, diverged = _run(scenario)
    times, errors = sampled_run(scenario, rate, SHORT, input_samples, measurement_samples)
    reference_diverged = bool(np.any(np.abs(errors[-1]) >= COMPARED_UP_TO)) or (
        times[-1] < SHORT - 1e-9
    )
    assert diverged == reference_diverged
    assert _difference(result, times, errors) < 1.0
    # one sample more on the delayed path: far outside the tolerance (the test can fail)
    late = sampled_run(
        scenario,
        rate,
        SHORT,
        input_samples + (input_samples > 0 or measurement_samples == 0),
        measurement_samples + (measurement_samples > 0),
    )
    assert _difference(result, *late) > 100.0


def test_500_hz_with_one_sample_input_delay_tracks_like_the_independent_simulation():
    """simulate --set controller.sample_rate=500 --set imperfections.input_delay=0.002: the
    whole 20 s run tracks, its tail max |e| per output within 10% of the reference's."""
    scenario = _scenario(500.0, 1, 0, final_time=20.0, window=5.0, accuracy=1e-5)  # the CLI's
    result = osp.simulate(scenario)
    times, errors = sampled_run(scenario, 500.0, 20.0, 1, 0)
    tail = times >= 15.0
    reference_tail = np.max(np.abs(errors[tail]), axis=0)
    package_tail = np.array(list(result.max_steady_state_error().values()))
    assert np.all(reference_tail < 5e-3)  # it tracks
    np.testing.assert_allclose(package_tail, reference_tail, rtol=0.10)


def test_compiled_engine_applies_whole_sample_delays_like_the_independent_simulation():
    pytest.importorskip("numba")
    scenario = _scenario(1000.0, 2, 1)
    result, diverged = _run(scenario, engine="compiled")
    assert result.engine == "compiled" and not diverged
    times, errors = sampled_run(scenario, 1000.0, SHORT, 2, 1)
    assert _difference(result, times, errors) < 10.0  # the engine's DP5 at its own accuracy
    assert _difference(result, *sampled_run(scenario, 1000.0, SHORT, 3, 1)) > 1000.0


def test_compiled_measurement_delay_starts_at_each_runs_own_y0():
    """x(0) is a run-time input of the sampled loop's code: a measurement-delay buffer
    starts at the run's y(0) = C x(0), not at the compiled scenario's."""
    pytest.importorskip("numba")
    from drake_osprey.engine.structure import compiled_loop, structure_key

    base = _scenario(1000.0, 0, 1)
    other = base.replace(initial_state=(0.5, 0.05, -0.1, 0.0, 0.02, -0.1, 0.3, 0.0))
    assert structure_key(other) == structure_key(base)
    code = compiled_loop(base)  # generated from base's x(0)
    assert compiled_loop(other) is code
    result, diverged = _run(other, engine="compiled")
    assert result.engine == "compiled" and not diverged
    times, errors = sampled_run(other, 1000.0, SHORT, 0, 1)
    assert _difference(result, times, errors) < 10.0
