"""A study runner: many scenario variations, in parallel, saved as they finish, resumable.

:func:`run_study` takes a list of :class:`Variation` (a name and a
:class:`~drake_osprey.scenario.Scenario`) and runs each through
:func:`~drake_osprey.simulation.simulate` on a ``concurrent.futures.Executor``:

- by default a process pool over the machine's cores (``max_workers=1`` runs in this
  process, no pool); any Executor a user passes works the same, for instance the one a
  Dask client gives (``distributed.Client(...).get_executor()``), so a study moves to a
  cluster unchanged;
- workers receive the Scenario (a frozen dataclass of plain values: it pickles, its
  ``SimulatorConfig`` as the config's field values, every float exactly) and return a
  small summary dict, never Drake objects;
- the result of run ``i`` depends only on its variation: randomness must be drawn when
  the variations are built, from ``(seed, run index)`` (see :func:`run_rng`), never in a
  worker, so the numbers do not depend on the number of workers or the completion order;
- with ``out_dir``, every finished run is written at once, atomically, to
  ``out_dir/<name>.json``; a run that fails (diverges, raises) is recorded with its error
  and the others are kept; calling :func:`run_study` again on the same folder skips every
  run whose file holds a successful result for the same variation hash (resume);
- progress on stderr (:class:`~drake_osprey.studies.progress.ProgressBar`): a tqdm bar on a
  terminal, one line per finished run otherwise, nothing with ``progress=False``.

The parts it is made of: the run records and their files
(:mod:`drake_osprey.studies.records`), what a worker runs
(:mod:`drake_osprey.studies.worker`), the process pool (:mod:`drake_osprey.studies.pool`)
and the engine each run gets (:mod:`drake_osprey.studies.engines`). The names the study
code and tests import from here stay importable here: ``RunRecord``, ``StudyResult``,
``FORMAT_VERSION``, ``run_variation``, ``run_batch``, ``available_cpus``,
``worker_count``, ``default_executor`` (looked up here by :func:`run_study`, so replacing
``runner.default_executor`` changes the pool it makes) and ``ProgressBar``.
"""

from __future__ import annotations

import concurrent.futures
import hashlib
import os
import re
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drake_osprey.loop.backends import BACKENDS
from drake_osprey.scenario import Scenario
from drake_osprey.scenario.messages import short_repr
from drake_osprey.studies.pool import available_cpus as available_cpus
from drake_osprey.studies.pool import default_executor, terminate, worker_count
from drake_osprey.studies.progress import ProgressBar, active_progress
from drake_osprey.studies.records import (
    FORMAT_VERSION,
    RunRecord,
    StudyResult,
    load_record,
    save_record,
)
from drake_osprey.studies.worker import chunks, failed_batch, run_batch, run_variation

__all__ = ["Variation", "default_metrics", "run_rng", "run_study", "variation_hash"]


def run_rng(seed: int, index: int) -> np.random.Generator:
    """The random generator of run ``index`` of a study seeded with ``seed``.

    Seeded with the pair, so run ``i`` draws the same numbers whatever the other runs,
    the number of workers or the order in which runs are built.
    """
    return np.random.default_rng([int(seed), int(index)])


@dataclass(frozen=True)
class Variation:
    """One run of a study: a unique ``name`` (the record's file name) and its scenario.

    ``labels`` are free (key, value) pairs copied into the record (e.g. ("Q", "10")).
    """

    name: str
    scenario: Scenario
    backend: str = "fused"
    labels: tuple[tuple[str, str], ...] = ()


def default_metrics(result) -> dict:
    """The summary a worker sends back: ``SimulationResult.summary()`` plus both J's."""
    summary = result.summary()
    # the summary has J (of its J_input) and J_with_u already
    summary["J_u"] = summary["J_with_u"]
    same = summary.get("J_input") == "u_bar" and summary.get("J") is not None
    summary["J_u_bar"] = summary["J"] if same else result.performance_index("u_bar")
    return summary


def _function_name(function: Callable) -> str:
    """Module, name and optional ``version`` attribute of a metrics function (hashed)."""
    version = getattr(function, "version", None)
    suffix = f" version {version}" if version is not None else ""
    return f"{function.__module__}.{function.__qualname__}{suffix}"


