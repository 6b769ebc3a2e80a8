"""Packaging: one version, declared dependencies, licence and citation, the command line."""

from __future__ import annotations

import ast
import importlib.metadata
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import drake_osprey
from drake_osprey.bench.contenders import ContenderRun
from drake_osprey.bench.runner import check_exit_code, check_targets
from drake_osprey.bench.summary import (
    DEFAULT,
    EXACT,
    PYTHON_CONTROL,
    SCIPY,
    BenchmarkReport,
    Summary,
)
from drake_osprey.cli import build_parser
from drake_osprey.cli.common import install_hint

ROOT = Path(__file__).resolve().parents[1]
#: the imported package (the source tree, or site-packages when installed from a wheel)
PACKAGE = Path(drake_osprey.__file__).resolve().parent

try:
    import tomllib
except ImportError:  # Python 3.10
    tomllib = None


@pytest.fixture(scope="module")
def pyproject():
    if tomllib is None:
        pytest.skip("tomllib needs Python 3.11")
    return tomllib.loads((ROOT / "pyproject.toml").read_text())


def _requirement_name(spec: str) -> str:
    return re.split(r"[\s<>=!~;\[]", spec, maxsplit=1)[0].lower().replace("_", "-")


#: import name -> distribution name, where they differ
DISTRIBUTIONS = {"yaml": "pyyaml", "pydrake": "drake", "control": "control"}


def _imports(path: Path) -> tuple[set[str], set[str]]:
    """Top-level names imported by ``path``: (at module level, inside functions)."""
    tree = ast.parse(path.read_text())
    top, nested = set(), set()
    module_level = {id(node) for node in tree.body}
    for node in ast.walk(tree):
        names = []
        if isinstance(node, ast.Import):
            names = [a.name.split(".")[0] for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module.split(".")[0]]
        (top if id(node) in module_level else nested).update(names)
    return top, nested


def _third_party(names: set[str]) -> set[str]:
    stdlib = set(sys.stdlib_module_names) | {"__future__"}
    local = {path.stem for path in (ROOT / "tests").glob("*.py")}  # the tests' own helpers
    return {DISTRIBUTIONS.get(n, n).lower() for n in names if n not in stdlib | local} - {
        "drake-osprey",
        "drake_osprey",
        "tests",
    }


def test_version_comes_from_one_place(pyproject):
    assert "version" not in pyproject["project"]
    assert "version" in pyproject["project"]["dynamic"]
    attr = pyproject["tool"]["setuptools"]["dynamic"]["version"]["attr"]
    assert attr == "drake_osprey.__version__"
    assert re.fullmatch(r"\d+\.\d+\.\d+", drake_osprey.__version__)
    citation = (ROOT / "CITATION.cff").read_text()
    assert f"\nversion: {drake_osprey.__version__}\n" in citation
    changelog = (ROOT / "CHANGELOG.md").read_text()
    assert f"## [{drake_osprey.__version__}]" in changelog


#: an optional package a whole subpackage imports at module level -> (its extra, the
#: subpackage); the rest of the package imports that subpackage only after checking the
#: package is installed (drake_osprey.engine.run.numba_available)
OPTIONAL_SUBPACKAGES = {"numba": ("engine", "engine")}


def test_numba_is_the_optional_engine_extra(pyproject):
    project = pyproject["project"]
    assert "numba" not in {_requirement_name(s) for s in project["dependencies"]}
    assert project["optional-dependencies"]["engine"] == ["numba"]
    assert "numba" in project["optional-dependencies"]["test"]  # the tests run the engine


def test_every_imported_package_is_declared(pyproject):
    project = pyproject["project"]
    required = {_requirement_name(s) for s in project["dependencies"]}
    extras = {
        name: {_requirement_name(s) for s in specs}
        for name, specs in project["optional-dependencies"].items()
    }
    optional = set().union(*extras.values())
    sources = sorted(PACKAGE.rglob("*.py"))
    assert len(sources) > 40
    for path in sources:
        top, nested = _imports(path)
        allowed = required | {
            name
            for name, (extra, subpackage) in OPTIONAL_SUBPACKAGES.items()
            if path.is_relative_to(PACKAGE / subpackage) and name in extras[extra]
        }
        assert _third_party(top) <= allowed, (path, _third_party(top) - allowed)
        missing = _third_party(nested) - required - optional
        assert not missing, (path, missing)
    # the test extra holds everything the tests import
    test_imports = set()
    for path in sorted((ROOT / "tests").rglob("*.py")):
        top, nested = _imports(path)
        test_imports |= _third_party(top | nested)
    optional_in_tests = {"pandas"}  # skipped without it (pytest.importorskip)
    missing = test_imports - required - extras["test"] - optional_in_tests
    assert not missing, missing


