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
from drake_osprey.engine.events import event_times, noise_table
from drake_osprey.engine.imperfect_source import imperfect_diagram, run_parameters
from drake_osprey.engine.run import unsupported_reason
from drake_osprey.engine.structure import compiled_loop, structure_key
from drake_osprey.equations import AnalyticMatrices, analytic_controller
from drake_osprey.loop.imperfect import perturbed_model
from drake_osprey.scenario.imperfections import Imperfections

pytest.importorskip("numba")

RTOL, ATOL = 1e-3, 1e-6  # the agreement: 0.1% or 1e-6 absolute
FINAL_TIME = 3.0  # s: past the first reference switching, short enough for Drake at 1 kHz
#: the accuracy of the rate-limited comparisons: with the clipped rate, Drake's RMS converges
#: slowly with the accuracy, so both engines are compared where both have converged
RATE_LIMIT_ACCURACY = 1e-7


def _short(scenario):
    metrics = dataclasses.replace(scenario.metrics, steady_state_window=1.0)
    return scenario.replace(final_time=FINAL_TIME, metrics=metrics)


#: actuator limits (the robustness study's base: elevator, throttle, aileron, rudder)
SATURATION = (1.0, 100.0, 1.0, 14.0)
RATE_LIMIT = (10.0, 1000.0, 10.0, 140.0)


@pytest.fixture(scope="module")
def discrete():
    """The robust optimal controller sampled at 1 kHz (eq. 23-24 by forward Euler), y
    delayed one sample (SampledDelay), held sensor noise at 1 kHz, saturation: one
    structure (one compilation) for items 1, 2 (discrete), 3 (saturation) and 4."""
    paper = paper_scenario()
    return _short(
        paper.replace(
            controller=dataclasses.replace(paper.controller, sample_rate=1000.0),
            imperfections=Imperfections(
                measurement_delay=1e-3, noise_std=(1e-4,) * 4, noise_seed=5, saturation=SATURATION
            ),
        )
    )


@pytest.fixture(scope="module")
def continuous():
    """The continuous controller with Pade delays on y and u, saturation, the actuator
    (lag and rate limit), perturbed A, B and a stronger gust; 1 s at the accuracy a rate
    limit needs (RATE_LIMIT_ACCURACY: coarser, Drake's RMS has not converged)."""
    paper = paper_scenario()
    imperfections = Imperfections(
        measurement_delay=1e-3,
        input_delay=1e-3,
        delay_model="pade",  # a transport delay runs on Drake only
        saturation=SATURATION,
        rate_limit=RATE_LIMIT,
        actuator_time_constant=5e-3,
        parameter_uncertainty=0.3,
        parameter_seed=2,
        gust_factor=3.0,
    )
    metrics = dataclasses.replace(paper.metrics, steady_state_window=0.5)
    return paper.replace(
        imperfections=imperfections, final_time=1.0, metrics=metrics
    ).with_simulator(accuracy=RATE_LIMIT_ACCURACY)


