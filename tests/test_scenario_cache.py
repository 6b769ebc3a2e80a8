"""A Scenario is validated once, when constructed, and caches the Lemma 1 factors of C B."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest

import drake_osprey.lemma1
from drake_osprey.scenario import (
    Lemma1Factors,
    MetricsParameters,
    Scenario,
    load_scenario,
    paper_scenario,
    validation_bypassed,
)

K_MESSAGE = r"^controller\.K: must be a positive diagonal 4x4 matrix, got \[\[-300\.0, "


def _fields(scenario: Scenario) -> dict:
    return {f.name: getattr(scenario, f.name) for f in dataclasses.fields(scenario)}


def _negative_K(paper: Scenario):
    K = np.array(paper.controller.K)
    K[0, 0] = -K[0, 0]
    rows = tuple(tuple(float(v) for v in row) for row in K)
    return dataclasses.replace(paper.controller, K=rows)


@pytest.fixture
def counting(monkeypatch):
    """Counts the calls of drake_osprey.lemma1.sdu_factorize."""
    calls = []
    original = drake_osprey.lemma1.sdu_factorize

    def wrapper(*args, **kwargs):
        calls.append(args)
        return original(*args, **kwargs)

    monkeypatch.setattr(drake_osprey.lemma1, "sdu_factorize", wrapper)
    return calls


def test_constructing_a_bad_scenario_raises(paper):
    bad = _negative_K(paper)
    with pytest.raises(ValueError, match=K_MESSAGE):
        paper.replace(controller=bad)
    with pytest.raises(ValueError, match=K_MESSAGE):
        Scenario(**{**_fields(paper), "controller": bad})
    with pytest.raises(ValueError, match=r"^simulator\.accuracy: must be positive and finite"):
        paper.with_simulator(accuracy=-1.0)
    with pytest.raises(ValueError, match=r"^controller\.K\[0\]\[0\]: must be a number"):
        load_scenario(overrides=["controller.K[0][0]=big"])


def test_bypassed_construction_is_checked_by_validate(paper):
    with validation_bypassed():
        scenario = paper.replace(controller=_negative_K(paper))
        assert scenario.validate() is scenario  # a no-op inside the block
    with pytest.raises(ValueError, match=K_MESSAGE):
        scenario.validate()
    # the factors only need the model, so a run-time-failure test can still use them
    assert np.array_equal(scenario.lemma1.D, paper.lemma1.D)


def test_overrides_may_fix_a_bad_file(paper):
    with validation_bypassed():
        text = paper.replace(controller=_negative_K(paper)).to_yaml()
    with pytest.raises(ValueError, match=K_MESSAGE):
        load_scenario(data=text)
    K00 = paper.controller.K[0][0]
    assert load_scenario(data=text, overrides=[f"controller.K[0][0]={K00!r}"]) == paper


def test_lemma1_factors_the_models_CB(paper):
    factors = paper.lemma1
    assert isinstance(factors, Lemma1Factors)
    S, D, U = factors
    assert factors.S is S and factors.D is D and factors.U is U
    CB = np.array(paper.model.C, dtype=float) @ np.array(paper.model.B, dtype=float)
    m = CB.shape[0]
    assert S.shape == D.shape == U.shape == (m, m)
    np.testing.assert_allclose(S @ D @ U, CB, rtol=1e-12, atol=1e-12 * np.abs(CB).max())
    np.testing.assert_allclose(S, S.T, rtol=0, atol=1e-12 * np.abs(S).max())
    assert np.all(np.linalg.eigvalsh(S) > 0)
    assert np.array_equal(D, np.diag(np.diag(D))) and set(np.diag(D)) <= {-1.0, 1.0}
    assert np.array_equal(np.tril(U, -1), np.zeros((m, m))) and np.all(np.diag(U) == 1.0)


def test_lemma1_follows_the_model_of_a_replaced_scenario(paper):
    B = -2.0 * np.array(paper.model.B)
    model = dataclasses.replace(paper.model, B=tuple(tuple(map(float, row)) for row in B))
    S, D, U = paper.replace(model=model).lemma1
    CB = np.array(paper.model.C, dtype=float) @ B
    np.testing.assert_allclose(S @ D @ U, CB, rtol=1e-12, atol=1e-12 * np.abs(CB).max())
    assert np.all(np.linalg.eigvalsh(S) > 0)


def test_lemma1_is_computed_once(paper, counting):
    scenario = paper.replace(seed=1)
    assert len(counting) == 1  # by the construction's check
    first = scenario.lemma1
    second = scenario.lemma1
    assert scenario.validate() is scenario
    assert len(counting) == 1
    assert first is second
    load_scenario()
    assert len(counting) == 2  # one file, one scenario, one factorisation


def test_bypassed_scenario_factors_lazily_once(paper, counting):
    with validation_bypassed():
        scenario = paper.replace(seed=2)
    assert len(counting) == 0
    assert scenario.lemma1 is scenario.lemma1
    assert scenario.validate() is scenario
    assert len(counting) == 1


def test_lemma1_cannot_be_mutated(paper):
    S_before = paper.lemma1.S.copy()
    for array in paper.lemma1:
        assert not array.flags.writeable
        with pytest.raises(ValueError):
            array[0, 0] = 42.0
    np.testing.assert_array_equal(paper.lemma1.S, S_before)
    with pytest.raises(dataclasses.FrozenInstanceError):
        paper.lemma1 = None
    again = copy.deepcopy(paper)  # copies drop the cache (a copied array would be writeable)
    assert again == paper and "_lemma1" not in vars(again)
    assert all(not array.flags.writeable for array in again.lemma1)
    np.testing.assert_array_equal(again.lemma1.U, paper.lemma1.U)


def test_cache_is_not_part_of_the_value(paper):
    with validation_bypassed():
        bare = paper.replace()  # no check, no factors yet
    assert "_lemma1" not in vars(bare)
    assert isinstance(paper.lemma1, Lemma1Factors)
    assert bare == paper and hash(bare) == hash(paper)
    assert repr(bare) == repr(paper)
    assert bare.to_yaml() == paper.to_yaml()
    assert "lemma1" not in paper.to_yaml() and "validated" not in paper.to_yaml()
    assert "lemma1" not in repr(paper)
    assert [f.name for f in dataclasses.fields(paper)] == [
        f.name for f in dataclasses.fields(Scenario)
    ]
    assert all("lemma1" not in f.name for f in dataclasses.fields(Scenario))


def test_paper_scenario_is_validated_at_load(counting):
    scenario = paper_scenario()
    assert len(counting) == 1
    assert scenario.validate() is scenario
    assert len(counting) == 1


def _run_setting_changes(paper: Scenario) -> list[dict]:
    return [
        dict(final_time=30.0),
        dict(initial_state=tuple(0.5 * v for v in paper.initial_state), seed=7),
        dict(metrics=MetricsParameters(steady_state_window=1.0, J_input="u")),
        dict(simulator=paper.with_simulator(accuracy=1e-7).simulator, divergence_bound=1e4),
        dict(minimum_step_size=1e-9, wall_clock_limit=30.0),
    ]


def test_with_run_settings_is_replace_without_a_second_factorisation(paper, counting):
    for changes in _run_setting_changes(paper):
        expected = paper.replace(**changes)
        calls = len(counting)
        changed = paper.with_run_settings(**changes)
        assert len(counting) == calls  # the base's factors, not computed again
        assert changed == expected and changed.to_yaml() == expected.to_yaml()
        assert changed.lemma1 is paper.lemma1
        assert changed.validate() is changed and len(counting) == calls
        assert paper.final_time == 20.0  # the base is unchanged


def test_with_run_settings_reports_the_errors_of_replace(paper):
    bad = [
        (dict(final_time=-1.0), "final_time: must be positive and finite, got -1.0"),
        (
            dict(final_time=2.0, metrics=MetricsParameters(steady_state_window=5.0)),
            "metrics.steady_state_window: must be in (0, final_time = 2], got 5.0",
        ),
        (dict(initial_state=(1.0,)), None),
        (dict(divergence_bound=0.1), None),
        (dict(seed=-1), "seed: must be an integer in [0, 4294967296), got -1"),
        (dict(metrics="fast"), "metrics: must be a MetricsParameters, got 'fast'"),
        (dict(minimum_step_size=1.0), None),
        (dict(wall_clock_limit=0.0), "wall_clock_limit: must be positive and finite, got 0.0"),
    ]
    for changes, message in bad:
        with pytest.raises(ValueError) as by_replace:
            paper.replace(**changes)
        with pytest.raises(ValueError) as by_run_settings:
            paper.with_run_settings(**changes)
        assert str(by_run_settings.value) == str(by_replace.value)
        if message is not None:
            assert str(by_run_settings.value) == message


def test_with_run_settings_refuses_the_blocks_parameters(paper):
    with pytest.raises(ValueError, match=r"^controller: not a run setting \(run settings: "):
        paper.with_run_settings(controller=paper.controller)
    with pytest.raises(ValueError, match=r"^imperfections: not a run setting"):
        paper.with_run_settings(final_time=2.0, imperfections=paper.imperfections)


def test_with_run_settings_checks_a_bypassed_scenario_in_full(paper):
    with validation_bypassed():
        unchecked = paper.replace(controller=_negative_K(paper))
    with pytest.raises(ValueError, match=K_MESSAGE):
        unchecked.with_run_settings(final_time=2.0)


def test_shortened_runs_to_the_new_final_time(paper):
    # the paper's window is the default one: the last quarter of the run, at most 5 s
    assert (paper.final_time, paper.metrics.steady_state_window) == (20.0, None)
    assert paper.steady_state_window == 5.0
    expected = {(2, None): None, (8.0, None): None, (3.0, 0.5): 0.5, (6.0, 6.0): 6.0}
    in_use = {(2, None): 0.5, (8.0, None): 2.0, (3.0, 0.5): 0.5, (6.0, 6.0): 6.0}
    for (final_time, window), want in expected.items():
        short = paper.shortened(final_time, window)
        assert short.final_time == float(final_time) and type(short.final_time) is float
        assert short.metrics == MetricsParameters(steady_state_window=want, J_input="u_bar")
        assert short.steady_state_window == in_use[final_time, window]
        assert short.replace(final_time=20.0, metrics=paper.metrics) == paper
    set_window = paper.replace(metrics=MetricsParameters(steady_state_window=5.0))
    assert set_window.shortened(2.0).metrics.steady_state_window == 2.0  # a set one is clipped
    with pytest.raises(ValueError) as info:
        paper.shortened(0.1, 0.5)
    assert str(info.value) == (
        "metrics.steady_state_window: must be in (0, final_time = 0.1], got 0.5"
    )


def test_each_part_is_checked_once_per_scenario(monkeypatch):
    from drake_osprey.scenario import AircraftModel, ControllerParameters
    from drake_osprey.scenario.tuning import SelfTuningParameters

    calls = []
    for cls in (AircraftModel, ControllerParameters, SelfTuningParameters, MetricsParameters):
        original = cls.validate

        def counted(self, *args, _original=original, **kwargs):
            calls.append(type(self).__name__)
            return _original(self, *args, **kwargs)

        monkeypatch.setattr(cls, "validate", counted)
    scenario = load_scenario(overrides=["controller.self_tuning.gamma_K=5000"])
    assert scenario.controller.self_tuning.gamma_K == 5000.0
    assert sorted(calls) == [
        "AircraftModel",
        "ControllerParameters",
        "MetricsParameters",
        "SelfTuningParameters",
    ]
    calls.clear()
    scenario.shortened(2.0)  # a run setting: the blocks are not checked again
    assert calls == ["MetricsParameters"]
