"""Reliability: outputs never destroy what is not theirs or mix two runs, every
run ends, exit codes 0/1/2/3/130, workers capped and dying with their parent."""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from interrupts import popen_interruptible

import drake_osprey
from drake_osprey.cli import main
from drake_osprey.io import files
from drake_osprey.io.files import check_output_dir, check_output_file
from drake_osprey.scenario import load_scenario
from drake_osprey.scenario.messages import short_repr
from drake_osprey.simulation import SimulationError, simulate
from drake_osprey.studies.runner import available_cpus, worker_count

SHORT = ["--set", "final_time=0.2", "--set", "metrics.steady_state_window=0.1"]
RUN_FILES = {"summary.json", "trajectory.csv"}
CLI = [sys.executable, "-m", "drake_osprey.cli"]


def _env():
    return dict(os.environ, PYTHONPATH=str(Path(drake_osprey.__file__).resolve().parents[1]))


# ---------------------------------------------------------------- output targets
def _targets(tmp_path):
    """Existing things that are not regular files or run folders, each with its content."""
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    link = tmp_path / "link"
    link.symlink_to(victim)
    folder = tmp_path / "folder"
    folder.mkdir()
    (folder / "notes.txt").write_text("mine\n")
    regular = tmp_path / "regular.txt"
    regular.write_text("a file\n")
    return {"fifo": fifo, "link": link, "folder": folder, "regular": regular}, victim


def _snapshot(root: Path) -> dict:
    out = {}
    for path in sorted(root.rglob("*")):
        st = os.lstat(path)
        content = path.read_bytes() if path.is_file() and not path.is_symlink() else None
        out[str(path.relative_to(root))] = (st.st_mode, content)
    return out


@pytest.mark.parametrize("kind", ["fifo", "link", "folder", "regular"])
def test_simulate_out_refuses_what_is_not_a_run_folder(kind, tmp_path, capsys):
    targets, _ = _targets(tmp_path)
    before = _snapshot(tmp_path)
    code = main(["simulate", "--no-figures", "--out", str(targets[kind]), *SHORT])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith(f"error: --out {targets[kind]}: ") and err.count("\n") == 1
    assert _snapshot(tmp_path) == before


@pytest.mark.parametrize("kind", ["fifo", "link", "folder"])
def test_file_outputs_refuse_non_regular_targets(kind, tmp_path, capsys):
    targets, _ = _targets(tmp_path)
    before = _snapshot(tmp_path)
    for argv in (
        ["scenario", "--out", str(targets[kind])],
        ["simulate", "--no-figures", "--out", str(tmp_path / "o"), "--html", str(targets[kind])],
    ):
        assert main([*argv, *SHORT]) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: --") and err.count("\n") == 1
        assert _snapshot(tmp_path) == before  # nothing run, nothing written


def test_html_inside_out_is_refused(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["simulate", "--out", str(out), "--html", str(out / "r.html"), *SHORT]) == 2
    assert "must not lie inside --out" in capsys.readouterr().err
    assert not out.exists()


def test_current_folder_is_never_replaced(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ValueError, match="current folder"):
        check_output_dir(".")
    with pytest.raises(ValueError, match="current folder"):
        check_output_dir(tmp_path.parent)


def test_check_output_file_and_dir_accept_new_and_own(tmp_path):
    assert check_output_file(tmp_path / "new" / "a.yaml") == tmp_path / "new" / "a.yaml"
    assert check_output_dir(tmp_path / "fresh") == tmp_path / "fresh"
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "summary.json").write_text("{}")
    (tmp_path / "run" / "figure_1_velocity.png").write_bytes(b"")
    assert check_output_dir(tmp_path / "run") == tmp_path / "run"
    (tmp_path / "f").write_text("")
    with pytest.raises(ValueError, match="cannot be used as an output"):
        check_output_file(tmp_path / "f" / "x.yaml")


def test_no_figures_leaves_no_earlier_figures(tmp_path):
    out = tmp_path / "o"
    assert main(["simulate", "--out", str(out), *SHORT]) == 0
    assert sum(p.suffix == ".png" for p in out.iterdir()) == 6
    assert main(["simulate", "--no-figures", "--out", str(out), *SHORT]) == 0
    assert {p.name for p in out.iterdir()} == RUN_FILES
    assert sorted(os.listdir(tmp_path)) == ["o"]  # no staging folder left


# ---------------------------------------------------------------- exit code 3
@pytest.mark.parametrize("code", [errno.ENOSPC, errno.EROFS, errno.EACCES])
def test_cannot_write_is_exit_3_one_line(code, tmp_path, monkeypatch, capsys):
    def refuse(*args, **kwargs):
        raise OSError(code, os.strerror(code))

    out = tmp_path / "o"
    monkeypatch.setattr(files.os, "replace", refuse)
    assert main(["simulate", "--no-figures", "--out", str(out), *SHORT]) == 3
    err = capsys.readouterr().err.splitlines()
    assert err[-1] == f"error: {out / 'trajectory.csv'}: cannot write ({os.strerror(code)})"
    assert not out.exists() and os.listdir(tmp_path) == []
    out_file = tmp_path / "s.yaml"
    assert main(["scenario", "--out", str(out_file)]) == 3
    assert capsys.readouterr().err == f"error: {out_file}: cannot write ({os.strerror(code)})\n"
    assert os.listdir(tmp_path) == []


