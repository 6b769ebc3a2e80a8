"""How a ``drake-osprey`` process ends: ``python -m drake_osprey.cli simulate`` ends without
the interpreter's teardown, after the ``atexit`` handlers (:func:`drake_osprey.cli.exit_fast`);
``DRAKE_OSPREY_FULL_EXIT``, an exit code other than 0 or 1, another subcommand and a profiler
get the normal exit.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import drake_osprey

PYTHON_TIMEOUT = 120  # s, per subprocess


def _env() -> dict:
    """The environment of a subprocess: the drake_osprey under test (the checkout, or the
    installed wheel in CI's second run) first on PYTHONPATH, the Agg backend."""
    env = dict(os.environ, MPLBACKEND="Agg")
    package_root = str(Path(drake_osprey.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join(
        [package_root] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else [])
    )
    env.pop("DRAKE_OSPREY_FULL_EXIT", None)
    return env


def _cli(args, tmp_path, **env):
    return subprocess.run(
        [sys.executable, "-c", _CLI_WITH_PROBES, *args],
        capture_output=True,
        text=True,
        timeout=PYTHON_TIMEOUT,
        env=dict(_env(), **env),
        cwd=tmp_path,
    )


#: ``python -m drake_osprey.cli`` plus an atexit handler and an object whose __del__ runs
#: only in the interpreter's teardown
_CLI_WITH_PROBES = """
import atexit, sys
sys.argv[0] = "drake-osprey"
atexit.register(lambda: print("atexit handler ran", flush=True))
class Probe:
    def __del__(self):
        print("teardown ran", flush=True)
probe = Probe()
import runpy
runpy.run_module("drake_osprey.cli", run_name="__main__")
"""


def test_simulate_exits_without_teardown_after_atexit(tmp_path):
    """The finished simulate process ran the atexit handlers, flushed its output, wrote
    its run and exited 0 without the teardown (the probe's __del__ did not run)."""
    proc = _cli(["simulate", "--out", "out", "--no-figures"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert "wrote out/" in lines and lines[-1] == "atexit handler ran"
    assert "teardown ran" not in lines
    assert sorted(os.listdir(tmp_path / "out")) == ["summary.json", "trajectory.csv"]


@pytest.mark.parametrize(
    "args, env, code",
    [
        (["simulate", "--out", "out", "--no-figures"], {"DRAKE_OSPREY_FULL_EXIT": "1"}, 0),
        (["simulate", "--out", "out", "--final-time", "-1"], {}, 2),
        (["scenario"], {}, 0),
    ],
    ids=["full-exit-variable", "bad-input", "other-command"],
)
def test_other_exits_keep_the_teardown(tmp_path, args, env, code):
    """DRAKE_OSPREY_FULL_EXIT, an exit code other than 0/1 (bad input: 2) and the other
    subcommands end with the interpreter's full teardown."""
    proc = _cli(args, tmp_path, **env)
    assert proc.returncode == code, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[-2:] == ["atexit handler ran", "teardown ran"]


def test_a_profiler_still_writes_its_results(tmp_path):
    """Under ``python -m cProfile`` the process exits normally, so the profile is written."""
    proc = subprocess.run(
        [sys.executable, "-m", "cProfile", "-o", "prof.out", "-m", "drake_osprey.cli"]
        + ["simulate", "--out", "out", "--no-figures"],
        capture_output=True,
        text=True,
        timeout=PYTHON_TIMEOUT,
        env=_env(),
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "prof.out").stat().st_size > 0
