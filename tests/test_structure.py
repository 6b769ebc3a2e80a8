"""The package's shape: no import circle, no module over 400 lines, no work-item names in
code or tests, and pydrake left as the user imported it."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

import drake_osprey

PACKAGE = Path(drake_osprey.__file__).resolve().parent
TESTS = Path(__file__).resolve().parent
MAX_LINES = 400
#: names of work items (an issue, task or work-round word with its number), not of what the
#: code does, and session narration; built from parts so that this file does not match itself
WORK_ITEM = re.compile(
    r"(?i)(?<![a-z])(?:"
    + "|".join(("iss" + "ue", "ta" + "sk", "pe" + "rf", "pr" + "oc"))
    + r")[-_ ]?\d+(?!\d)"
    + r"|\b(?:this|last|earlier|previous) "
    + "ses"
    + r"sion\b"
)


def _modules() -> dict[str, Path]:
    """Dotted module name -> file, for every module of the package (``__init__`` as the
    package itself)."""
    modules = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        modules[".".join(parts)] = path
    return modules


def _imported(path: Path, module: str) -> set[str]:
    """Every drake_osprey module that ``path`` imports anywhere (inside functions too,
    ``importlib.import_module("...")`` and ``__import__("...")`` with a literal name)."""
    names = set()
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parent = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(parent + ([base] if base else []))
            names.add(base)
            names.update(f"{base}.{alias.name}" for alias in node.names)
        elif (
            isinstance(node, ast.Call)
            and node.args
            and isinstance(node.args[0], ast.Constant)
            and isinstance(node.args[0].value, str)
            and getattr(node.func, "id", getattr(node.func, "attr", None))
            in ("__import__", "import_module")
        ):
            names.add(node.args[0].value)
    return {n for n in names if n.split(".")[0] == "drake_osprey"}


def _import_graph() -> dict[str, set[str]]:
    modules = _modules()

    def resolve(name: str) -> str | None:
        while name and name not in modules:
            name = name.rpartition(".")[0]
        return name or None

    graph = {}
    for module, path in modules.items():
        targets = {resolve(n) for n in _imported(path, module)}
        # a module importing a package it is inside is not an edge (its parent runs first)
        graph[module] = {
            t for t in targets if t and t != module and not module.startswith(t + ".")
        }
    return graph


def _circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_no_import_circle_among_the_packages_modules():
    assert _circles(_import_graph()) == []


def test_the_circle_finder_finds_a_circle():
    """The check above can fail: two modules importing each other are a circle."""
    graph = {"a": {"b"}, "b": {"a", "c"}, "c": set()}
    assert _circles(graph) == [["a", "b"]]


def test_the_import_graph_sees_imports_inside_functions():
    graph = _import_graph()
    # drake_osprey.simulation imports the engine only inside simulate()
    assert "drake_osprey.engine.run" in graph["drake_osprey.simulation"]
    assert "drake_osprey.loop.run" in graph["drake_osprey.simulation"]


def test_loop_never_imports_the_engine():
    graph = _import_graph()
    for module, targets in graph.items():
        if module.startswith("drake_osprey.loop"):
            assert not any(t.startswith("drake_osprey.engine") for t in targets), module


def test_no_module_over_400_lines():
    sizes = {
        str(path.relative_to(PACKAGE.parent)): len(path.read_text(encoding="utf-8").splitlines())
        for path in PACKAGE.rglob("*.py")
    }
    assert {name: n for name, n in sizes.items() if n > MAX_LINES} == {}


@pytest.mark.parametrize("folder", [PACKAGE, TESTS], ids=["package", "tests"])
def test_no_work_item_names_in_code_or_tests(folder):
    found = []
    for path in sorted(folder.rglob("*.py")):
        if WORK_ITEM.search(path.name):
            found.append(f"{path.name}: file name")
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if WORK_ITEM.search(line):
                found.append(f"{path.name}:{number}: {line.strip()}")
    assert found == []


def test_the_work_item_pattern_matches_work_items():
    for text in ("(iss" + "ue 12)", "pe" + "rf10", "test_pr" + "oc10", "this ses" + "sion"):
        assert WORK_ITEM.search(text), text
    for text in ("the issuer", "procedure 3", "performance", "a Dask session"):
        assert not WORK_ITEM.search(text), text


def test_pydrake_is_unpatched_after_import_and_a_run(run_python, tmp_path):
    """``import drake_osprey``, every public block and a fused run (which converts the
    blocks to symbolic form) leave pydrake's template-module lookup the function pydrake
    defined, in both modules that hold it."""
    proc = run_python(
        """
        from pydrake.common import cpp_template
        from pydrake.systems import scalar_conversion

        original = cpp_template._get_module_from_stack
        import drake_osprey as osp

        for name in osp.__all__:
            getattr(osp, name)
        scenario = osp.paper_scenario()
        osp.simulate(scenario.shortened(0.5))
        for module in (cpp_template, scalar_conversion):
            function = module._get_module_from_stack
            assert function is original, (module.__name__, function)
            assert function.__module__ == "pydrake.common.cpp_template", function.__module__
        print("unpatched")
        """,
        tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "unpatched"


def test_the_fast_lookup_is_restored_after_an_error():
    from pydrake.common import cpp_template

    from drake_osprey._lazy import fast_template_lookup

    original = cpp_template._get_module_from_stack
    with pytest.raises(RuntimeError, match="inside"):
        with fast_template_lookup():
            assert cpp_template._get_module_from_stack is not original
            raise RuntimeError("inside")
    assert cpp_template._get_module_from_stack is original