def test_scenario_dash_is_stdout(capsys):
    assert main(["scenario", "--out", "-"]) == 0
    assert load_scenario(data=capsys.readouterr().out) == load_scenario()


# ---------------------------------------------------------------- every run ends
def test_timeout_stops_a_long_run_as_a_failed_run(tmp_path):
    out = tmp_path / "o"
    args = [*CLI, "simulate", "--no-figures", "--out", str(out), "--final-time", "1e4"]
    start = time.perf_counter()
    proc = subprocess.run(
        [*args, "--timeout", "1"], capture_output=True, text=True, timeout=120, env=_env()
    )
    assert time.perf_counter() - start < 100
    assert proc.returncode == 1, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["failed"] is True
    assert "wall-clock limit of 1 s" in summary["failure"]
    assert summary["scenario"]["wall_clock_limit"] == 1.0


def test_collapsing_step_is_a_clean_integrator_failure():
    """A[0][0] = 1e308 makes the derivative overflow: the step collapses (Drake's own check
    misses a NaN error estimate) and the run fails naming time and signal. On RK5: RK3's
    own minimum-step check catches this one (a clean failure too, tested below)."""
    bad = load_scenario(
        overrides=[
            "model.A[0][0]=1e308",
            "final_time=1e-3",
            "metrics.steady_state_window=1e-3",
            "simulator.integration_scheme=runge_kutta5",
        ]
    )
    with pytest.raises(SimulationError) as info:
        simulate(bad)
    assert info.value.signal == "plant state 'velocity'"
    assert "step size collapsed below the minimum step 1e-11 s" in str(info.value)


def test_huge_gain_fails_at_the_minimum_step():
    K = "[[1e12,0,0,0],[0,1e12,0,0],[0,0,1e12,0],[0,0,0,1e12]]"
    with pytest.raises(SimulationError, match=r"below the minimum step size 1(\.0*1)?e-11 s"):
        simulate(load_scenario(overrides=[f"controller.K={K}"]))


def test_default_minimum_step_is_derived(paper):
    """max(1e-6 accuracy, 1e-14 final_time), and below every step the paper run takes."""
    assert paper.minimum_step == max(1e-6 * paper.simulator.accuracy, 1e-14 * 20.0)
    assert (
        load_scenario(overrides=["final_time=1e9", "max_logged_steps=100000000000"]).minimum_step
        == 1e-5
    )
    assert paper.replace(minimum_step_size=1e-4).minimum_step == 1e-4


# ---------------------------------------------------------------- SIGINT
def _wait_for(predicate, timeout):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.05)
    return False


def test_sigint_writes_a_failed_run_and_exits_130(tmp_path):
    out = tmp_path / "o"
    marker = tmp_path / "advancing"
    # a long run; the marker appears once the run is in AdvanceTo (a scenario file would not
    # tell us when), written by a tiny wrapper around the CLI's simulate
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
        sys.exit(main(["simulate", "--no-figures", "--out", {str(out)!r},
                       "--final-time", "1e4"]))
        """
    )
    proc = popen_interruptible(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=_env()
    )
    try:
        assert _wait_for(marker.exists, 120)
        time.sleep(0.3)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 130, err.decode()
    assert err.decode().splitlines() == [err.decode().splitlines()[0]]
    assert "interrupted (SIGINT) at t = " in err.decode()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["failed"] is True and "interrupted" in summary["failure"]


# ---------------------------------------------------------------- workers
def test_worker_count_is_capped():
    cpus = available_cpus()
    assert worker_count(64, 13) == min(13, cpus)
    assert worker_count(None, 1) == 1
    assert worker_count(None, 1000) == cpus
    assert worker_count(2, 1000) == min(2, cpus)


_STUDY = """
import os, sys, time
from pathlib import Path
from drake_osprey.scenario import load_scenario
from drake_osprey.studies.runner import Variation, run_study
import drake_osprey.studies.runner as runner

quick = load_scenario(overrides=["final_time=0.1", "metrics.steady_state_window=0.1"])
slow = load_scenario(overrides=["final_time=1e4"])
out = Path(sys.argv[1])
real = runner.default_executor
def executor(n):
    pool = real(n)
    pool.submit(os.getpid).result()
    for f in [pool.submit(os.getpid) for _ in range(20)]:
        f.result()
    (out.parent / "pids").write_text(" ".join(str(p) for p in pool._processes))
    return pool
runner.default_executor = executor
variations = [Variation("quick", quick), Variation("slow_a", slow), Variation("slow_b", slow)]
try:
    run_study(variations, out, max_workers=64, progress=False)
except KeyboardInterrupt:
    sys.exit(130)
