"""Sphinx configuration of the drake-osprey documentation: the user guide (Markdown, MyST)
and the API reference (autodoc + napoleon).

Build: ``sphinx-build -W -b html docs docs/_build/html`` from the repository root
(``pip install -e ".[docs]"``). Read: only :data:`include_patterns` (the index, ``guide/``,
``api/`` and the pages listed in :data:`MORE_PAGES`); the study outputs committed under
``docs/`` (``docs/robustness``, ``docs/tuning``, ``docs/reproduction``) are files the guide
points to, not pages. A page added under ``docs/<topic>/`` goes into ``MORE_PAGES`` and
into the "More topics" toctree of ``docs/index.md``.

Each API page holds a line ``.. osprey-modules:: drake_osprey.<subpackage>``, replaced when
the page is read by one ``automodule`` section per public module found in that subpackage,
so a module added later is documented without editing the page. A guide page's line
``<!-- osprey-scenario-fields -->`` becomes the table of every scenario field
(:func:`drake_osprey.scenario.field_reference.field_reference_markdown`).
"""

from __future__ import annotations

import importlib
import pkgutil
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import drake_osprey  # noqa: E402

project = "drake-osprey"
author = "the drake-osprey developers"
copyright = "2026, the drake-osprey developers"
release = drake_osprey.__version__
version = release

extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon", "myst_parser"]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
#: pages under docs/<topic>/ that other work adds (also listed in index.md's "More topics")
MORE_PAGES: list[str] = [
    "margins/README.md",
    "aircraft/index.md",
    "aircraft/comparison.md",
]
include_patterns = ["index.md", "guide/**", "api/**", *MORE_PAGES]
myst_heading_anchors = 3
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"show-inheritance": True}
napoleon_google_docstring = True
napoleon_numpy_docstring = True
exclude_patterns = ["_build", "api/_build"]
html_theme = "alabaster"
html_static_path: list[str] = []
# Drake's own classes are not documented here: references to them stay plain text.
nitpicky = False

MARKER = ".. osprey-modules::"
FIELDS_MARKER = "<!-- osprey-scenario-fields -->"


def public_modules(package: str) -> list[str]:
    """Dotted names of the public modules under ``package`` (recursively), sorted."""
    pkg = importlib.import_module(package)
    names = []
    for info in pkgutil.walk_packages(pkg.__path__, prefix=package + "."):
        parts = info.name.split(".")
        if any(part.startswith("_") for part in parts):
            continue
        names.append(info.name)
    return sorted(names)


def module_sections(package: str) -> str:
    """reST for the package's docstring and one section per public module."""
    lines = [f".. automodule:: {package}", ""]
    for name in public_modules(package):
        lines += [name, "-" * len(name), "", f".. automodule:: {name}", "   :members:", ""]
    return "\n".join(lines)


def _expand(app, docname, source) -> None:
    text = source[0]
    if FIELDS_MARKER in text:
        from drake_osprey.scenario.field_reference import field_reference_markdown

        source[0] = text.replace(FIELDS_MARKER, field_reference_markdown())
        return
    if MARKER not in text:
        return
    out = []
    for line in text.splitlines():
        if line.startswith(MARKER):
            out.append(module_sections(line[len(MARKER) :].strip()))
        else:
            out.append(line)
    source[0] = "\n".join(out) + "\n"


_LITERAL = re.compile(r"(``.*?``)")


def _escape_bars(app, what, name, obj, options, lines) -> None:
    """Docstrings are plain text written for a terminal too: |e| means an absolute value,
    not a reST substitution, so every | outside ``literals`` is escaped."""
    for i, line in enumerate(lines):
        if "|" in line:
            parts = _LITERAL.split(line)
            lines[i] = "".join(
                p if p.startswith("``") else re.sub(r"(?<!\\)\|", r"\\|", p) for p in parts
            )


def setup(app):
    app.connect("source-read", _expand)
    app.connect("autodoc-process-docstring", _escape_bars)
    return {"parallel_read_safe": True}
