"""What the first compiled run of a structure will cost: :func:`compile_state`, :func:`min_runs`.

The one-off cost of the compiled engine depends on what is already on this machine: the
structure's generated module and numba's machine code for it (a load), numba's cache of the
engine's other code but not this module (generate and compile the loop), or nothing (numba
compiles everything). A study compiles a structure when it has enough runs for the engine's
per-run saving to pay that cost back: :data:`RUNS_TO_PAY_BACK` (measured, see
``benchmarks/engine_imperfections.py`` and ``docs/delays/README.md``). :func:`remember` writes
which module a structure generated into the cache folder (``structures.txt``), so the next
process knows before generating anything.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

__all__ = ["RUNS_TO_PAY_BACK", "compile_state", "min_runs", "remember"]

#: compile state -> fewest runs of one structure worth compiling it: the one-off cost (0.8 s
#: with the module and numba's code on disk, 3.8 s with numba's cache warm but no module,
#: 15 s with both empty) over the per-run saving of the engine on a Drake run
RUNS_TO_PAY_BACK = {"on_disk": 5, "numba_warm": 21, "cold": 84}

INDEX = "structures.txt"


def _structure_digest(key) -> str:
    return hashlib.sha256(repr(key).encode()).hexdigest()[:24]


def _index(directory: Path) -> dict:
    try:
        lines = (directory / INDEX).read_text(encoding="utf-8").splitlines()
    except OSError:
        return {}
    return dict(line.split(" ", 1) for line in lines if " " in line)


def remember(key, module_name: str, directory: Path) -> None:
    """Records that structure ``key`` generated module ``module_name`` in ``directory``."""
    from drake_osprey.io.atomic import write_text

    index = _index(directory)
    digest = _structure_digest(key)
    if index.get(digest) == module_name:
        return
    index[digest] = module_name
    write_text(directory / INDEX, "".join(f"{k} {v}\n" for k, v in sorted(index.items())))


def _numba_caches(directory: Path) -> list[Path]:
    """Where numba keeps the machine code of modules in ``directory``: its ``__pycache__``,
    or with ``NUMBA_CACHE_DIR`` set, that folder's subfolders named after ``directory``."""
    import os

    folders = [directory / "__pycache__"]
    root = os.environ.get("NUMBA_CACHE_DIR")
    if root and Path(root).is_dir():
        folders += [p for p in Path(root).iterdir() if p.name.startswith(f"{directory.name}_")]
    return folders


def compile_state(key, directory: Path) -> str:
    """``on_disk`` (the structure's module in ``directory`` and numba's code for it),
    ``numba_warm`` (numba's code of some other loop module) or ``cold``."""
    caches = _numba_caches(directory)
    name = _index(directory).get(_structure_digest(key))
    if name and (directory / f"{name}.py").exists():
        if any(any(cache.glob(f"{name}.rhs-*.nbi")) for cache in caches):
            return "on_disk"
    if any(any(cache.glob("osprey_loop_*.nbi")) for cache in caches):
        return "numba_warm"
    return "cold"


def min_runs(key, directory: Path) -> int:
    """Fewest runs of structure ``key`` worth compiling (:data:`RUNS_TO_PAY_BACK`)."""
    return RUNS_TO_PAY_BACK[compile_state(key, Path(directory))]