"""


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


@pytest.mark.skipif(available_cpus() < 2, reason="needs a process pool of 2")
@pytest.mark.parametrize("how", ["SIGKILL", "SIGINT"])
def test_workers_die_with_the_study_and_finished_records_stay(how, tmp_path):
    out = tmp_path / "runs"
    proc = popen_interruptible(
        [sys.executable, "-c", _STUDY, str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=_env(),
    )
    pids_file = tmp_path / "pids"
    try:
        assert _wait_for(lambda: (out / "quick.json").exists() and pids_file.exists(), 120)
        pids = [int(p) for p in pids_file.read_text().split()]
        assert 1 <= len(pids) <= min(3, available_cpus())
        proc.send_signal(signal.SIGKILL if how == "SIGKILL" else signal.SIGINT)
        proc.wait(timeout=60)
    finally:
        proc.kill()
    if how == "SIGINT":
        assert proc.returncode == 130
    assert _wait_for(lambda: not any(_alive(p) for p in pids), 30)
    assert json.loads((out / "quick.json").read_text())["status"] == "ok"


# ---------------------------------------------------------------- messages stay bounded
def test_short_repr_of_huge_values_is_bounded():
    row = [1.0] * 10**6
    text = short_repr([row] * 10**6)  # 10^12 entries, shared rows: never rendered whole
    assert text.startswith("[[1.0, 1.0") and len(text) <= 60
    assert len(short_repr(10**100000)) <= 60  # repr() would raise: > 4300 digits
    assert len(short_repr("x" * 10**7)) <= 60
    assert "\x1b" not in short_repr("\x1b[2J")


# ---------------------------------------------------------------- test hygiene
def test_every_subprocess_a_test_starts_has_a_timeout():
    """Static check of tests/*.py: subprocess.run/call/check_* pass timeout=; a function
    that starts a Popen (``subprocess.Popen`` or the tests' ``popen_interruptible``) also
    waits on it with a timeout, unless it returns the Popen to its caller (whose call of it
    is checked the same way)."""
    import ast

    missing = []
    for path in sorted(Path(__file__).parent.glob("*.py")):
        tree = ast.parse(path.read_text())
        for func in ast.walk(tree):
            if not isinstance(func, (ast.FunctionDef, ast.Module)):
                continue
            calls = [n for n in ast.walk(func) if isinstance(n, ast.Call)]
            returned = {id(n.value) for n in ast.walk(func) if isinstance(n, ast.Return)}
            timed = any(any(k.arg == "timeout" for k in c.keywords) for c in calls)
            for call in calls:
                f = call.func
                name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")
                owner = getattr(f.value, "id", "") if isinstance(f, ast.Attribute) else ""
                starts = (owner == "subprocess" and name == "Popen") or (
                    name == "popen_interruptible"
                )
                waits = owner == "subprocess" and name in (
                    "run",
                    "call",
                    "check_call",
                    "check_output",
                )
                if starts and not timed and id(call) not in returned:
                    missing.append(f"{path.name}:{call.lineno}")
                elif waits and not any(k.arg == "timeout" for k in call.keywords):
                    missing.append(f"{path.name}:{call.lineno}")
    assert missing == []


def test_exit_codes_are_in_every_help(capsys):
    for argv in (["--help"], ["simulate", "--help"], ["reproduce", "--help"]):
        with pytest.raises(SystemExit):
            main(argv)
        text = capsys.readouterr().out
        for code in ("  0 ", "  1 ", "  2 ", "  3 ", "  130 "):
            assert code in text, (argv, code)


def test_record_with_a_valid_hash_but_bad_content_is_rerun(tmp_path):
    from drake_osprey.studies.runner import Variation, run_study

    quick = load_scenario(overrides=["final_time=0.1", "metrics.steady_state_window=0.1"])
    first = run_study([Variation("a", quick)], tmp_path, max_workers=1, progress=False)
    path = tmp_path / "a.json"
    data = json.loads(path.read_text())
    for bad in ({"metrics": [1, 2]}, {"labels": "x"}, {"name": "b"}, {"wall_time_s": "1"}):
        path.write_text(json.dumps({**data, **bad}))  # the hash still matches
        again = run_study([Variation("a", quick)], tmp_path, max_workers=1, progress=False)
        assert not again.records[0].resumed and again.records[0].ok
    path.write_text(json.dumps(data))
    assert run_study([Variation("a", quick)], tmp_path, max_workers=1).records[0].resumed
    assert first.records[0].hash == data["hash"]


def test_html_after_a_run_without_samples_is_skipped_not_an_error(tmp_path, capsys):
    """A run that failed at t = 0 has one sample: no replay, no exit 2 (the run's own exit
    code stands)."""
    import argparse
    import types

    from drake_osprey.cli.common import write_html

    page = tmp_path / "r.html"
    write_html(argparse.Namespace(html=str(page)), types.SimpleNamespace(t=[0.0]))
    assert "no replay written" in capsys.readouterr().out
    assert not page.exists()
