"""numba is optional (the ``engine`` extra): without it every study and ``simulate --engine
compiled`` runs on Drake after one line that says how to install the engine.

With numba installed, each test runs its command in a fresh interpreter in which numba
cannot be imported (``sys.modules["numba"] = None``). ``.ci/run`` also runs this file after
uninstalling numba (``DRAKE_OSPREY_EXPECT_NO_NUMBA=1``): then nothing is blocked, and the
first test checks that numba really is absent.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import drake_osprey
from drake_osprey.install_hints import install_hint

TIMEOUT = 300  # s, per subprocess
NO_NUMBA = os.environ.get("DRAKE_OSPREY_EXPECT_NO_NUMBA") == "1"
CHECKOUT = Path(drake_osprey.__file__).resolve().parents[1]
#: the hints for an installation: "pip install numba", or for a checkout installed editable,
#: pip install -e "<checkout>[engine]" (a process finds one or the other metadata first)
HINTS = ("pip install numba", f'pip install -e "{CHECKOUT}[engine]"')
NOTES = tuple(
    f"note: engine compiled: numba is not installed ({hint}: the engine extra, for the "
    "compiled engine); running on Drake"
    for hint in HINTS
)


def _cli_without_numba(args, cwd) -> subprocess.CompletedProcess:
    block = "" if NO_NUMBA else "sys.modules['numba'] = None\n"
    code = f"import sys\n{block}from drake_osprey.cli import main\nsys.exit(main({args!r}))\n"
    env = dict(os.environ, MPLBACKEND="Agg", DRAKE_OSPREY_CACHE=str(Path(cwd) / "cache"))
    root = str(Path(drake_osprey.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join([root] + [p for p in [env.get("PYTHONPATH")] if p])
    return subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        env=env,
        cwd=cwd,
    )


def test_the_hint_names_numba_or_the_checkouts_engine_extra():
    assert install_hint("engine", ["numba"]) in HINTS


def test_numba_is_absent_when_ci_says_so():
    if not NO_NUMBA:
        pytest.skip("numba is installed here; .ci/run runs this file again without it")
    assert importlib.util.find_spec("numba") is None


@pytest.mark.slow
def test_a_study_runs_on_drake_after_one_line(tmp_path):
    out = tmp_path / "envelope"
    args = ["robustness", "--quick", "--controllers", "robust_optimal"]
    args += ["--imperfections", "gust_factor", "--iterations", "1", "--draws", "1"]
    args += ["--maps", "", "--workers", "1", "--out", str(out)]
    proc = _cli_without_numba(args, tmp_path)
    assert proc.returncode == 0, proc.stderr
    notes = [line for line in proc.stderr.splitlines() if line.startswith("note: engine")]
    assert len(notes) == 1 and notes[0] in NOTES, notes
    rows = (out / "envelope.csv").read_text().splitlines()
    assert rows[0].startswith("controller,imperfection") and "gust_factor" in rows[1]
    # nothing was generated or compiled: the engine's cache folder ($DRAKE_OSPREY_CACHE,
    # where it writes every generated module) holds no file
    cache = tmp_path / "cache"
    assert not cache.exists() or not [p for p in cache.rglob("*") if p.is_file()]


def test_simulate_engine_compiled_runs_on_drake_after_one_line(tmp_path):
    args = ["simulate", "--engine", "compiled", "--final-time", "2", "--no-figures"]
    proc = _cli_without_numba([*args, "--out", str(tmp_path / "run")], tmp_path)
    assert proc.returncode == 0, proc.stderr
    notes = [line for line in proc.stderr.splitlines() if line.startswith("note:")]
    assert len(notes) == 1 and notes[0] in NOTES, notes
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["integrator"]["scheme"] == "runge_kutta3"  # Drake's, not the engine's
