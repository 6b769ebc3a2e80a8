"""Shared fixtures: one paper run per test session (each takes about half a second)."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")


@pytest.fixture(scope="session")
def paper():
    from drake_osprey.scenario import paper_scenario

    return paper_scenario()


@pytest.fixture(scope="session")
def paper_result(paper):
    from drake_osprey.simulation import simulate

    return simulate(paper)


@pytest.fixture(autouse=True)
def _fresh_engine_checks():
    """Every test starts with no structure cross-checked (studies.engines checks each
    structure once per process)."""
    from drake_osprey.studies.engines import forget_checks

    forget_checks()


@pytest.fixture
def run_python():
    """``run_python(code, cwd)``: runs the dedented ``code`` in a fresh interpreter with the
    drake_osprey under test first on PYTHONPATH and the Agg backend; a 120 s timeout."""
    import drake_osprey

    package_root = str(Path(drake_osprey.__file__).resolve().parents[1])

    def run(code: str, cwd) -> subprocess.CompletedProcess:
        env = dict(os.environ, MPLBACKEND="Agg")
        env["PYTHONPATH"] = os.pathsep.join(
            [package_root] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else [])
        )
        return subprocess.run(
            [sys.executable, "-c", textwrap.dedent(code)],
            capture_output=True,
            text=True,
            timeout=120,
            env=env,
            cwd=cwd,
        )

    return run
