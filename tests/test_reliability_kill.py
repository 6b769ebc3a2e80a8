"""kill -9 of ``simulate`` at random moments: the output folder holds one
complete run, either the previous one or the new one, never a mix or a partial run."""

from __future__ import annotations

import json
import os
import random
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import drake_osprey

CLI = [sys.executable, "-m", "drake_osprey.cli", "simulate"]
FIGURES = 6


def _env():
    return dict(os.environ, PYTHONPATH=str(Path(drake_osprey.__file__).resolve().parents[1]))


def _args(out: Path, final_time: float):
    return [*CLI, "--out", str(out), "--final-time", str(final_time)] + [
        "--set",
        f"metrics.steady_state_window={final_time / 2}",
    ]


def _complete_run(out: Path) -> float:
    """Checks that ``out`` holds exactly one complete, self-consistent run; returns its
    final time."""
    names = sorted(os.listdir(out))
    assert names == sorted(
        ["summary.json", "trajectory.csv"] + [n for n in names if n.startswith("figure_")]
    )
    assert sum(n.endswith(".png") for n in names) == FIGURES
    summary = json.loads((out / "summary.json").read_text())
    data = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    assert not summary.get("failed")
    assert abs(data[-1, 0] - summary["final_time"]) < 1e-9  # CSV and summary: the same run
    assert summary["scenario"]["final_time"] == summary["final_time"]
    for name in names:
        if name.endswith(".png"):
            assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    return summary["final_time"]


@pytest.mark.slow
def test_kill_9_at_random_moments_leaves_one_complete_run(tmp_path):
    out = tmp_path / "out"
    start = time.perf_counter()
    subprocess.run(_args(out, 0.3), check=True, capture_output=True, timeout=300, env=_env())
    full = time.perf_counter() - start  # how long one run takes on this machine
    current = _complete_run(out)
    rng = random.Random(13)
    outcomes = []
    for i in range(6):
        final_time = round(0.31 + 0.01 * i, 2)
        proc = subprocess.Popen(
            _args(out, final_time), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            env=_env(),
        )  # fmt: skip
        try:
            proc.wait(timeout=rng.uniform(0.5, 1.1) * full)
        except subprocess.TimeoutExpired:
            proc.kill()  # SIGKILL
        proc.wait(timeout=60)
        got = _complete_run(out)
        assert got in (current, final_time)
        outcomes.append("new" if got == final_time else "previous")
        current = got
    # other entries beside out are at most the hidden staging folders of killed runs
    assert all(name == "out" or name.startswith(".out.") for name in os.listdir(tmp_path))
    print("outcomes:", outcomes)
