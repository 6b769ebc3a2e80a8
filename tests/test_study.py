"""The study runner: failures kept, resume, determinism across executors, Dask."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest

from drake_osprey.scenario import MetricsParameters, paper_scenario, validation_bypassed
from drake_osprey.studies.runner import (
    ProgressBar,
    Variation,
    default_metrics,
    run_rng,
    run_study,
    variation_hash,
)

FINAL_TIME = 3.0  # s: short runs keep the suite fast


def _short():
    return paper_scenario().replace(
        final_time=FINAL_TIME, metrics=MetricsParameters(steady_state_window=1.0)
    )


def _diverging():
    """Passes every check but blows up: an unstable velocity mode (A[0, 0] = +5 1/s) with
    gains too weak to hold it; the monitor stops it at |x| > divergence_bound."""
    import dataclasses

    base = _short()
    A = np.array(base.model.A)
    A[0, 0] = 5.0
    weak = tuple(map(tuple, 1e-6 * np.eye(4)))
    return base.replace(
        model=dataclasses.replace(base.model, A=tuple(map(tuple, A))),
        controller=dataclasses.replace(base.controller, K=weak, beta=weak),
        divergence_bound=1e2,
    )


def _variations(count=3, seed=7):
    """Runs from x(0) perturbed with run_rng(seed, i), as a Monte Carlo study would."""
    base = _short()
    x0 = np.array(base.initial_state)
    out = []
    for i in range(count):
        x = x0 + run_rng(seed, i).uniform(-0.1, 0.1, size=x0.shape)
        out.append(Variation(f"run_{i}", base.replace(initial_state=tuple(map(float, x)))))
    return out


def _numbers(study):
    """Every record's metrics without wall times (which legitimately differ)."""
    return [
        (r.name, r.status, {k: v for k, v in r.metrics.items() if k != "wall_time_s"})
        for r in study.records
    ]


def metrics_that_raise(result):
    """A metrics function that raises for the scenario with seed 13 (test helper)."""
    if result.scenario.seed == 13:
        raise RuntimeError("deliberate failure in metrics")
    return default_metrics(result)


def test_failing_variations_are_recorded_and_the_others_kept(tmp_path):
    good = _variations(2)
    diverging = Variation("diverges", _diverging())
    raising = Variation("raises", _short().replace(seed=13))
    study = run_study(
        [good[0], diverging, raising, good[1]],
        tmp_path,
        max_workers=1,
        metrics=metrics_that_raise,
    )
    assert [r.status for r in study.records] == ["ok", "failed", "failed", "ok"]
    assert "diverged" in study["diverges"].error
    assert "deliberate failure in metrics" in study["raises"].error
    for record in study.ok:
        assert record.metrics["final_time"] == pytest.approx(FINAL_TIME, abs=1e-9)
        assert record.error is None
    saved = {p.stem: json.loads(p.read_text()) for p in tmp_path.glob("*.json")}
    assert sorted(saved) == ["diverges", "raises", "run_0", "run_1"]
    assert saved["diverges"]["status"] == "failed" and "diverged" in saved["diverges"]["error"]
    assert saved["run_0"]["metrics"]["rms_error"] == study["run_0"].metrics["rms_error"]


def test_resume_skips_finished_runs_and_redoes_changed_or_missing_ones(tmp_path):
    variations = _variations(3)
    first = run_study(variations, tmp_path, max_workers=1)
    assert not first.resumed
    (tmp_path / "run_1.json").unlink()  # an interrupted study: run_1 never finished
    (tmp_path / "run_2.json").write_text("{ truncated")  # a corrupt record
    changed = variations[0].scenario.replace(final_time=2.5)
    variations = [Variation("run_0", changed)] + variations[1:]
    again = run_study(variations, tmp_path, max_workers=1)
    assert [r.resumed for r in again.records] == [False, False, False]
    third = run_study(variations, tmp_path, max_workers=1)
    assert [r.resumed for r in third.records] == [True, True, True]
    assert _numbers(third) == _numbers(again)
    assert again["run_0"].metrics["final_time"] == pytest.approx(2.5, abs=1e-9)
    assert json.loads((tmp_path / "run_0.json").read_text())["hash"] == variation_hash(
        variations[0]
    )


def test_resume_skips_only_matching_records(tmp_path):
    variations = _variations(2)
    run_study(variations[:1], tmp_path, max_workers=1)
    study = run_study(variations, tmp_path, max_workers=1)
    assert [r.resumed for r in study.records] == [True, False]
    fresh = run_study(variations, tmp_path, max_workers=1, resume=False)
    assert not fresh.resumed


def test_same_seed_same_numbers_with_one_or_two_worker_processes():
    serial = run_study(_variations(3), max_workers=1)
    pooled = run_study(_variations(3), max_workers=2)
    assert pooled.workers == 2
    assert _numbers(serial) == _numbers(pooled)
    assert len({json.dumps(n[2]["rms_error"]) for n in _numbers(serial)}) == 3


def test_runs_on_a_dask_local_cluster():
    distributed = pytest.importorskip("distributed")
    variations = _variations(2) + [Variation("diverges", _diverging())]
    serial = run_study(variations, max_workers=1)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        study = run_study(variations, executor=client.get_executor())
    assert _numbers(study) == _numbers(serial)
    assert [r.status for r in study.records] == ["ok", "ok", "failed"]


def test_run_rng_depends_only_on_seed_and_index():
    a = run_rng(3, 4).uniform(size=5)
    run_rng(3, 0).uniform(size=100)  # drawing for another run changes nothing
    assert np.array_equal(a, run_rng(3, 4).uniform(size=5))
    assert not np.array_equal(a, run_rng(3, 5).uniform(size=5))
    assert not np.array_equal(a, run_rng(4, 4).uniform(size=5))


def test_bad_variations_raise_before_any_run(tmp_path):
    v = _variations(1)[0]
    with pytest.raises(ValueError, match=r"variations\[1\]\.name: duplicate"):
        run_study([v, v], tmp_path, max_workers=1)
    with validation_bypassed():  # built unchecked, so that the runner's own check reports it
        bad = Variation("bad", v.scenario.replace(final_time=-1.0))
    with pytest.raises(ValueError, match=r"variations\[1\]\.scenario \('bad'\): final_time"):
        run_study([v, bad], tmp_path, max_workers=1)
    with pytest.raises(ValueError, match=r"variations\[0\]\.name"):
        run_study([Variation("a/b", v.scenario)], tmp_path, max_workers=1)
    assert not list(tmp_path.glob("*.json"))


def test_progress_bar_is_a_line_per_run_unless_a_terminal():
    # not a terminal: one plain line per finished run; disabled: nothing
    stream = io.StringIO()
    bar = ProgressBar(3, stream=stream)
    for _ in range(3):
        bar.update()
    assert len(stream.getvalue().splitlines()) == 3 and "\r" not in stream.getvalue()
    quiet = io.StringIO()
    off = ProgressBar(3, stream=quiet, enabled=False)
    for _ in range(3):
        off.update()
    assert quiet.getvalue() == ""
    forced = ProgressBar(2, stream=stream, enabled=True)
    forced.update()
    forced.update(ok=False)
    text = stream.getvalue()
    assert "2/2" in text and "1 failed" in text and text.endswith("\n")
