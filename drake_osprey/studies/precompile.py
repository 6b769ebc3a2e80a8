"""Compiling a study's generated loop modules side by side before its runs: :func:`precompile`.

From empty caches a study is bound by compilation: every structure's module takes seconds
of numba, and :func:`~drake_osprey.studies.engines.assign_engines` compiles each in the
study's own process, one after the other, when its group comes up (the workers wait).
:func:`precompile` compiles the modules a study will need that are not on this machine yet
in local worker processes, several at once, into the engine cache; the study's process then
only loads them (about a second each) and its engine choice sees them on disk. It compiles
nothing when the cache is not usable across processes (an untrusted folder is replaced by a
private one per process), with one worker, or when at most one module is missing.
"""

from __future__ import annotations

__all__ = ["precompile"]


def _compile(scenario, directory: str, numba_cache: str | None) -> None:
    """Worker task: compiles ``scenario``'s module into the engine cache ``directory`` (the
    study's: a worker started from a fork server has the server's environment, not the
    study's). Nothing when numba would keep its code elsewhere than the study's numba
    cache, or when the engine cannot run it (the study's own engine choice says why)."""
    import os

    if os.environ.get("NUMBA_CACHE_DIR") != numba_cache:
        return  # numba read its cache folder when this process imported it
    os.environ["DRAKE_OSPREY_CACHE"] = directory  # this worker's own setting
    from drake_osprey.engine.structure import EngineUnsupported, compiled_loop

    try:
        compiled_loop(scenario)
    except EngineUnsupported:
        pass


def missing_structures(scenarios) -> list:
    """One scenario of every structure among ``scenarios`` that the engine runs and whose
    module is not compiled on this machine yet, in order of first appearance."""
    from drake_osprey.engine.cache import cache_dir
    from drake_osprey.engine.costs import compile_state
    from drake_osprey.engine.structure import structure_key
    from drake_osprey.simulation import engine_unsupported

    seen, missing = set(), []
    for scenario in scenarios:
        key = structure_key(scenario)
        try:
            hash(key)
        except TypeError:
            continue  # not a structure the index names: compiled when it comes up
        if key in seen:
            continue
        seen.add(key)
        if engine_unsupported(scenario) is not None:
            continue
        if compile_state(key, cache_dir()) != "on_disk":
            missing.append(scenario)
    return missing


def precompile(scenarios, workers: int) -> int:
    """Compiles the module of every structure among ``scenarios`` that is not on this
    machine yet (:func:`missing_structures`) in ``workers`` local processes at once;
    returns how many are now on disk for this process. A compilation that fails is left
    to the study (its ``compiled_loop`` meets the failure again and reports it)."""
    import os

    from drake_osprey.engine.cache import cache_dir, configured_cache_dir
    from drake_osprey.engine.costs import compile_state
    from drake_osprey.engine.structure import structure_key
    from drake_osprey.engine.trust import numba_cache_reason

    directory = cache_dir()
    if workers <= 1 or directory != configured_cache_dir() or numba_cache_reason():
        return 0  # nothing to run side by side, or nothing another process could reuse
    missing = missing_structures(scenarios)
    if len(missing) <= 1:
        return 0
    from drake_osprey.studies.pool import completed
    from drake_osprey.studies.progress import announce

    workers = min(workers, len(missing))
    announce(f"compiling the engine for {len(missing)} structures in {workers} processes")
    numba_cache = os.environ.get("NUMBA_CACHE_DIR")
    calls = [(scenario, str(directory), numba_cache) for scenario in missing]
    for _ in completed(_compile, calls, workers):
        pass  # a failure is not raised here: the study's own compilation meets it and says so
    return sum(compile_state(structure_key(s), directory) == "on_disk" for s in missing)
