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


def _compile(scenario) -> str | None:
    """Worker task: compiles ``scenario``'s module into the engine cache; None when the
    engine cannot run it (the study's own engine choice says why)."""
    from drake_osprey.engine.structure import EngineUnsupported, compiled_loop

    try:
        return compiled_loop(scenario).path.name
    except EngineUnsupported:
        return None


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
    returns how many it compiled. A compilation that fails is left to the study (its
    ``compiled_loop`` meets the failure again and reports it)."""
    from drake_osprey.engine.cache import cache_dir, configured_cache_dir
    from drake_osprey.engine.trust import numba_cache_reason

    if workers <= 1 or cache_dir() != configured_cache_dir() or numba_cache_reason():
        return 0  # nothing to run side by side, or nothing another process could reuse
    missing = missing_structures(scenarios)
    if len(missing) <= 1:
        return 0
    import concurrent.futures

    from drake_osprey.studies.pool import default_executor, terminate
    from drake_osprey.studies.progress import announce

    workers = min(workers, len(missing))
    announce(f"compiling the engine for {len(missing)} structures in {workers} processes")
    executor = default_executor(workers)
    done = 0
    try:
        futures = [executor.submit(_compile, scenario) for scenario in missing]
        for future in concurrent.futures.as_completed(futures):
            try:
                done += future.result() is not None
            except Exception:  # noqa: BLE001 - the study's own compilation reports it
                pass
    except BaseException:
        terminate(executor)
        raise
    executor.shutdown(wait=True)
    return done