@pytest.fixture(scope="module")
def lqr():
    """The LQR baseline (controller.kind: lqr) with a Pade input delay and saturation, at
    the default accuracy (before the dense-output samples, the trapezoidal RMS over
    Dormand-Prince's long steps on this smooth loop was 0.2% off at 1e-8, 2.4% at 1e-5)."""
    paper = paper_scenario()
    return _short(
        paper.replace(
            controller=dataclasses.replace(paper.controller, kind="lqr"),
            imperfections=Imperfections(
                input_delay=4e-3, delay_model="pade", saturation=SATURATION
            ),
        )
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


def _check_against_diagram(scenario, seed, generated_from=None):
    """rhs and update of the generated module equal the Drake Diagram's own evaluation
    (the Python blocks and Drake primitives, double) at random states, to 1e-12. With
    ``generated_from``, the module is that scenario's (same structure, other magnitudes:
    they reach the code only through p)."""
    compiled = compiled_loop(scenario if generated_from is None else generated_from)
    source, module = compiled.source, compiled.module
    diagram, *_ = imperfect_diagram(scenario)
    context = diagram.CreateDefaultContext()
    rng = np.random.default_rng(seed)
    p = run_parameters(scenario, source)  # the blocks' numeric parameters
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


def _check_initialization(scenario):
    """The generated initialize equals Drake's initialization events (Simulator.Initialize
    on the same Diagram): e(0), and u(0) of eq. (23) for the discrete-time controller."""
    compiled = compiled_loop(scenario)
    source, module = compiled.source, compiled.module
    diagram, *_ = imperfect_diagram(scenario)
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    z = source.z0.copy()
    if source.noise_slice is not None:
        noise = noise_table(scenario)[0]
        z[source.noise_slice] = noise
        diagram.GetInputPort("noise").FixValue(context, noise)
    simulator.Initialize()
    expected = context.get_continuous_state_vector().CopyToVector()
    for g in range(context.num_discrete_state_groups()):
        expected = np.concatenate([expected, context.get_discrete_state(g).CopyToVector()])
    got = np.empty_like(z)
    module.initialize(0.0, z, run_parameters(scenario, source), got)
    np.testing.assert_allclose(got[: expected.size], expected, rtol=1e-12, atol=1e-15)


def test_discrete_controller_is_supported(discrete):
    assert unsupported_reason(discrete) is None
    source = compiled_loop(discrete).source
    assert source.sample_period == 1.0 / 1000.0  # Drake's unique periodic update
    assert source.noise_period == 1.0 / 1000.0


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
    stops, kinds = event_times(discrete, *_periods(compiled_loop(discrete).source))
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


def test_noise_seed_is_a_run_time_input(discrete):
    """Another seed: the same compiled module (structure_key), another noise sequence,
    and again Drake's run."""
    other = discrete.replace(
        imperfections=dataclasses.replace(discrete.imperfections, noise_seed=6)
    )
    assert structure_key(other) == structure_key(discrete)
    assert compiled_loop(other) is compiled_loop(discrete)
    assert not np.array_equal(noise_table(other), noise_table(discrete))
    result = simulate(other, engine="compiled")
    assert result.engine == "compiled"
    assert_rms_agree(simulate(other, engine="drake").rms_error(), result.rms_error())
    assert result.rms_error() != simulate(discrete, engine="compiled").rms_error()


def test_continuous_imperfections_equal_drake(continuous):
    """Pade delays, saturation, actuator lag and rate limit, perturbed A, B, gust factor:
    derivatives at random states (1e-12) and the run (0.1%)."""
    assert unsupported_reason(continuous) is None
    _check_against_diagram(continuous, seed=12)
    _check_initialization(continuous)
    result = simulate(continuous, engine="compiled")
    assert result.engine == "compiled"
    assert_rms_agree(simulate(continuous, engine="drake").rms_error(), result.rms_error())


def test_lqr_with_imperfections_equals_drake(lqr):
    assert unsupported_reason(lqr) is None
    _check_against_diagram(lqr, seed=13)
    result = simulate(lqr, engine="compiled")
    assert result.engine == "compiled"
    assert_rms_agree(simulate(lqr, engine="drake").rms_error(), result.rms_error())


def test_plain_lqr_equals_drake(lqr):
    plain = lqr.replace(imperfections=Imperfections())
    assert unsupported_reason(plain) is None
    result = simulate(plain, engine="compiled")
    assert result.engine == "compiled"
    assert_rms_agree(simulate(plain, engine="drake").rms_error(), result.rms_error())


def test_still_unsupported_says_why(discrete, lqr):
    """What the engine does not run gets a one-line reason (and runs on Drake)."""
    assert "fixed steps" in unsupported_reason(discrete.with_simulator(use_error_control=False))
    assert unsupported_reason(lqr.with_simulator(accuracy=1e-5)) is None  # LQR: supported
    rate_limited = discrete.replace(
        imperfections=dataclasses.replace(discrete.imperfections, rate_limit=RATE_LIMIT)
    )
    assert unsupported_reason(rate_limited) is None  # checked at CHECK_ACCURACY in studies


@pytest.mark.slow
def test_study_sends_each_run_its_own_noise_seed(discrete):
    """Runs that differ only in the noise seed share one compiled module in a study, and
    each run gets its own seed (its RMS is Drake's for that seed), not the group's first."""
    from drake_osprey.studies.runner import Variation, run_study

    seeds = (5, 7)
    runs = [
        Variation(
            f"seed{seed}",
            discrete.replace(
                imperfections=dataclasses.replace(discrete.imperfections, noise_seed=seed)
            ),
        )
        for seed in seeds
    ]
    study = run_study(runs, max_workers=1, engine="compiled")
    rms = [record.metrics["rms_error"] for record in study.records]
    assert rms[0] != rms[1]
    for run, record in zip(runs, study.records):
        assert record.ok and record.metrics["engine"] == "compiled"
        alone = simulate(run.scenario, engine="compiled").rms_error()  # deterministic
        for output, value in alone.items():
            assert record.metrics["rms_error"][output] == pytest.approx(value, rel=1e-12)
        assert_rms_agree(simulate(run.scenario, engine="drake").rms_error(), alone)


# ---------------------------------------------------------------- run-time magnitudes


def _other_magnitudes_continuous(scenario):
    """Every magnitude of the ``continuous`` fixture changed: Pade input delay, saturation,
    rate limit, lag, the parameter draw and level, the gust factor."""
    imp = scenario.imperfections
    return scenario.replace(
        imperfections=dataclasses.replace(
            imp,
            input_delay=2.5e-3,
            saturation=tuple(0.4 * v for v in SATURATION),
            rate_limit=tuple(3.0 * v for v in RATE_LIMIT),
            actuator_time_constant=1e-2,
            parameter_uncertainty=0.1,
            parameter_seed=7,
            gust_factor=0.5,
        )
    )


def _other_magnitudes_discrete(scenario):
    """The ``discrete`` fixture at 500 Hz (the measurement delay still one sample), ten
    times the noise, half the saturation."""
    imp = scenario.imperfections
    controller = dataclasses.replace(scenario.controller, sample_rate=500.0)
    return scenario.replace(
        controller=controller,
        imperfections=dataclasses.replace(
            imp,
            measurement_delay=2e-3,
            noise_std=(1e-3,) * 4,
            saturation=tuple(0.5 * v for v in SATURATION),
        ),
    )


def test_magnitudes_are_not_structure(continuous, discrete):
    for base, other in (
        (continuous, _other_magnitudes_continuous(continuous)),
        (discrete, _other_magnitudes_discrete(discrete)),
    ):
        assert structure_key(base) == structure_key(other)
        assert compiled_loop(other) is compiled_loop(base)  # no second code generation
        assert not np.array_equal(
            run_parameters(base, compiled_loop(base).source),
            run_parameters(other, compiled_loop(base).source),
        )
    # what changes the code: a second sample of delay, saturation off
    imp = discrete.imperfections
    two = discrete.replace(imperfections=dataclasses.replace(imp, measurement_delay=2e-3))
    assert structure_key(two) != structure_key(discrete)
    off = discrete.replace(imperfections=dataclasses.replace(imp, saturation=()))
    assert structure_key(off) != structure_key(discrete)


def test_continuous_code_runs_other_magnitudes(continuous):
    _check_against_diagram(_other_magnitudes_continuous(continuous), 23, continuous)


def test_discrete_code_runs_other_magnitudes(discrete):
    _check_against_diagram(_other_magnitudes_discrete(discrete), 29, discrete)


def test_discrete_code_other_magnitudes_run_agrees_with_drake(discrete):
    """A whole run at 500 Hz, 10x noise, half saturation on the 1 kHz fixture's code: the
    sample times come from the scenario, the noise level scales the table at run time."""
    other = _other_magnitudes_discrete(discrete)
    other = other.replace(final_time=1.0)
    compiled_loop(discrete)
    result = simulate(other, engine="compiled")
    assert result.engine == "compiled"
    assert_rms_agree(simulate(other, engine="drake").rms_error(), result.rms_error())
    samples = np.arange(500) / 500.0  # every 2 ms sample time is a step end (a logged time)
    nearest = np.abs(result.t[None, :] - samples[:, None]).min(axis=1)
    assert nearest.max() <= 1e-12


def _periods(source):
    """(sample period, noise period) of a generated loop, in s."""
    return source.sample_period, source.noise_period


def _drawn(kind: str, seed: int):
    """The paper's loop, 2 s, ``kind`` controller, A and B drawn with 30% uncertainty."""
    paper = paper_scenario()
    return _short(paper).replace(
        final_time=2.0,
        controller=dataclasses.replace(paper.controller, kind=kind),
        imperfections=Imperfections(parameter_uncertainty=0.3, parameter_seed=seed),
    )


@pytest.mark.parametrize("kind", ["analytic", "robust_optimal"])
def test_second_parameter_draw_on_the_first_draws_code_agrees_with_drake(kind):
    """Two draws of A and B are one structure (one code): the full-knowledge controller's
    matrices of eq. (8) follow the drawn model through p, so the second draw's run on the
    first draw's code is the second draw's loop (w, u* and, with the analytic controller
    driving the plant, every output)."""
    first, second = _drawn(kind, 1), _drawn(kind, 2)
    assert structure_key(first) == structure_key(second)
    compiled_loop(first)
    assert compiled_loop(second) is compiled_loop(first)
    got = simulate(second, engine="compiled")
    assert got.engine == "compiled"
    expected = simulate(second, engine="drake")
    assert_rms_agree(expected.rms_error(), got.rms_error())
    # w and u* of the run: eq. (8), (9) of the drawn model, in numpy, at the run's own
    # logged x, x_m, u_m and d
    model, _ = perturbed_model(second)
    matrices = AnalyticMatrices.from_parameters(model, second.reference_model, second.weights)
    for k in range(0, len(got.t), 7):
        w, u_star = analytic_controller(
            matrices, model, got.x[k], got.x_m[k], got.u_m[k], got.d[k]
        )
        np.testing.assert_allclose(got.w[k], w, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(got.u_star[k], u_star, rtol=1e-9, atol=1e-9)