def test_drake_is_a_range_that_holds_the_installed_drake(pyproject):
    (spec,) = [s for s in pyproject["project"]["dependencies"] if _requirement_name(s) == "drake"]
    lower = re.search(r">=\s*([\d.]+)", spec)
    upper = re.search(r"<\s*([\d.]+)", spec)
    assert lower and upper and "==" not in spec, spec

    def key(v):
        return tuple(int(p) for p in v.split("."))

    installed = importlib.metadata.version("drake")
    assert key(lower.group(1)) <= key(installed) < key(upper.group(1)), (spec, installed)
    # CI's second run pins the lower bound (.ci/run, PIP_CONSTRAINT)
    pins = re.findall(
        r"^drake==([\d.]+)$", (ROOT / ".ci/constraints-lowest.txt").read_text(), re.M
    )
    assert pins == [lower.group(1)]
    assert ".ci/constraints-lowest.txt" in (ROOT / ".ci/run").read_text()


def test_ci_runs_the_readme_command_then_the_wheel_from_outside_the_checkout():
    text = (ROOT / ".ci/run").read_text()
    readme = (ROOT / "README.md").read_text()
    first, second = text.split("deactivate", 1)
    # the first run is the README's test command, editable
    assert 'pip install -e ".[test]" && python -m pytest' in first
    assert 'pip install -e ".[test]" && python -m pytest' in readme
    # the second: a wheel, installed with the constraints, tests run from an empty folder
    assert "pip install -e" not in second
    assert "pip wheel --no-deps" in second and 'pip install "$wheel[test]"' in second
    assert "PIP_CONSTRAINT=" in second and 'cd "$(mktemp -d)"' in second
    assert 'DRAKE_OSPREY_EXPECT_INSTALLED=1 python -m pytest "$REPO/tests"' in second


def test_license_py_typed_and_package_data(pyproject):
    # an SPDX expression (PEP 639): setuptools deprecates the {text = ...} table and the
    # licence classifiers, and stops building them after 2027-02-18
    assert pyproject["project"]["license"] == "BSD-3-Clause"
    assert pyproject["project"]["license-files"] == ["LICENSE"]
    assert not [c for c in pyproject["project"]["classifiers"] if c.startswith("License ::")]
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("BSD 3-Clause License")
    assert "Neither the name of the copyright holder" in text  # the third clause
    assert (PACKAGE / "py.typed").exists()  # installed with the package
    assert "py.typed" in pyproject["tool"]["setuptools"]["package-data"]["drake_osprey"]


def test_citation_names_the_paper_and_its_authors():
    text = (ROOT / "CITATION.cff").read_text()
    assert text.startswith("cff-version: 1.2.0")
    flat = " ".join(text.split())
    assert (
        "Output tracking control of an aircraft subject to additive state dependent "
        "disturbance: an optimal control approach" in flat
    )
    for family, given in (("Tanyer", "Ilker"), ("Tatlicioglu", "Enver"), ("Zergeroglu", "Erkan")):
        assert f"family-names: {family}" in text and f"given-names: {given}" in text
    readme = " ".join((ROOT / "README.md").read_text().split())
    assert "Output tracking control of an aircraft subject to additive state dependent" in readme


def _same_package_env() -> dict:
    """The environment of a subprocess that imports the drake_osprey this test imported
    (the checkout, or site-packages when installed from a wheel)."""
    path = [str(PACKAGE.parent)] + [p for p in [os.environ.get("PYTHONPATH")] if p]
    return dict(os.environ, PYTHONPATH=os.pathsep.join(path))


