"""The cache of generated loop modules: :func:`load` and :class:`CompiledLoop`.

:func:`load` writes a loop's module (:class:`~drake_osprey.engine.code.LoopSource`) into
the cache folder under the SHA-256 of its text and imports it; numba caches the machine
code next to it (``cache=True``, in the folder's ``__pycache__``), so a second process only
loads it. The folder is used only when this user owns it and nobody else can write it
(:mod:`drake_osprey.engine.trust`); the module is compiled from its text (a ``.pyc`` is
never read), and an artifact that fails to load is removed and rebuilt once.
"""

from __future__ import annotations

import os
import sys
import time
import types
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drake_osprey.engine.code import LoopSource
from drake_osprey.engine.trust import private_folder
from drake_osprey.io.atomic import write_text

__all__ = ["CompiledLoop", "cache_dir", "configured_cache_dir", "load"]


def configured_cache_dir() -> Path:
    """``$DRAKE_OSPREY_CACHE`` or ``$XDG_CACHE_HOME/drake_osprey/engine`` (default
    ``~/.cache/drake_osprey/engine``), whether or not it can be trusted."""
    explicit = os.environ.get("DRAKE_OSPREY_CACHE")
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "drake_osprey" / "engine"


def cache_dir() -> Path:
    """The folder of generated modules: :func:`configured_cache_dir`, created with mode
    0700, when this user owns it and neither group nor others can write it; else (one
    warning) a private folder for this process
    (:func:`~drake_osprey.engine.trust.private_folder`)."""
    return private_folder(configured_cache_dir())


@dataclass
class CompiledLoop:
    """An imported generated module and its one-time cost."""

    source: LoopSource
    module: object
    path: Path
    compile_time_s: float  # write + import + compile (or load from numba's cache)
    from_cache: bool  # numba's machine code was already on disk

    @property
    def rhs(self):
        """The generated ``rhs(t, z, p, out)``: dz/dt of the closed loop at time t (s),
        state z (the blocks' state units), e(0) = p (output units)."""
        return self.module.rhs

    @property
    def signals(self):
        """The generated ``signals(t, z, p, out)``: every logged signal at time t (s),
        stacked in the order of ``source.signal_slices`` (each in its own units)."""
        return self.module.signals


_LOADED: dict[str, CompiledLoop] = {}


def load(source: LoopSource, directory: Path | None = None) -> CompiledLoop:
    """Imports (writing it first if needed) the module of ``source`` and compiles it
    (numba loads the machine code from its cache when another process compiled it). A
    cached artifact that fails to load is removed and the module built again, once,
    with a one-line note naming the files removed."""
    if source.digest in _LOADED:
        return _LOADED[source.digest]
    directory = cache_dir() if directory is None else private_folder(Path(directory))
    name = f"osprey_loop_{source.digest[:24]}"
    path = directory / f"{name}.py"
    start = time.perf_counter()
    try:
        loaded = _import(source, name, path)
    except Exception as error:  # a truncated or foreign artifact: numba's or ours
        removed = _remove_artifacts(directory, name, path)
        if not removed:
            raise
        print(
            f"note: engine cache: {path} or numba's files of it failed to load "
            f"({type(error).__name__}: {_first_line(error)}): removed {len(removed)} "
            "files, building again",
            file=sys.stderr,
        )
        loaded = _import(source, name, path)
    loaded.compile_time_s = time.perf_counter() - start
    _LOADED[source.digest] = loaded
    return loaded


def _import(source: LoopSource, name: str, path: Path) -> CompiledLoop:
    """Writes ``path`` unless it holds ``source``'s text byte for byte, then compiles that
    text (never a ``.pyc``) into a fresh module and warms its functions up."""
    data = source.text.encode("utf-8")
    if not path.is_file() or path.read_bytes() != data:
        write_text(path, source.text)
    cached = any((path.parent / "__pycache__").glob(f"{name}.rhs-*.nbi"))
    module = types.ModuleType(name)
    module.__file__ = str(path)
    sys.modules[name] = module
    try:
        exec(compile(data, str(path), "exec"), module.__dict__)
        _warm_up(module, source)
    except BaseException:
        sys.modules.pop(name, None)
        raise
    return CompiledLoop(source, module, path, 0.0, cached)


def _first_line(error: BaseException) -> str:
    text = str(error).strip().splitlines()
    return text[0][:120] if text else ""


def _remove_artifacts(directory: Path, name: str, path: Path) -> list:
    """Removes the module ``path`` and numba's files of it (in ``__pycache__``, or in a
    folder of ``$NUMBA_CACHE_DIR`` when that is set); the paths removed."""
    found = [path] if path.is_file() else []
    found += sorted((directory / "__pycache__").glob(f"{name}.*"))
    numba_dir = os.environ.get("NUMBA_CACHE_DIR")
    if numba_dir:  # the name holds the text's digest: no other file matches it
        found += sorted(Path(numba_dir).glob(f"*/{name}.*"))
    removed = []
    for item in found:
        try:
            item.unlink()
        except OSError:
            continue
        removed.append(item)
    return removed


def _warm_up(module, source: LoopSource) -> None:
    """Compiles (or loads) every function with the types the engine calls them with."""
    z = source.z0.copy()
    p = np.zeros(source.m) if source.p0 is None else source.p0.copy()
    out = np.empty(module.N_SIGNALS)
    module.signals(0.0, z, p, out)
    module.signals_at(np.zeros(1), z.reshape(1, -1), p)
    stops = np.array([0.0, 1e-9])
    kinds = np.zeros(2, dtype=np.int64)
    table = np.zeros((1, max(1, module.N_NOISE)))
    module.initialize(0.0, z, p, z.copy())
    module.record(0.0, z, p, np.empty(max(1, sum(module.DELAY_WIDTHS))))
    module.integrate_events(
        z,
        p,
        stops,
        kinds,
        table,
        module.DELAY_START - module.N_NOISE - module.N_DISCRETE,
        0.1,
        1e-14,
        1e-5,
        1e-5,
        1e6,
        False,
        1e-7,
        10,
        0.9,
        0.2,
        10.0,
        0.04,
        1e-3,
        0.0,
        delays=np.full(len(module.DELAY_WIDTHS), 1.0),
        before=np.zeros(sum(module.DELAY_WIDTHS)),
    )
