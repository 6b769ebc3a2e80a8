"""The process pool of a study: how many workers, how they start, how they stop.

Workers die with the study (Linux ``PR_SET_PDEATHSIG``) and ignore Ctrl-C (the study's
process handles it and kills them, :func:`terminate`), so a killed or interrupted study
leaves no process behind; its finished records are already saved.
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
import threading

__all__ = ["available_cpus", "completed", "default_executor", "terminate", "worker_count"]


def available_cpus() -> int:
    """The CPUs this process may run on (its affinity), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def worker_count(max_workers: int | None, runs: int) -> int:
    """Processes for ``runs`` runs: ``max_workers`` (default: all CPUs), capped at the
    number of runs and of CPUs, at least 1."""
    wanted = available_cpus() if max_workers is None else int(max_workers)
    return max(1, min(wanted, runs, available_cpus()))


_PR_SET_PDEATHSIG = 1


def _die_with_parent() -> None:
    """Worker initializer: the kernel kills this worker when its parent dies (Linux
    prctl(PR_SET_PDEATHSIG, SIGKILL)), so a killed study leaves no workers behind."""
    import ctypes
    import signal

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):  # not Linux: the pool's own shutdown still applies
        pass
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle


def default_executor(max_workers: int | None = None) -> concurrent.futures.Executor:
    """A process pool over ``max_workers`` (default: all CPUs, never more) processes that
    die with this process.

    While this process runs only its main thread, workers are forked: they start at once
    with pydrake and the simulation already imported. Otherwise (a Dask client, a GUI,
    any thread: forking then is unsafe) they come from a "forkserver" that imports the
    study runner once ("spawn" where neither exists).
    """
    methods = multiprocessing.get_all_start_methods()
    if "fork" in methods and threading.active_count() == 1:
        method = "fork"
    elif "forkserver" in methods:
        method = "forkserver"
    else:
        method = "spawn"
    context = multiprocessing.get_context(method)
    if method == "forkserver":
        context.set_forkserver_preload(["drake_osprey.studies.runner"])
    return concurrent.futures.ProcessPoolExecutor(
        max_workers=min(max_workers or available_cpus(), available_cpus()),
        mp_context=context,
        initializer=_die_with_parent,
    )


def terminate(executor) -> None:
    """Cancels pending runs and kills the pool's worker processes (finished records are
    already saved)."""
    processes = list(getattr(executor, "_processes", {}).values())
    executor.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        try:
            process.kill()
        except (OSError, ValueError):
            pass
    for process in processes:
        process.join(timeout=5)


def completed(function, calls, workers: int):
    """Runs ``function(*args)`` for every ``args`` of ``calls`` in a
    :func:`default_executor` of ``workers`` processes and yields each call's future as it
    completes; the pool is killed when the caller stops early (an error, Ctrl-C) and shut
    down when every call has completed."""
    import concurrent.futures

    executor = default_executor(workers)
    try:
        futures = [executor.submit(function, *args) for args in calls]
        yield from concurrent.futures.as_completed(futures)
    except BaseException:
        terminate(executor)
        raise
    executor.shutdown(wait=True)