def test_version_flag(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "drake_osprey.cli", "--version"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,  # not the checkout: python -m would import the source tree from it
        env=_same_package_env(),
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == f"drake-osprey {drake_osprey.__version__}"


def _subparsers(parser):
    for action in parser._actions:
        if action.__class__.__name__ == "_SubParsersAction":
            return action.choices
    return {}


MARKUP = re.compile(r"``|:(func|class|mod|meth|attr|data|ref|doc):|`[^`\s][^`]*`")


def test_help_is_plain_text():
    parser = build_parser()
    texts = {"drake-osprey": parser.format_help()}
    for name, sub in _subparsers(parser).items():
        texts[name] = sub.format_help()
    assert set(texts) >= {"drake-osprey", "simulate", "diagram", "bench", "reproduce", "scenario"}
    for name, text in texts.items():
        assert not MARKUP.search(text), (name, MARKUP.search(text).group(0))
    assert "--version" in texts["drake-osprey"]
    assert "--sample-period" in texts["simulate"] and "--figure-style" in texts["simulate"]
    assert "--check" in texts["bench"] and "--quiet" in texts["bench"]


def _run(name, wall, rms):
    return ContenderRun(
        name=name, final_time=20.0, wall_s=wall, sim_wall_s=wall, evaluations=1000, rms=rms,
        samples=10,
    )  # fmt: skip


def _report(ours_wall, pc_wall, exact_wall, scaling_walls, speedup):
    rms = {"pitch_rate": 0.1, "velocity": 0.5}
    summaries = {
        DEFAULT: Summary(DEFAULT, [_run(DEFAULT, ours_wall, rms)]),
        EXACT: Summary(EXACT, [_run(EXACT, exact_wall, rms)]),
        PYTHON_CONTROL: Summary(PYTHON_CONTROL, [_run(PYTHON_CONTROL, pc_wall, rms)]),
        SCIPY: Summary(SCIPY, [_run(SCIPY, 1.0, rms)]),
    }
    scaling = {T: Summary(f"T={T}", [_run("T", w, rms)]) for T, w in scaling_walls.items()}
    study = {"available": True, "runs": 20, "wall_s": {1: 2.0, 2: 2.0 / speedup}}
    study.update(speedup=speedup, target_met=speedup >= 1.7)
    return BenchmarkReport(1, 20.0, summaries, scaling, study=study)


def test_bench_check_exit_code(capsys):
    good = _report(0.3, 5.0, 1.5, {20.0: 0.3, 40.0: 0.6, 80.0: 1.2}, 1.8)
    assert all(check_targets(good).values()) and len(check_targets(good)) == 5
    assert check_exit_code(good, check=True) == 0
    # python-control only 5x slower, cost per simulated second 50% higher at 80 s
    bad = _report(1.0, 5.0, 1.5, {20.0: 0.3, 40.0: 0.6, 80.0: 3.6}, 1.8)
    missed = [k for k, met in check_targets(bad).items() if not met]
    assert len(missed) == 2 and any("10x" in k for k in missed)
    assert check_exit_code(bad, check=False) == 0  # without --check: report only
    assert check_exit_code(bad, check=True) == 1
    err = capsys.readouterr().err
    assert err.count("FAIL: target not met") == 2


def test_install_hint_fits_the_installation(monkeypatch):
    def not_installed(name):
        raise importlib.metadata.PackageNotFoundError(name)

    monkeypatch.setattr(importlib.metadata, "distribution", not_installed)
    assert install_hint("bench", ["control>=0.10", "scipy"]) == 'pip install "control>=0.10" scipy'

    class Dist:
        def __init__(self, info):
            self.info = info

        def read_text(self, name):
            return json.dumps(self.info) if self.info is not None else None

    wheel = Dist(None)  # an install from a wheel has no direct_url.json
    monkeypatch.setattr(importlib.metadata, "distribution", lambda name: wheel)
    assert "-e" not in install_hint("bench", ["scipy"])
    checkout = PACKAGE.parent
    editable = Dist({"url": checkout.as_uri(), "dir_info": {"editable": True}})
    monkeypatch.setattr(importlib.metadata, "distribution", lambda name: editable)
    assert install_hint("bench", ["scipy"]) == f'pip install -e "{checkout}[bench]"'
    elsewhere = Dist({"url": "file:///elsewhere", "dir_info": {"editable": True}})
    monkeypatch.setattr(importlib.metadata, "distribution", lambda name: elsewhere)
    assert install_hint("bench", ["scipy"]) == "pip install scipy"


def _is_relative_to(path: Path, other: Path) -> bool:
    try:
        path.relative_to(other)
        return True
    except ValueError:
        return False


@pytest.mark.skipif(
    os.environ.get("DRAKE_OSPREY_EXPECT_INSTALLED") != "1",
    reason="DRAKE_OSPREY_EXPECT_INSTALLED=1 is set by .ci/run's wheel run only",
)
def test_the_installed_wheel_is_the_package_under_test():
    """.ci/run's second run: drake_osprey comes from site-packages (the wheel), not from
    the checkout and not from an editable install; its data files came with it."""
    import sysconfig

    where = PACKAGE
    print(f"drake_osprey imported from {where}")
    site = {Path(sysconfig.get_paths()[key]).resolve() for key in ("purelib", "platlib")}
    assert any(_is_relative_to(where, s) for s in site), (where, site)
    # (the venv may live inside the checkout, as .ci/run's .venv does)
    assert where != (ROOT / "drake_osprey").resolve(), f"{where} is the checkout's source"
    dist = importlib.metadata.distribution("drake-osprey")
    direct = dist.read_text("direct_url.json")
    if direct:
        assert not json.loads(direct).get("dir_info", {}).get("editable", False), direct
    for name in ("py.typed", "scenario/data/paper_scenario.yaml"):
        assert (where / name).is_file(), name
    assert importlib.metadata.version("drake-osprey") == drake_osprey.__version__
    assert dist.metadata["License-Expression"] == "BSD-3-Clause"
    assert any(Path(f).name == "LICENSE" for f in dist.files or ()), "LICENSE not shipped"
