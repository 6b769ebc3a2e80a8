"""Issue 10, whole-process target: what a ``drake-osprey simulate`` process no longer does,
and that its outputs did not change.

- the package and ``drake_osprey.systems`` load their public names on first use: every
  name of ``__all__`` is still there and is the object of its defining module;
- a ``simulate`` process imports no third-party package it does not need (matplotlib,
  SciPy, pandas, numba, ...), none of the blocks the default loop does not use, and not
  ``importlib.resources``;
- ``trajectory.csv`` is the text ``np.savetxt(..., fmt="%.10g")`` writes, and reading it
  back gives the result's values to the 10 digits written;
- ``python -m drake_osprey.cli simulate`` ends without the interpreter's teardown, after
  the ``atexit`` handlers; ``DRAKE_OSPREY_FULL_EXIT`` and a failed parse exit normally.
"""

from __future__ import annotations

import importlib
import io
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import drake_osprey
import drake_osprey.systems
from drake_osprey.io.files import format_csv_rows, trajectory_columns, write_run

PYTHON_TIMEOUT = 120  # s, per subprocess

#: modules a default ``simulate --no-figures`` run must not import
NOT_IMPORTED = (
    "matplotlib",
    "scipy",
    "pandas",
    "numba",
    "control",
    "dask",
    "tqdm",
    "cma",
    "importlib.resources",
    "zipfile",
    "drake_osprey.systems.actuator",
    "drake_osprey.systems.discrete_controller",
    "drake_osprey.systems.lqr_controller",
    "drake_osprey.systems.pade_delay",
    "drake_osprey.systems.saturation",
    "drake_osprey.systems.self_tuning_controller",
)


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


@pytest.mark.parametrize("package", [drake_osprey, drake_osprey.systems], ids=lambda p: p.__name__)
def test_every_public_name_is_its_modules_object(package):
    """Each name of ``__all__`` is exported (``getattr``, ``from ... import``, ``dir``) and is
    the very object its defining module holds; unknown names still raise AttributeError."""
    assert set(package._EXPORTS) == set(package.__all__)
    for name in package.__all__:
        defining = importlib.import_module(package._EXPORTS[name])
        assert getattr(package, name) is getattr(defining, name), name
        namespace: dict = {}
        exec(f"from {package.__name__} import {name}", namespace)
        assert namespace[name] is getattr(defining, name)
    assert set(package.__all__) <= set(dir(package))
    with pytest.raises(AttributeError, match="no_such_name"):
        package.no_such_name  # noqa: B018


def test_import_drake_osprey_loads_no_block(run_python, tmp_path):
    """``import drake_osprey`` alone loads only the import-speed helper; the first public
    name used loads its module."""
    proc = run_python(
        """
        import sys
        import drake_osprey
        before = sorted(m for m in sys.modules if m.startswith("drake_osprey"))
        drake_osprey.sdu_factorize
        after = sorted(m for m in sys.modules if m.startswith("drake_osprey"))
        print(before)
        print(after)
        """,
        tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    base = ["drake_osprey", "drake_osprey._import_speed"]
    assert proc.stdout.splitlines() == [str(base), str(base + ["drake_osprey.lemma1"])]


def test_simulate_process_imports_only_what_it_needs(run_python, tmp_path):
    """``simulate --no-figures`` (default scenario, Drake engine) imports none of
    :data:`NOT_IMPORTED` and writes the run."""
    proc = run_python(
        f"""
        import sys
        from drake_osprey.cli import main
        code = main(["simulate", "--out", {str(tmp_path / "out")!r}, "--no-figures"])
        print(code, sorted(m for m in {NOT_IMPORTED!r} if m in sys.modules))
        """,
        tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().splitlines()[-1] == "0 []"
    assert sorted(os.listdir(tmp_path / "out")) == ["summary.json", "trajectory.csv"]


def _savetxt(data) -> str:
    f = io.BytesIO()
    np.savetxt(f, data, delimiter=",", fmt="%.10g")
    return f.getvalue().decode()


def test_csv_rows_are_savetxts_text():
    """format_csv_rows gives np.savetxt's text byte for byte: signs, zeros, NaN and
    infinities, subnormal and huge magnitudes, integers, 1 and more chunks of rows."""
    rng = np.random.default_rng(10)
    values = rng.standard_normal((5000, 7)) * 10.0 ** rng.integers(-320, 300, (5000, 7))
    values[0] = [np.nan, np.inf, -np.inf, -0.0, 0.0, 5e-324, 1.7976931348623157e308]
    values[1] = [1.0, -2.5, 123456789.0, 1234567890.0, 12345678901.0, 1e-5, 0.0001]
    values[2] = [0.12345678905, 2.0000000005, 9.9999999995, 99999.999995, 1e16, 3e-7, 7.0]
    for data in (values, values[:1], values[:, :1], np.empty((0, 3)), np.empty((2, 0))):
        assert format_csv_rows(data) == _savetxt(data), data.shape


def test_trajectory_round_trip(paper_result, tmp_path):
    """trajectory.csv read back (np.loadtxt) gives every value of the result's columns
    as ``%.10g`` rounds it: float(f"{v:.10g}"), so within 5e-10 relative of the value."""
    result = paper_result
    write_run(result, tmp_path / "run", figures=False)
    header, data = trajectory_columns(result)
    text = (tmp_path / "run" / "trajectory.csv").read_text()
    assert text.splitlines()[0] == ",".join(header)
    back = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1)
    assert back.shape == data.shape
    expected = np.array([[float(f"{v:.10g}") for v in row] for row in data.tolist()])
    np.testing.assert_array_equal(back, expected)
    np.testing.assert_allclose(back, data, rtol=5e-10, atol=0.0)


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
    subcommands end with the interpreter's full teardown, as before."""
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
