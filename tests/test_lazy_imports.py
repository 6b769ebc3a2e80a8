"""What a process imports: the package and ``drake_osprey.systems`` load their public names on
first use, and a ``simulate`` process imports only what its run needs.

- every name of ``__all__`` is still there and is the object of its defining module;
- ``import drake_osprey`` alone loads no block;
- a ``simulate --no-figures`` process imports no third-party package it does not need
  (matplotlib, SciPy, pandas, numba, ...), none of the blocks the default loop does not
  use, not ``importlib.resources``, and no module of another subcommand.
"""

from __future__ import annotations

import importlib
import os

import pytest

import drake_osprey
import drake_osprey.systems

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
    "drake_osprey.systems.sampled_delay",
    "drake_osprey.systems.transport_delay",
    "drake_osprey.systems.saturation",
    "drake_osprey.systems.self_tuning_controller",
)
#: the packages of the other subcommands' work: the benchmark; the study runner, reproduce,
#: robustness and tuning
OTHER_COMMANDS = ("drake_osprey.bench", "drake_osprey.studies")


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
    base = ["drake_osprey", "drake_osprey._lazy"]
    assert proc.stdout.splitlines() == [str(base), str(base + ["drake_osprey.lemma1"])]


def test_simulate_process_imports_only_what_it_needs(run_python, tmp_path):
    """``main(["simulate", "--no-figures", ...])`` (default scenario, Drake engine) writes the
    run and imports none of :data:`NOT_IMPORTED` and :data:`OTHER_COMMANDS`, and of
    ``drake_osprey.cli`` only ``common`` and ``simulate``."""
    proc = run_python(
        f"""
        import sys
        from drake_osprey.cli import main
        code = main(["simulate", "--out", {str(tmp_path / "out")!r}, "--no-figures"])
        print(code)
        print(sorted(m for m in {NOT_IMPORTED!r} if m in sys.modules))
        print(sorted(m for m in sys.modules if m.startswith({OTHER_COMMANDS!r})))
        print(sorted(m for m in sys.modules if m.startswith("drake_osprey.cli.")))
        """,
        tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    code, not_imported, other_commands, cli = proc.stdout.strip().splitlines()[-4:]
    assert code == "0"
    assert not_imported == "[]"
    assert other_commands == "[]"
    assert cli == "['drake_osprey.cli.common', 'drake_osprey.cli.simulate']"
    assert sorted(os.listdir(tmp_path / "out")) == ["summary.json", "trajectory.csv"]
