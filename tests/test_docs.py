"""The documentation (the user guide and the API reference, one Sphinx project under docs/)
builds with no warning; its composition example is the README's; the guide's block and
scenario pages show the port tables and every scenario field."""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SOURCE = ROOT / "docs"
DOCS = SOURCE / "api"
GUIDE_PAGES = (
    "getting-started",
    "blocks",
    "composition",
    "scenarios",
    "reproducing",
    "robustness",
    "tuning",
    "engine",
    "benchmarks",
    "reliability",
)


def _readme_composition_code() -> str:
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Composition: the loop in your own Drake diagram") :]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_composition_page_is_the_readme_example():
    page = (DOCS / "composition_example.py").read_text()
    code = page.split('"""', 2)[2].lstrip("\n")
    assert code == _readme_composition_code()
    compile(page, "composition_example.py", "exec")


@pytest.mark.skipif(
    importlib.util.find_spec("sphinx") is None or importlib.util.find_spec("myst_parser") is None,
    reason="sphinx or myst-parser is not installed (the docs extra)",
)
@pytest.mark.slow
def test_docs_build_without_warnings(tmp_path):
    html_root = tmp_path / "html"
    out = html_root / "api"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "sphinx",
            "-W",
            "-E",
            "-q",
            "-b",
            "html",
            str(SOURCE),
            str(html_root),
        ],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "WARNING" not in proc.stderr and "ERROR" not in proc.stderr, proc.stderr[-3000:]
    # a page per subpackage, with a section for every public module found in the package
    import drake_osprey

    package = Path(drake_osprey.__file__).parent
    pages = ("systems", "loop", "engine", "symbolic", "scenario", "studies", "io", "bench")
    for page in (*pages, "examples", "cli"):
        html = (out / f"{page}.html").read_text()
        for path in sorted((package / page).rglob("*.py")):
            parts = path.relative_to(package.parent).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            if any(p.startswith("_") for p in parts):
                continue
            assert f'id="module-{".".join(parts)}"' in html, (page, parts)
    composition = (out / "composition.html").read_text()
    assert "ZeroOrderHold" in composition and "configure_simulator" in composition
    package_page = (out / "package.html").read_text()
    for module in ("simulation", "result", "result_access"):
        assert f'id="module-drake_osprey.{module}"' in package_page, module
    assert "to_dataframe" in package_page
    # the user guide: every page, in the index's toctree
    index = (html_root / "index.html").read_text()
    for page in GUIDE_PAGES:
        assert (html_root / "guide" / f"{page}.html").exists(), page
        assert f'href="guide/{page}.html"' in index, page
    assert 'href="api/index.html"' in index
    # the blocks page shows each block under its public name with its constructor and ports
    blocks = (html_root / "guide" / "blocks.html").read_text()
    assert 'id="drake_osprey.systems.AircraftPlant"' not in blocks  # :no-index: copies
    assert (
        'drake_osprey.systems.</span></span><span class="sig-name descname">'
        '<span class="pre">AircraftPlant</span>' in blocks
    )
    assert "initial_state_input" in blocks and '<th class="head"><p>direction</p></th>' in blocks
    assert "\U0001d4e3" not in blocks
    # the scenario page's table: a row per field of the schema
    from drake_osprey.scenario.field_reference import FIELD_UNITS

    scenarios = (html_root / "guide" / "scenarios.html").read_text()
    for path in FIELD_UNITS:
        assert (
            f'<code class="docutils literal notranslate"><span class="pre">{path}</span>'
            in scenarios
        ), path


def test_docs_host_builds_the_same_project_with_the_docs_extra():
    tomllib = pytest.importorskip("tomllib", reason="tomllib needs Python 3.11")
    import yaml

    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    config = yaml.safe_load((ROOT / ".readthedocs.yaml").read_text())
    assert config["version"] == 2
    assert config["sphinx"] == {"configuration": "docs/conf.py", "fail_on_warning": True}
    install = config["python"]["install"]
    assert install == [{"method": "pip", "path": ".", "extra_requirements": ["docs"]}]
    docs = pyproject["project"]["optional-dependencies"]["docs"]
    assert any(d.startswith("sphinx") for d in docs) and any(
        d.startswith("myst-parser") for d in docs
    )
    test = pyproject["project"]["optional-dependencies"]["test"]
    assert set(docs) <= set(test)  # the test extra builds the docs too


def test_the_sdist_carries_what_builds_the_guide():
    """MANIFEST.in puts into the sdist docs/conf.py, the pages it reads and every image they
    show, so the guide builds from an unpacked sdist (checked by hand with python -m build
    --sdist and sphinx-build -W on the result)."""
    import fnmatch

    rules = [line.split() for line in (ROOT / "MANIFEST.in").read_text().splitlines()]
    rules = [r for r in rules if r and not r[0].startswith("#")]
    grafts = [r[1] for r in rules if r[0] == "graft"]
    includes = [p for r in rules if r[0] == "include" for p in r[1:]]
    recursive = [(r[1], r[2:]) for r in rules if r[0] == "recursive-include"]

    def shipped(path: str) -> bool:
        return (
            any(path.startswith(g + "/") for g in grafts)
            or any(fnmatch.fnmatch(path, p) for p in includes)
            or any(
                path.startswith(d + "/") and any(fnmatch.fnmatch(Path(path).name, p) for p in ps)
                for d, ps in recursive
            )
        )

    assert shipped("docs/conf.py") and shipped("docs/index.md") and shipped("docs/api/index.rst")
    pages = [SOURCE / "index.md", *sorted((SOURCE / "guide").glob("*.md"))]
    for page in pages:
        for target in re.findall(r"!\[[^]]*\]\(([^)]+)\)", page.read_text()):
            path = (page.parent / target).resolve().relative_to(ROOT).as_posix()
            assert shipped(path), (page.name, path)