def scenario_digest_text(scenario: Scenario) -> str:
    """The text a variation's hash is taken of: the scenario's ``repr`` (a frozen
    dataclass tree of floats, tuples and strings; ``repr`` round-trips every float and is
    far cheaper to make than the YAML), or its YAML when the ``repr`` could be abridged (a
    numpy array in a field)."""
    text = repr(scenario)
    if "array(" in text or "..." in text:
        return scenario.to_yaml()
    return text


def variation_hash(
    variation: Variation, metrics: Callable = default_metrics, scenario_yaml: str | None = None
) -> str:
    """SHA-256 of everything that decides a run's record: scenario
    (:func:`scenario_digest_text`), backend, metrics. ``scenario_yaml`` is accepted for
    compatibility and ignored."""
    text = "\n".join(
        [
            f"format {FORMAT_VERSION}",
            f"backend {variation.backend}",
            f"metrics {_function_name(metrics)}",
            scenario_digest_text(variation.scenario),
        ]
    )
    return hashlib.sha256(text.encode()).hexdigest()


#: a run's name is its record's file name: safe characters only, no leading dot
_RUN_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.+-]{0,99}$")


def _check_variations(variations: Sequence[Variation]) -> None:
    """Validates every variation before any run starts (ValueError naming it)."""
    seen = set()
    for i, variation in enumerate(variations):
        where = f"variations[{i}]"
        if not isinstance(variation, Variation):
            raise ValueError(f"{where}: must be a Variation, got {type(variation).__name__}")
        name = variation.name
        if not isinstance(name, str) or not _RUN_NAME.match(name):
            raise ValueError(
                f"{where}.name: must be 1 to 100 letters, digits, _ . + or - (not starting "
                f"with . + or -), got {short_repr(name)}"
            )
        if name in seen:
            raise ValueError(f"{where}.name: duplicate name {name!r}")
        seen.add(name)
        if variation.backend not in BACKENDS:
            raise ValueError(
                f"{where}.backend: must be one of {', '.join(BACKENDS)}, got {variation.backend!r}"
            )
        try:
            variation.scenario.validate()
        except ValueError as err:
            raise ValueError(f"{where}.scenario ({name!r}): {err}") from None


