"""The compiled engine on the imperfect loop (issues 11, 12) against the Drake path.

Each case is checked against Drake itself: the generated right-hand side, discrete update
and initialization against the Drake Diagram's own ``EvalTimeDerivatives``,
``EvalUniquePeriodicDiscreteUpdate`` and ``Simulator.Initialize`` at random states, and
whole runs against ``simulate(..., engine="drake")`` (RMS per output within 0.1% or
1e-6 absolute, the issue's agreement). Few structures, short runs: every structure costs
one numba compilation.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_osprey import paper_scenario, simulate
from drake_osprey.engine.build import imperfect_diagram
from drake_osprey.engine.run import compiled_loop, event_times, unsupported_reason

pytest.importorskip("numba")

RTOL, ATOL = 1e-3, 1e-6  # the agreement: 0.1% or 1e-6 absolute
FINAL_TIME = 3.0  # s: past the first reference switching, short enough for Drake at 1 kHz


def _short(scenario):
    metrics = dataclasses.replace(scenario.metrics, steady_state_window=1.0)
    return scenario.replace(final_time=FINAL_TIME, metrics=metrics)


@pytest.fixture(scope="module")
def discrete():
    """The robust optimal controller sampled at 1 kHz (eq. 23-24 by forward Euler)."""
    paper = paper_scenario()
    return _short(
        paper.replace(controller=dataclasses.replace(paper.controller, sample_rate=1000.0))
    )


def assert_rms_agree(a: dict, b: dict):
    for output, value in a.items():
        assert abs(b[output] - value) <= max(RTOL * abs(value), ATOL), (output, value, b)


def _random_state(source, rng):
    z = source.z0.copy()
    z = z + rng.normal(scale=0.3, size=z.size)
    z[source.state_slices["gust"]] = rng.uniform(-5, 40)  # both gust regimes
    return z


def _set(context, source, z):
    nc = source.integrated
    context.SetContinuousState(z[:nc])
    start = nc
    for g in range(context.num_discrete_state_groups()):
        size = context.get_discrete_state(g).size()
        context.SetDiscreteState(g, z[start : start + size])
        start += size
    return start


def _check_against_diagram(scenario, seed):
    """rhs and update of the generated module equal the Drake Diagram's own evaluation
    (the Python blocks and Drake primitives, double) at random states, to 1e-12."""
    compiled = compiled_loop(scenario)
    source, module = compiled.source, compiled.module
    diagram, _, _ = imperfect_diagram(scenario)
    context = diagram.CreateDefaultContext()
    rng = np.random.default_rng(seed)
    p = np.zeros(source.m)
    for _ in range(10):
        z = _random_state(source, rng)
        t = rng.uniform(0, scenario.final_time)
        context.SetTime(t)
        end = _set(context, source, z)
        if source.noise_slice is not None:
            diagram.GetInputPort("noise").FixValue(context, z[end:])
        expected = diagram.EvalTimeDerivatives(context).CopyToVector()
        got = np.empty(z.size)
        module.rhs(t, z, p, got)
        scale = np.maximum(np.abs(expected), 1.0)
        np.testing.assert_array_less(np.abs(got[: source.integrated] - expected) / scale, 1e-12)
        assert np.all(got[source.integrated :] == 0.0)  # discrete entries: held
        if context.num_discrete_state_groups():
            values = diagram.EvalUniquePeriodicDiscreteUpdate(context)
            expected = np.concatenate(
                [values.get_vector(g).CopyToVector() for g in range(values.num_groups())]
            )
            got = z.copy()
            module.update(t, z, p, got)
            cut = slice(source.integrated, source.integrated + expected.size)
            scale = np.maximum(np.abs(expected), 1.0)
            np.testing.assert_array_less(np.abs(got[cut] - expected) / scale, 1e-12)


def _check_initialization(scenario, noise=None):
    """The generated initialize equals Drake's initialization events (Simulator.Initialize
    on the same Diagram): e(0), and u(0) of eq. (23) for the discrete-time controller."""
    compiled = compiled_loop(scenario)
    source, module = compiled.source, compiled.module
    diagram, _, _ = imperfect_diagram(scenario)
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    z = source.z0.copy()
    if noise is not None:
        z[source.noise_slice] = noise
        diagram.GetInputPort("noise").FixValue(context, noise)
    simulator.Initialize()
    expected = context.get_continuous_state_vector().CopyToVector()
    for g in range(context.num_discrete_state_groups()):
        expected = np.concatenate([expected, context.get_discrete_state(g).CopyToVector()])
    got = np.empty_like(z)
    module.initialize(0.0, z, np.zeros(source.m), got)
    np.testing.assert_allclose(got[: expected.size], expected, rtol=1e-12, atol=1e-15)


def test_discrete_controller_is_supported(discrete):
    assert unsupported_reason(discrete) is None
    source = compiled_loop(discrete).source
    assert source.sample_period == 1.0 / 1000.0  # Drake's unique periodic update


def test_discrete_rhs_and_update_equal_drake(discrete):
    _check_against_diagram(discrete, seed=11)


def test_discrete_initialization_equals_drake(discrete):
    _check_initialization(discrete)


def test_discrete_run_agrees_with_drake(discrete):
    drake = simulate(discrete, engine="drake")
    result = simulate(discrete, engine="compiled")
    assert result.engine == "compiled" and result.python_callbacks == 0
    assert_rms_agree(drake.rms_error(), result.rms_error())
    # steps end at every sample time t_k = k / f_s (and the switching times)
    stops, kinds = event_times(discrete, compiled_loop(discrete).source)
    samples = stops[kinds & 1 == 1]
    assert samples.size == 3000 and set(samples.tolist()) <= set(result.t.tolist())
    # u is held between samples: it changes only across a sample time (zero-order hold)
    changes = np.flatnonzero(np.any(np.diff(result.u, axis=0) != 0.0, axis=1))
    index = {t: i for i, t in enumerate(result.t.tolist())}
    sample_rows = {index[t] for t in samples.tolist()}
    assert all(i in sample_rows for i in changes)
    # the same held u as Drake at the samples both logged
    common = sorted(set(result.t.tolist()) & set(drake.t.tolist()) & set(samples.tolist()))
    assert len(common) > 100
    ours = result.u[[index[t] for t in common]]
    theirs_index = {t: i for i, t in enumerate(drake.t.tolist())}
    theirs = drake.u[[theirs_index[t] for t in common]]
    np.testing.assert_allclose(ours, theirs, rtol=1e-3, atol=1e-6 * np.abs(theirs).max())
