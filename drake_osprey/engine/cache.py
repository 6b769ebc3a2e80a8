"""The cache of generated loop modules: :func:`load` and :class:`CompiledLoop`.

:func:`load` writes a loop's module (:class:`~drake_osprey.engine.code.LoopSource`) into
the cache folder under the SHA-256 of its text and imports it; numba caches the machine
code next to it (``cache=True``), so a second process only loads it.
"""

from __future__ import annotations

import importlib.util
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drake_osprey.engine.code import LoopSource
from drake_osprey.io.atomic import write_text

__all__ = ["CompiledLoop", "cache_dir", "load"]


def cache_dir() -> Path:
    """``$DRAKE_OSPREY_CACHE`` or ``$XDG_CACHE_HOME/drake_osprey/engine`` (default
    ``~/.cache/drake_osprey/engine``)."""
    explicit = os.environ.get("DRAKE_OSPREY_CACHE")
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "drake_osprey" / "engine"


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
    (numba loads the machine code from its cache when another process compiled it)."""
    if source.digest in _LOADED:
        return _LOADED[source.digest]
    directory = cache_dir() if directory is None else Path(directory)
    name = f"osprey_loop_{source.digest[:24]}"
    path = directory / f"{name}.py"
    start = time.perf_counter()
    if not path.exists() or path.read_text(encoding="utf-8") != source.text:
        write_text(path, source.text)
    cached = any((directory / "__pycache__").glob(f"{name}.rhs-*.nbi"))
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    _warm_up(module, source)
    loaded = CompiledLoop(source, module, path, time.perf_counter() - start, cached)
    _LOADED[source.digest] = loaded
    return loaded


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
    module.integrate_events(
        z,
        p,
        stops,
        kinds,
        table,
        module.N_STATE - module.N_NOISE - module.N_DISCRETE,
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
    )