def run_study(
    variations: Sequence[Variation],
    out_dir: str | os.PathLike | None = None,
    *,
    executor: concurrent.futures.Executor | None = None,
    max_workers: int | None = None,
    metrics: Callable = default_metrics,
    resume: bool = True,
    progress: bool | None = None,
    label: str = "runs",
    engine: str = "auto",
) -> StudyResult:
    """Runs ``variations`` and returns their records (in the order given).

    ``executor``: any ``concurrent.futures.Executor`` (left open; the caller owns it).
    Without one, :func:`~drake_osprey.studies.pool.worker_count` processes
    (``max_workers`` capped at the number of runs and of CPUs) of
    :func:`~drake_osprey.studies.pool.default_executor` (closed at the end, killed on
    Ctrl-C); one worker runs in this process. ``metrics``: a picklable module-level
    function ``SimulationResult -> dict`` run in the worker (its name and ``version``
    attribute, not its code, enter the hash: bump ``version`` when it changes).
    ``out_dir``: the study folder, one ``<name>.json`` per run; with ``resume`` the
    successful records found there for the same variation hash are reused instead of
    re-run. ``progress``: None picks a bar (terminal) or lines; False shows nothing.
    ``engine``: "auto" (default), "compiled" or "drake" (see
    :mod:`drake_osprey.studies.engines`; the first compiled run is checked against Drake).
    """
    _check_variations(variations)
    whole = isinstance(max_workers, int) and not isinstance(max_workers, bool)
    if max_workers is not None and not (whole and max_workers >= 1):
        raise ValueError(f"max_workers: must be a positive integer or None, got {max_workers!r}")
    out = Path(out_dir) if out_dir is not None else None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    records: dict[str, RunRecord] = {}
    todo: list[dict] = []
    for variation in variations:
        digest = variation_hash(variation, metrics)
        if resume and out is not None:
            previous = load_record(out / f"{variation.name}.json", digest)
            if previous is not None:
                records[variation.name] = previous
                continue
        todo.append(
            {
                "name": variation.name,
                "hash": digest,
                "backend": variation.backend,
                "labels": tuple(variation.labels),
                "metrics": metrics,
            }
        )
    from drake_osprey.studies.engines import assign_engines, cross_check_task, record_mismatch

    # The batch's stage is named before the engine is chosen: compiling the engine and its
    # cross-check are stages inside this batch.
    shared = active_progress() if progress is not False else None
    if shared is not None:  # the command's one display (progress.command_progress)
        bar = shared
        bar.set_stage(label)
        bar.expect(len(todo))
    else:
        bar = ProgressBar(len(todo), label=label, enabled=progress)
    by_name = {v.name: v.scenario for v in variations}
    pool_wanted = executor is not None or worker_count(max_workers, len(todo)) > 1
    # With workers, the first-run cross-checks run in the pool next to the compiled runs
    # (a Drake run is most of a compiled study's serial time); compiled records are held
    # back until every check has passed.
    checks = assign_engines(
        todo, [by_name[p["name"]] for p in todo], engine, defer_checks=pool_wanted
    )
    for payload in todo:  # the Scenario itself: it pickles (see scenario_from_payload)
        payload["scenario"] = by_name[payload["name"]]

    held: list[dict] = []  # compiled records waiting for the cross-checks
    on_drake: set = set()  # runs of a structure whose deferred check failed
    payloads = {payload["name"]: payload for payload in todo}

    def finish(record_data: dict, engine_of_run: str = "drake") -> None:
        if engine_of_run == "compiled" and record_data["name"] in on_drake:
            redo(record_data["name"])
            return
        if engine_of_run == "compiled" and pending_checks:
            held.append(record_data)
            return
        record = RunRecord(**record_data)
        records[record.name] = record
        save_record(out, record)
        bar.update(record.ok, record.name)

    pending_checks = set()

    def redo(name: str) -> None:
        """Runs ``name`` again on Drake (its structure's cross-check failed)."""
        payload = dict(payloads[name], engine="drake")
        futures[executor.submit(run_batch, [payload])] = [payload]

    own_executor = None
    workers = 1
    if todo and executor is None and worker_count(max_workers, len(todo)) > 1:
        own_executor = executor = default_executor(worker_count(max_workers, len(todo)))
    try:
        if executor is None:
            for payload in todo:
                finish(run_variation(payload))
        else:
            workers = getattr(executor, "_max_workers", None) or max_workers or 0
            futures = {}
            for checked, check_name, key, names in checks:
                future = executor.submit(cross_check_task, checked, check_name)
                futures[future] = (key, names)
                pending_checks.add(future)
            futures.update(
                (executor.submit(run_batch, chunk), chunk)
                for chunk in chunks(todo, max(int(workers or 1), 1))
            )
            while futures:
                future = next(concurrent.futures.as_completed(futures))
                chunk = futures.pop(future)
                if future in pending_checks:  # a cross-check
                    mismatch = future.result()
                    key, names = chunk
                    if mismatch is not None:
                        record_mismatch(key, names[0], mismatch)
                        on_drake.update(names)
                        for record_data in [r for r in held if r["name"] in on_drake]:
                            held.remove(record_data)
                            redo(record_data["name"])
                    pending_checks.discard(future)
                    if not pending_checks:
                        for record_data in held:
                            finish(record_data)
                        held.clear()
                    continue
                try:
                    batch = future.result()
                except Exception as err:  # the worker itself died (killed, out of memory)
                    batch = failed_batch(chunk, err)
                for payload, record_data in zip(chunk, batch):
                    finish(record_data, payload.get("engine", "drake"))
    except BaseException:  # Ctrl-C, or a failure in this process: stop the workers now
        if own_executor is not None:
            terminate(own_executor)
            own_executor = None
        raise
    finally:
        if own_executor is not None:
            own_executor.shutdown(wait=True, cancel_futures=True)
    ordered = [records[v.name] for v in variations]
    return StudyResult(records=ordered, wall_time_s=time.perf_counter() - start, workers=workers)
