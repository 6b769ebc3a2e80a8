"""A study stopped by its ``--timeout`` resumes: rerunning the same command into the same
folder finishes and gives what an uninterrupted run gives (robustness, tune, self-tune).

The stop is the study's own ``--timeout`` alarm (:mod:`drake_osprey.cli.study_timeout`),
re-armed to fire at once right after the first finished record is saved, so the study stops
at a known point whatever the machine's speed.
"""

from __future__ import annotations

import json
import signal
import time

import numpy as np
import pytest

from drake_osprey.cli import main


def _fire_the_timeout_after(calls: int):
    """A wrapper for a save function: after its ``calls``-th call the study's ``--timeout``
    alarm fires (the real handler raises StudyTimeout in the main thread)."""
    seen = []

    def wrap(real):
        def saved(*args, **kwargs):
            out = real(*args, **kwargs)
            seen.append(1)
            if len(seen) == calls:
                signal.setitimer(signal.ITIMER_REAL, 0.001)
                time.sleep(30)  # interrupted by the alarm
            return out

        return saved

    return wrap, seen


def _timeout_line(out) -> str:
    return (
        "error: --timeout of 600 s reached: the study stopped; the records of its finished "
        f"runs are kept in {out} (rerun the same command to resume)"
    )


SELF_TUNE = [
    "self-tune",
    "--max-episodes",
    "3",
    "--set",
    "final_time=3",
    "--set",
    "controller.self_tuning.convergence_window=1",
    # never met, so that every episode runs and each starts from the last one's gains
    "--set",
    "controller.self_tuning.convergence_tolerance=1e-12",
]


def test_self_tune_stopped_after_its_first_episode_resumes_to_the_same_gains(
    tmp_path, capsys, monkeypatch
):
    import drake_osprey.studies.tuning.runs as runs
    import drake_osprey.studies.tuning.self_tune_record as record

    whole = tmp_path / "whole"
    assert main([*SELF_TUNE, "--out", str(whole)]) == 1  # not converged: exit 1
    expected = json.loads((whole / "self_tuning.json").read_text())
    assert len(expected["episodes"]) == 3

    out = tmp_path / "stopped"
    wrap, _ = _fire_the_timeout_after(1)
    monkeypatch.setattr(record, "save_episodes", wrap(record.save_episodes))
    capsys.readouterr()
    assert main([*SELF_TUNE, "--out", str(out), "--timeout", "600"]) == 1
    partial = out / record.PARTIAL
    assert capsys.readouterr().err.strip().splitlines()[-1] == (
        "error: --timeout of 600 s reached: the study stopped; its 1 finished episode(s) are "
        f"in {partial} (rerun the same command to resume)"
    )
    (saved,) = json.loads(partial.read_text())["finished_episodes"]
    assert saved["gains"] == expected["episodes"][0]["final_gains"]
    assert not (out / "self_tuning.json").exists()

    monkeypatch.undo()
    real, episodes_run = runs.simulate_with_gains, []

    def counted(*args, **kwargs):
        episodes_run.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(runs, "simulate_with_gains", counted)
    assert main([*SELF_TUNE, "--out", str(out), "--timeout", "600"]) == 1
    assert len(episodes_run) == 2  # episode 1 was read back, not run again
    resumed = json.loads((out / "self_tuning.json").read_text())
    # the same study: floats kept exactly in JSON, the same runs from the same gains
    np.testing.assert_array_equal(resumed["gains"], expected["gains"])
    assert resumed["episodes"] == expected["episodes"]
    assert resumed["frozen"] == expected["frozen"]
    assert (out / "tuned_gains.yaml").read_text() == (whole / "tuned_gains.yaml").read_text()
    assert not partial.exists()  # the study ended: nothing left to resume


