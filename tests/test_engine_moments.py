"""The compiled engine's integrals of e and u (``SimulationResult.moments``) and the metrics
taken from them, against independent quadratures of the same run's dense samples and
closed forms."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from drake_osprey import paper_scenario
from drake_osprey.engine.run import EngineParameters, simulate_compiled
from drake_osprey.metrics import (
    mean_squared_error,
    mean_squared_from_moments,
    performance_index,
    performance_index_from_moments,
    rms_error,
    rms_from_moments,
)
from drake_osprey.result import SimulationError

pytest.importorskip("numba")

#: dense samples for the reference trapezoid (s). On the 6 s run its moments differ from a
#: trapezoid over 0.05 ms samples by at most 8.5e-7 (relative to sqrt(M_aa M_bb)), the
#: engine's by 2.9e-7, a trapezoid over the step ends alone by 8.7e-4
DENSE = 1e-4


@pytest.fixture(scope="module")
def short():
    return paper_scenario().replace(final_time=6.0)


@pytest.fixture(scope="module")
def runs(short):
    """(step ends only, the same run with dense samples DENSE apart)."""
    coarse = simulate_compiled(short)
    dense = simulate_compiled(short, EngineParameters(sample_spacing=DENSE))
    return coarse, dense


def _trapezoid_moments(result) -> np.ndarray:
    s = np.hstack([result.e, result.u])
    return np.trapezoid(s[:, :, None] * s[:, None, :], result.t, axis=0)


def test_moments_equal_a_fine_trapezoid(runs):
    """int [e;u][e;u]^T dt by the engine's Gauss quadrature equals numpy's trapezoid over
    samples 0.1 ms apart of the same run (same steps: the samples do not change them)."""
    coarse, dense = runs
    assert coarse.steps == dense.steps and coarse.t.size == coarse.steps + 1
    np.testing.assert_array_equal(coarse.moments, dense.moments)
    reference = _trapezoid_moments(dense)
    scale = np.sqrt(np.outer(np.diag(reference), np.diag(reference)))
    np.testing.assert_array_less(np.abs(coarse.moments - reference), 1e-5 * scale + 1e-15)
    # the trapezoid over the step ends alone is visibly worse: the reason for the integrals
    step_ends = _trapezoid_moments(coarse)
    m = coarse.scenario.model.m
    diagonal = slice(0, m)
    worst_ends = np.max(np.abs(np.diag(step_ends - reference)[diagonal]))
    worst_gauss = np.max(np.abs(np.diag(coarse.moments - reference)[diagonal]))
    assert worst_gauss < 0.1 * worst_ends


def test_metrics_come_from_the_moments(runs):
    """RMS, MSE and both J's of the result equal the trapezoidal metrics of the dense
    samples (drake_osprey.metrics, the Drake path's definitions) to 1e-5 relative."""
    coarse, dense = runs
    scenario = coarse.scenario
    rms = rms_error(dense.t, dense.e)
    got = np.array(list(coarse.rms_error().values()))
    np.testing.assert_allclose(got, rms, rtol=1e-5)
    assert coarse.mean_squared_error() == pytest.approx(
        mean_squared_error(dense.t, dense.e), rel=1e-5
    )
    Q, R = scenario.weights.Q_matrix, scenario.weights.R_matrix
    u_bar = -dense.e @ np.linalg.inv(R).T  # eq. 19
    assert coarse.performance_index("u_bar") == pytest.approx(
        performance_index(dense.t, dense.e, u_bar, Q, R), rel=1e-5
    )
    assert coarse.performance_index("u") == pytest.approx(
        performance_index(dense.t, dense.e, dense.u, Q, R), rel=1e-5
    )
    # without the integrals the result falls back to the trapezoid over its samples
    plain = dataclasses.replace(dense, moments=None)
    np.testing.assert_allclose(np.array(list(plain.rms_error().values())), rms, rtol=1e-12)


def test_moment_forms_on_a_closed_form():
    """e(t) = a + b t on [0, T]: int e e^T dt = T a a^T + T^2/2 (a b^T + b a^T) + T^3/3 b b^T;
    the *_from_moments forms against the trapezoidal ones on a fine grid, non-symmetric
    weights included."""
    rng = np.random.default_rng(3)
    m, T = 3, 2.5
    a, b = rng.normal(size=m), rng.normal(size=m)
    c, d = rng.normal(size=m), rng.normal(size=m)
    M_ee = (
        T * np.outer(a, a)
        + T**2 / 2 * (np.outer(a, b) + np.outer(b, a))
        + T**3 / 3 * np.outer(b, b)
    )
    M_uu = (
        T * np.outer(c, c)
        + T**2 / 2 * (np.outer(c, d) + np.outer(d, c))
        + T**3 / 3 * np.outer(d, d)
    )
    t = np.linspace(0.0, T, 200_001)
    e = a + t[:, None] * b
    u = c + t[:, None] * d
    Q = rng.normal(size=(m, m))
    R = rng.normal(size=(m, m)) + 3 * np.eye(m)
    np.testing.assert_allclose(rms_from_moments(M_ee, T), rms_error(t, e), rtol=1e-9)
    assert mean_squared_from_moments(M_ee, T) == pytest.approx(mean_squared_error(t, e), rel=1e-9)
    assert performance_index_from_moments(M_ee, M_uu, Q, R) == pytest.approx(
        performance_index(t, e, u, Q, R), rel=1e-9
    )


def test_partial_run_moments_end_with_its_samples(short):
    """A run that diverges keeps the integrals up to its last sample: its RMS equals the
    dense trapezoid of its partial samples."""
    scenario = short.replace(divergence_bound=1.0)
    results = []
    for spacing in (0.0, DENSE):
        with pytest.raises(SimulationError) as info:
            simulate_compiled(scenario, EngineParameters(sample_spacing=spacing))
        results.append(info.value.result)
    coarse, dense = results
    assert coarse.t[-1] == dense.t[-1] and coarse.t[-1] < short.final_time
    got = np.array(list(coarse.rms_error().values()))
    np.testing.assert_allclose(got, rms_error(dense.t, dense.e), rtol=1e-4)
