"""Short runs: the default steady-state window fits any final time (the last quarter of the
run, at most 5 s); a window the user sets that does not fit is a one-line error (exit 2)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import drake_osprey
from drake_osprey.scenario import MetricsParameters, paper_scenario

CLI_TIMEOUT = 300  # s


def _cli(args, cwd) -> subprocess.CompletedProcess:
    env = dict(os.environ, MPLBACKEND="Agg")
    root = str(Path(drake_osprey.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join([root] + [p for p in [env.get("PYTHONPATH")] if p])
    return subprocess.run(
        [sys.executable, "-m", "drake_osprey.cli", *args],
        capture_output=True,
        text=True,
        timeout=CLI_TIMEOUT,
        env=env,
        cwd=cwd,
    )


@pytest.mark.parametrize(
    "final_time, window", [(0.1, 0.025), (2.0, 0.5), (8.0, 2.0), (20.0, 5.0), (60.0, 5.0)]
)
def test_default_window_is_the_last_quarter_at_most_5_s(final_time, window):
    scenario = paper_scenario().replace(final_time=final_time)
    assert scenario.metrics.steady_state_window is None
    assert scenario.steady_state_window == pytest.approx(window, rel=1e-12)


def test_a_set_window_is_kept_and_one_that_does_not_fit_is_refused():
    paper = paper_scenario()
    assert (
        paper.replace(metrics=MetricsParameters(steady_state_window=1.5)).steady_state_window
        == 1.5
    )
    with pytest.raises(ValueError) as info:
        paper.replace(final_time=2.0, metrics=MetricsParameters(steady_state_window=5.0))
    assert (
        str(info.value) == "metrics.steady_state_window: must be in (0, final_time = 2], got 5.0"
    )


def test_simulate_final_time_2_writes_a_run_with_the_default_window(tmp_path):
    out = tmp_path / "X"
    proc = _cli(["simulate", "--final-time", "2", "--out", str(out)], tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "(max steady-state error: max |e| over the last 0.5 s)" in proc.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["final_time"] == 2.0 and summary["steady_state_window"] == 0.5
    assert (out / "figure_5_tracking_error.png").exists()
    # max |e| over the last 0.5 s, computed here from the trajectory's columns
    table = np.genfromtxt(out / "trajectory.csv", delimiter=",", names=True)
    late = table["t"] >= 2.0 - 0.5
    for name, value in summary["max_steady_state_error"].items():
        assert value == pytest.approx(np.abs(table[f"e_{name}"][late]).max(), rel=1e-6, abs=1e-12)


def test_simulate_with_a_window_that_does_not_fit_is_one_line_exit_2(tmp_path):
    args = ["simulate", "--final-time", "2", "--set", "metrics.steady_state_window=5"]
    proc = _cli([*args, "--out", str(tmp_path / "X")], tmp_path)
    assert proc.returncode == 2
    assert proc.stderr == (
        "error: metrics.steady_state_window: must be in (0, final_time = 2], got 5.0\n"
    )
    assert not (tmp_path / "X").exists()
