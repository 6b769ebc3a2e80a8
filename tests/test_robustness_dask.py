"""`drake-osprey robustness --dask ADDRESS` on a real cluster: a scheduler and two workers
started as separate processes with Dask's own command line (``dask scheduler``, ``dask
worker``), against which the envelope equals the local run's; a worker killed mid-sweep
loses no finished point, and a rerun resumes every record."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("distributed")

ROOT = Path(__file__).resolve().parents[1]
DASK = Path(sys.executable).with_name("dask")
#: a small sweep: 2 imperfections of one controller, 1 bisection level, 1 draw, no maps
SWEEP = [
    "--quick",
    "--controllers",
    "robust_optimal",
    "--imperfections",
    "gust_factor,parameter_uncertainty",
    "--iterations",
    "1",
    "--draws",
    "1",
    "--maps",
    "",
    "--no-figures",
]
TIMEOUT = 120  # s, every subprocess


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


def _cli(args):
    return [sys.executable, "-m", "drake_osprey.cli", "robustness", *args]


def _wait(condition, timeout, what):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if condition():
            return
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


@pytest.fixture
def cluster(tmp_path):
    """A scheduler and two single-threaded workers (no nanny: killing a worker kills it),
    each its own process; yields (address, workers); all killed at the end."""
    if not DASK.exists():
        pytest.skip("no dask command line next to this Python")
    scheduler_file = tmp_path / "scheduler.json"
    logs = tmp_path / "dask_logs"
    logs.mkdir()
    processes = []

    def start(args, name):
        log = open(logs / f"{name}.log", "wb")
        process = subprocess.Popen(
            [str(DASK), *args], env=_env(), stdout=log, stderr=subprocess.STDOUT, cwd=tmp_path
        )
        processes.append(process)
        try:  # a daemon that exits at once (bad option, port in use) fails here, not later
            process.wait(timeout=0.5)
        except subprocess.TimeoutExpired:
            return process
        raise AssertionError(f"dask {name} exited with {process.returncode} (see {log.name})")

    try:
        start(
            ["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
             "--scheduler-file", str(scheduler_file)],
            "scheduler",
        )  # fmt: skip
        _wait(scheduler_file.exists, 30, "the scheduler file")
        _wait(lambda: "address" in scheduler_file.read_text() or None, 10, "the address")
        address = json.loads(scheduler_file.read_text())["address"]
        workers = [
            start(
                [
                    "worker",
                    address,
                    "--nthreads",
                    "1",
                    "--nworkers",
                    "1",
                    "--no-nanny",
                    "--no-dashboard",
                    "--name",
                    f"w{k}",
                    "--death-timeout",
                    "60",
                ],
                f"worker{k}",
            )  # fmt: skip
            for k in range(2)
        ]
        from distributed import Client

        with Client(address, timeout=30) as client:
            client.wait_for_workers(2, timeout=60)
        yield address, workers
    finally:
        for process in reversed(processes):
            if process.poll() is None:
                process.send_signal(signal.SIGTERM)
        for process in reversed(processes):
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait(timeout=10)


def _run(args, timeout=TIMEOUT):
    done = subprocess.run(
        _cli(args), env=_env(), capture_output=True, text=True, timeout=timeout, cwd=ROOT
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return done


def _records(folder: Path) -> dict:
    return {p.name: p.read_bytes() for p in (folder / "runs").glob("*.json")}


@pytest.mark.slow
def test_dask_cluster_same_envelope_and_worker_killed_mid_sweep(cluster, tmp_path):
    address, workers = cluster
    local, remote, killed = tmp_path / "local", tmp_path / "dask", tmp_path / "killed"
    _run([*SWEEP, "--out", str(remote), "--dask", address])
    _run([*SWEEP, "--out", str(local), "--workers", "2"])
    envelope = (local / "envelope.csv").read_text()
    assert (remote / "envelope.csv").read_text() == envelope
    assert len(_records(remote)) == len(_records(local)) > 0

    # a worker killed mid-sweep: the finished records stay, the sweep completes on the other
    process = subprocess.Popen(
        _cli([*SWEEP, "--out", str(killed), "--dask", address]),
        env=_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    )
    try:
        _wait(lambda: len(_records(killed)) >= 2, 60, "two finished records")
        before = _records(killed)
        assert process.poll() is None, "the sweep ended before the worker was killed"
        workers[0].kill()
        workers[0].wait(timeout=10)
        out, err = process.communicate(timeout=TIMEOUT)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait(timeout=10)
    assert process.returncode == 0, err[-2000:]
    after = _records(killed)
    assert all(after[name] == data for name, data in before.items())  # none lost or re-run
    assert (killed / "envelope.csv").read_text() == envelope
    assert set(after) == set(_records(local))

    # resume: nothing re-runs (every record file untouched), same envelope
    stamps = {p.name: p.stat().st_mtime_ns for p in (killed / "runs").glob("*.json")}
    (killed / "envelope.csv").unlink()
    _run([*SWEEP, "--out", str(killed), "--workers", "1"])
    assert {p.name: p.stat().st_mtime_ns for p in (killed / "runs").glob("*.json")} == stamps
    assert (killed / "envelope.csv").read_text() == envelope
    shutil.rmtree(tmp_path / "dask_logs", ignore_errors=True)
