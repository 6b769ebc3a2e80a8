"""Source trees side by side: the environment in which a subprocess runs one tree's
drake_osprey, for ``python -m benchmarks.startup`` and ``python -m benchmarks.compare_trees``.

A tree is a folder holding ``drake_osprey/`` (a checkout, a worktree, ``git archive`` output).
Its subprocesses get it alone on ``PYTHONPATH`` and run in an empty folder: ``python -c`` and
``python -m`` put the working folder first on ``sys.path``, so a folder holding another
``drake_osprey`` would shadow the tree. Bytecode is written (``PYTHONDONTWRITEBYTECODE``
removed) under one shared ``PYTHONPYCACHEPREFIX`` folder, so no tree is written to and every
tree, and the pydrake import they are compared with, reads its modules from ``.pyc`` files
alike once a first untimed run has written them.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

__all__ = ["base_environment", "check_tree", "describe_tree", "parse_tree", "tree_environment"]


def parse_tree(value: str) -> Path:
    """The tree ``value`` (a folder holding ``drake_osprey/__init__.py``) as an absolute path;
    ValueError naming ``--tree`` otherwise."""
    tree = Path(value).expanduser().resolve()
    if not (tree / "drake_osprey" / "__init__.py").is_file():
        raise ValueError(f"--tree: {value} holds no drake_osprey/__init__.py")
    return tree


def base_environment(pycache_prefix: Path) -> dict[str, str]:
    """This process's environment without ``PYTHONPATH`` and ``PYTHONDONTWRITEBYTECODE``,
    bytecode under ``pycache_prefix``, the Agg backend, and the normal ``simulate`` exit
    (``DRAKE_OSPREY_FULL_EXIT`` removed)."""
    env = dict(os.environ)
    for name in ("PYTHONPATH", "PYTHONDONTWRITEBYTECODE", "DRAKE_OSPREY_FULL_EXIT"):
        env.pop(name, None)
    env["PYTHONPYCACHEPREFIX"] = str(pycache_prefix)
    env["MPLBACKEND"] = "Agg"
    return env


def tree_environment(tree: Path, pycache_prefix: Path) -> dict[str, str]:
    """:func:`base_environment` with ``tree`` alone on ``PYTHONPATH``."""
    return dict(base_environment(pycache_prefix), PYTHONPATH=str(tree))


def check_tree(tree: Path, env: dict[str, str], cwd: str, timeout: float) -> None:
    """Raises RuntimeError unless ``import drake_osprey`` in ``env`` and ``cwd`` imports the
    package of ``tree`` (and not, say, an installed or editable copy)."""
    proc = subprocess.run(
        [sys.executable, "-c", "import drake_osprey; print(drake_osprey.__file__)"],
        capture_output=True,
        text=True,
        env=env,
        cwd=cwd,
        timeout=timeout,
    )
    expected = tree / "drake_osprey" / "__init__.py"
    got = proc.stdout.strip().splitlines()[-1] if proc.stdout.strip() else proc.stderr.strip()
    if proc.returncode != 0 or Path(got).resolve() != expected:
        raise RuntimeError(f"--tree {tree}: import drake_osprey gave {got!r}, not {expected}")


def describe_tree(tree: Path) -> str:
    """The tree's git commit (short), with ``+ uncommitted changes`` when its work tree
    differs from it, or ``not a git checkout``."""
    try:
        commit = subprocess.run(
            ["git", "-C", str(tree), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            timeout=30,
        )
        if commit.returncode != 0:
            return "not a git checkout"
        status = subprocess.run(
            ["git", "-C", str(tree), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=30,
        )
    except (OSError, subprocess.TimeoutExpired):
        return "not a git checkout"
    changed = " + uncommitted changes" if status.stdout.strip() else ""
    return f"commit {commit.stdout.strip()}{changed}"