def test_a_self_tune_record_of_another_study_is_not_resumed(tmp_path, paper):
    import drake_osprey.studies.tuning.self_tune_record as record
    from drake_osprey.studies.tuning.runs import GainLog

    m = paper.model.m
    log = GainLog([0.0, 1.0], np.ones((2, 3 * m)), m)
    record.save_episodes(tmp_path, [(None, log, False, 0.5)], record.study_hash(paper, "fused"))
    (loaded,) = record.load_episodes(tmp_path, record.study_hash(paper, "fused"), m)
    np.testing.assert_array_equal(loaded[1].gains, log.gains)
    assert loaded[2:] == (False, 0.5)
    other = paper.replace(final_time=paper.final_time + 1)
    assert record.load_episodes(tmp_path, record.study_hash(other, "fused"), m) == []
    assert record.load_episodes(tmp_path, record.study_hash(paper, "python"), m) == []
    (tmp_path / record.PARTIAL).write_text('{"format": 1, "hash": "x"', encoding="utf-8")
    assert record.load_episodes(tmp_path, "x", m) == []


ROBUSTNESS = ["robustness", "--quick", "--controllers", "robust_optimal"]
ROBUSTNESS += ["--imperfections", "saturation", "--draws", "1", "--iterations", "2"]
ROBUSTNESS += ["--maps", "", "--no-figures", "--workers", "1"]


def _metrics(folder) -> dict:
    return {p.name: json.loads(p.read_text())["metrics"] for p in sorted(folder.glob("*.json"))}


@pytest.mark.slow
def test_robustness_stopped_by_its_timeout_resumes_to_the_same_envelope(
    tmp_path, capsys, monkeypatch
):
    import drake_osprey.studies.runner as runner

    whole = tmp_path / "whole"
    assert main([*ROBUSTNESS, "--out", str(whole)]) == 0
    out = tmp_path / "stopped"
    wrap, _ = _fire_the_timeout_after(2)
    monkeypatch.setattr(runner, "save_record", wrap(runner.save_record))
    capsys.readouterr()
    assert main([*ROBUSTNESS, "--out", str(out), "--timeout", "600"]) == 1
    assert capsys.readouterr().err.strip().splitlines()[-1] == _timeout_line(out)
    kept = sorted(p.name for p in (out / "runs").glob("*.json"))
    assert len(kept) == 2 and not (out / "envelope.csv").exists()
    monkeypatch.undo()
    assert main([*ROBUSTNESS, "--out", str(out), "--timeout", "600"]) == 0
    assert (out / "envelope.csv").read_text() == (whole / "envelope.csv").read_text()
    # the same runs, each on the engine the study chose for it (which depends on the runs
    # left to do and on what the engine cache holds): RMS within the cross-check's 0.1%;
    # max |e| over the tail is a max over each engine's own steps: that, or 1% of the 1e-3 spec
    resumed, expected = _metrics(out / "runs"), _metrics(whole / "runs")
    assert resumed.keys() == expected.keys()
    for name, metrics in expected.items():
        np.testing.assert_allclose(resumed[name]["rms"], metrics["rms"], rtol=1e-3, atol=1e-9)
        np.testing.assert_allclose(
            resumed[name]["max_tail"], metrics["max_tail"], rtol=1e-3, atol=1e-5
        )


TUNE = ["tune", "--quick", "--workers", "1"]


@pytest.mark.slow
def test_tune_stopped_by_its_timeout_resumes_to_the_same_gains(tmp_path, capsys, monkeypatch):
    import drake_osprey.studies.runner as runner

    whole = tmp_path / "whole"
    code = main([*TUNE, "--out", str(whole)])
    assert code in (0, 1)
    expected = json.loads((whole / "tuning.json").read_text())
    out = tmp_path / "stopped"
    wrap, _ = _fire_the_timeout_after(3)
    monkeypatch.setattr(runner, "save_record", wrap(runner.save_record))
    capsys.readouterr()
    assert main([*TUNE, "--out", str(out), "--timeout", "600"]) == 1
    assert capsys.readouterr().err.strip().splitlines()[-1] == _timeout_line(out)
    assert len(list((out / "evaluations").glob("*.json"))) == 3
    assert not (out / "tuning.json").exists()
    monkeypatch.undo()
    assert main([*TUNE, "--out", str(out), "--timeout", "600"]) == code
    resumed = json.loads((out / "tuning.json").read_text())
    assert resumed["resumed_runs"] == 3
    for key in ("history", "best_search", "eq54_search", "held_out", "found_feasible"):
        assert resumed[key] == expected[key], key
    assert (out / "tuned_gains.yaml").read_text() == (whole / "tuned_gains.yaml").read_text()
