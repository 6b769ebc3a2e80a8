"""YAML and input files: a small file never costs much memory or time, an endless
or huge input is refused after a bounded read, and no byte-level mutation of the paper
scenario gives anything but exit 0 (valid) or 2 (one-line error), within a time bound."""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from drake_osprey.cli import main
from drake_osprey.scenario import load_scenario
from drake_osprey.scenario.schema import _paper_text
from drake_osprey.scenario.yaml_strict import MAX_YAML_BYTES

MEMORY_LIMIT = 1 << 30  # address space of the child, bytes: `scenario` needs under 800 MiB
CLI = [sys.executable, "-m", "drake_osprey.cli"]


def _bounded(args, timeout=60):
    """Runs the CLI in a child limited to MEMORY_LIMIT of address space and ``timeout``."""

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))

    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1]))
    return subprocess.run(
        [*CLI, *args], preexec_fn=limit, capture_output=True, text=True, timeout=timeout, env=env
    )


def _billion_laughs(levels=9) -> str:
    lines = ["l0: &l0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    for i in range(1, levels):
        lines.append(f"l{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * 9) + "]")
    return "\n".join(lines) + "\nmodel: *l8\n"


def test_the_limit_leaves_room_for_a_valid_scenario():
    """The memory bound below is meaningful: the paper scenario loads under it."""
    proc = _bounded(["scenario"])
    assert proc.returncode == 0, proc.stderr
    assert load_scenario(data=proc.stdout) == load_scenario()


def test_alias_bomb_is_refused_within_memory_and_time(tmp_path):
    path = tmp_path / "laughs.yaml"
    path.write_text(_billion_laughs())  # 9^9 = 387 million strings when expanded
    assert path.stat().st_size < 1000
    start = time.perf_counter()
    proc = _bounded(["scenario", "--scenario", str(path)])
    assert time.perf_counter() - start < 60
    assert proc.returncode == 2
    assert proc.stderr == f"error: {path}: aliases (*l0) are not allowed (line 2, column 10)\n"


def test_large_file_is_refused_after_a_bounded_read(tmp_path):
    path = tmp_path / "big.yaml"
    row = "[" + ", ".join(["1.0"] * 50) + "]"
    with open(path, "w") as f:  # 64 MiB of a valid-looking list
        f.write("model:\n  A:\n")
        while f.tell() < 64 << 20:
            f.write(f"    - {row}\n" * 1000)
    proc = _bounded(["scenario", "--scenario", str(path)])
    assert proc.returncode == 2
    assert proc.stderr == (
        f"error: {path}: the scenario file is larger than the limit of {MAX_YAML_BYTES} bytes\n"
    )


def test_fifo_and_endless_sources_are_refused_without_reading(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)  # opening it would block: it must not be opened at all
    proc = _bounded(["scenario", "--scenario", str(fifo)], timeout=60)
    assert proc.returncode == 2
    assert proc.stderr == f"error: {fifo}: the scenario file must be a regular file\n"
    proc = _bounded(["reproduce", "--out", str(tmp_path / "r"), "--params", "/dev/zero"])
    assert proc.returncode == 2
    assert proc.stderr == "error: /dev/zero: the parameters file must be a regular file\n"
    assert not (tmp_path / "r").exists()


def test_params_file_with_an_alias_is_one_line(tmp_path, capsys):
    path = tmp_path / "p.yaml"
    path.write_text("a: &a 1\nmonte_carlo_runs: *a\n")
    assert main(["reproduce", "--out", str(tmp_path / "r"), "--params", str(path)]) == 2
    assert (
        capsys.readouterr().err
        == f"error: {path}: aliases (*a) are not allowed (line 2, column 19)\n"
    )


# ---------------------------------------------------------------- fuzz
PAPER = _paper_text().encode()
TIME_BOUND = 30.0  # s per example: generous, the point is that every example ends

mutation = st.tuples(
    st.sampled_from(["replace", "insert", "delete", "duplicate"]),
    st.integers(0, len(PAPER) - 1),
    st.binary(min_size=1, max_size=8)
    | st.sampled_from([b"&a ", b"*a", b"!!python/object ", b"_", b":", b"- ", b"{", b"\xff"]),
)


def _mutate(data: bytes, changes) -> bytes:
    for kind, at, payload in changes:
        at %= max(len(data), 1)
        if kind == "replace":
            data = data[:at] + payload + data[at + len(payload) :]
        elif kind == "insert":
            data = data[:at] + payload + data[at:]
        elif kind == "delete":
            data = data[:at] + data[at + len(payload) :]
        else:
            end = data.find(b"\n", at) + 1 or len(data)
            data = data[:end] + data[at:end] + data[end:]
    return data


def _run_with_bound(argv):
    """main(argv) in a thread; fails the test when it has not ended within TIME_BOUND."""
    box = {}

    def target():
        try:
            box["code"] = main(argv)
        except BaseException as err:  # anything but a return code is a failure
            box["error"] = err

    worker = threading.Thread(target=target, daemon=True)
    start = time.perf_counter()
    worker.start()
    worker.join(TIME_BOUND)
    assert not worker.is_alive(), f"{argv} did not end within {TIME_BOUND} s"
    if "error" in box:
        raise box["error"]
    return box["code"], time.perf_counter() - start


@settings(
    max_examples=120,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(st.lists(mutation, min_size=1, max_size=4))
def test_mutated_yaml_bytes_exit_0_or_2(tmp_path, capsys, changes):
    path = tmp_path / "mutated.yaml"
    path.write_bytes(_mutate(PAPER, changes))
    code, _ = _run_with_bound(["scenario", "--scenario", str(path), "--out", "-"])
    captured = capsys.readouterr()
    assert code in (0, 2)
    if code == 2:
        assert captured.err.startswith("error: ") and captured.err.count("\n") == 1
        assert "Traceback" not in captured.err


@settings(
    max_examples=12,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(st.lists(mutation, min_size=1, max_size=2))
def test_mutated_yaml_bytes_simulate_exit_0_1_or_2(tmp_path, capsys, changes):
    path = tmp_path / "mutated.yaml"
    path.write_bytes(_mutate(PAPER, changes))
    out = tmp_path / "out"
    argv = ["simulate", "--scenario", str(path), "--out", str(out), "--no-figures"]
    argv += ["--final-time", "0.05", "--set", "metrics.steady_state_window=0.05"]
    code, _ = _run_with_bound([*argv, "--timeout", "20"])
    captured = capsys.readouterr()
    assert code in (0, 1, 2)
    if code == 2:
        assert captured.err.startswith("error: ") and captured.err.count("\n") == 1
    else:
        assert (out / "summary.json").is_file()


@pytest.mark.parametrize("text", [b"\xff\xfe", b"model: {A: [[1e999]]}\n", b"\x00" * 10])
def test_odd_bytes_are_one_line(text, tmp_path, capsys):
    path = tmp_path / "odd.yaml"
    path.write_bytes(text)
    assert main(["scenario", "--scenario", str(path)]) == 2
    assert capsys.readouterr().err.count("\n") == 1
