"""The API reference builds with Sphinx with no warning; its example is the README's."""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs" / "api"


def _readme_composition_code() -> str:
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Composition: the loop in your own Drake diagram") :]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_composition_page_is_the_readme_example():
    page = (DOCS / "composition_example.py").read_text()
    code = page.split('"""', 2)[2].lstrip("\n")
    assert code == _readme_composition_code()
    compile(page, "composition_example.py", "exec")


@pytest.mark.skipif(importlib.util.find_spec("sphinx") is None, reason="sphinx is not installed")
def test_docs_build_without_warnings(tmp_path):
    out = tmp_path / "html"
    proc = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "-E", "-q", "-b", "html", str(DOCS), str(out)],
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
