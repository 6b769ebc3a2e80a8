"""The overall ``--timeout`` of the study commands: exit 1 with one line, finished records
kept and resumed (:mod:`drake_osprey.cli.study_timeout`)."""

from __future__ import annotations

import os

import pytest
from interrupts import popen_interruptible

from drake_osprey.cli import main

SMALL = ["--quick", "--controllers", "robust_optimal", "--imperfections", "noise"]
SMALL += ["--draws", "1", "--maps", "", "--no-figures", "--workers", "1"]


@pytest.mark.slow
def test_robustness_timeout_keeps_records_and_a_rerun_resumes(tmp_path, capsys):
    out = tmp_path / "r"
    assert main(["robustness", "--out", str(out), *SMALL, "--timeout", "0.3"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == (
        f"error: --timeout of 0.3 s reached: the study stopped; the records of its finished "
        f"runs are kept in {out} (rerun the same command to resume)"
    )
    kept = {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.json")}
    assert main(["robustness", "--out", str(out), *SMALL]) == 0
    for name, mtime in kept.items():  # resumed: the finished records were not run again
        assert (out / "runs" / name).stat().st_mtime_ns == mtime
    assert (out / "envelope.md").exists()


@pytest.mark.parametrize("command", ["robustness", "tune", "self-tune"])
@pytest.mark.parametrize("value", ["0", "-1", "nan"])
def test_a_bad_study_timeout_is_refused(command, value, tmp_path, capsys):
    out = tmp_path / "o"
    assert main([command, "--out", str(out), "--timeout", value]) == 2
    err = capsys.readouterr().err
    assert err == f"error: --timeout: must be a positive number of seconds, got {float(value)}\n"
    assert not os.path.exists(out)


def test_self_tune_timeout_is_exit_1_in_one_line(tmp_path, capsys):
    out = tmp_path / "s"
    args = ["self-tune", "--out", str(out), "--set", "final_time=100", "--timeout", "0.3"]
    assert main(args) == 1
    err = capsys.readouterr().err.strip().splitlines()  # progress lines, then the error
    assert err[-1] == (
        "error: --timeout of 0.3 s reached: the study stopped before its first episode finished"
    )
    assert [line for line in err if line.startswith("error")] == err[-1:]


def test_self_tune_ctrl_c_exits_130(tmp_path):
    import signal
    import subprocess
    import sys
    import textwrap
    import time
    from pathlib import Path

    import drake_osprey

    out, marker = tmp_path / "s", tmp_path / "started"
    code = textwrap.dedent(
        f"""
        import sys
        from pathlib import Path
        import drake_osprey.loop.limits as limits
        enter = limits.RunLimits.__enter__
        def marked(self):
            result = enter(self)
            Path({str(marker)!r}).write_text("")
            return result
        limits.RunLimits.__enter__ = marked
        from drake_osprey.cli import main
        sys.exit(main(["self-tune", "--out", {str(out)!r}, "--set", "final_time=1000"]))
        """
    )
    root = str(Path(drake_osprey.__file__).resolve().parents[1])
    env = dict(os.environ, PYTHONPATH=root)
    proc = popen_interruptible(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env
    )
    try:
        end = time.monotonic() + 120
        while not marker.exists() and time.monotonic() < end:
            time.sleep(0.05)
        time.sleep(0.3)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 130
    lines = err.decode().strip().splitlines()  # progress lines, then the error
    assert lines[-1] == "error: interrupted before its first episode finished"
    assert [line for line in lines if line.startswith("error")] == lines[-1:]


def test_a_run_interrupted_in_this_process_stops_the_study_instead_of_being_recorded(
    monkeypatch,
):
    import drake_osprey.simulation as simulation
    from drake_osprey.loop.limits import INTERRUPTED
    from drake_osprey.scenario import paper_scenario
    from drake_osprey.studies.records import FAILED
    from drake_osprey.studies.worker import run_variation

    def interrupted(*args, **kwargs):
        raise simulation.SimulationError("interrupted (SIGINT) at t = 1 s", 1.0, INTERRUPTED)

    def diverged(*args, **kwargs):
        raise simulation.SimulationError("simulation diverged at t = 1 s: x = nan", 1.0, "x")

    payload = {
        "name": "a",
        "hash": "h",
        "labels": (),
        "metrics": lambda result: {},
        "backend": "fused",
        "scenario_yaml": paper_scenario().to_yaml(),
    }
    monkeypatch.setattr(simulation, "simulate", interrupted)
    with pytest.raises(KeyboardInterrupt):
        run_variation(payload)
    monkeypatch.setattr(simulation, "simulate", diverged)
    assert run_variation(payload)["status"] == FAILED  # a failed run is still recorded


def test_self_tune_interrupted_keeps_its_finished_episodes(tmp_path, capsys, monkeypatch):
    import json

    import numpy as np

    import drake_osprey.studies.tuning.runs as runs
    import drake_osprey.studies.tuning.self_tune as self_tune

    real, calls = runs.simulate_with_gains, []

    def second_is_interrupted(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(runs, "simulate_with_gains", second_is_interrupted)
    # a rate that never meets the criterion, so that a second episode starts
    monkeypatch.setattr(self_tune, "relative_rate", lambda laws, t_e, e, t_g, g: np.ones(len(t_g)))
    out = tmp_path / "s"
    assert main(["self-tune", "--out", str(out), "--max-episodes", "5"]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    path = out / "self_tuning_partial.json"
    assert err[-1] == (
        f"error: interrupted; its 1 finished episode(s) are in {path} (rerun the same "
        "command to resume)"
    )
    (episode,) = json.loads(path.read_text())["finished_episodes"]
    assert episode["episode"] == 1 and not episode["converged"]
    assert episode["max_relative_rate"] == 1.0 and len(episode["gains"]) == 12
