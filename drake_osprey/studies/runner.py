"""A study runner: many scenario variations, in parallel, saved as they finish, resumable.

:func:`run_study` takes a list of :class:`Variation` (a name and a
:class:`~drake_osprey.scenario.Scenario`) and runs each through
:func:`~drake_osprey.loop.run.simulate` on a ``concurrent.futures.Executor``:

- by default a process pool over the machine's cores (``max_workers=1`` runs in this
  process, no pool); any Executor a user passes works the same, for instance the one a
  Dask client gives (``distributed.Client(...).get_executor()``), so a study moves to a
  cluster unchanged;
- workers receive plain text (the scenario as YAML, which round-trips floats exactly;
  Drake's ``SimulatorConfig`` does not pickle) and return a small summary dict, never
  Drake objects;
- the result of run ``i`` depends only on its variation: randomness must be drawn when
  the variations are built, from ``(seed, run index)`` (see :func:`run_rng`), never in a
  worker, so the numbers do not depend on the number of workers or the completion order;
- with ``out_dir``, every finished run is written at once, atomically, to
  ``out_dir/<name>.json``; a run that fails (diverges, raises) is recorded with its error
  and the others are kept; calling :func:`run_study` again on the same folder skips every
  run whose file holds a successful result for the same variation hash (resume);
- progress on stderr (:class:`~drake_osprey.studies.progress.ProgressBar`): a tqdm bar on a
  terminal, one line per finished run otherwise, nothing with ``progress=False``.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import hashlib
import json
import multiprocessing
import os
import re
import threading
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drake_osprey.io.files import atomic_write
from drake_osprey.loop.backends import BACKENDS
from drake_osprey.scenario import Scenario
from drake_osprey.scenario.messages import short_repr
from drake_osprey.studies.progress import ProgressBar

__all__ = [
    "FORMAT_VERSION",
    "Variation",
    "RunRecord",
    "StudyResult",
    "default_metrics",
    "run_rng",
    "run_batch",
    "run_variation",
    "run_study",
    "variation_hash",
    "ProgressBar",
]

#: bumped when the content of a run record changes, so old records are not reused (2: the
#: compiled engine's RMS, MSE and J come from its integrals of e and u, not trapezoids)
FORMAT_VERSION = 2

_OK = "ok"
_FAILED = "failed"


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
    dataclass tree of floats, tuples and strings; ``repr`` round-trips every float, and
    costs about 0.2 ms against about 15 ms for its YAML), or its YAML when the ``repr``
    could be abridged (a numpy array in a field)."""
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


@dataclass(frozen=True)
class RunRecord:
    """What a study keeps of one run (also the content of ``<name>.json``).

    ``status`` is "ok" or "failed"; a failed run has ``error`` (the message) and, when the
    simulation got that far, the metrics of its partial result.
    """

    name: str
    hash: str
    status: str
    metrics: dict = field(default_factory=dict)
    error: str | None = None
    labels: dict = field(default_factory=dict)
    wall_time_s: float = 0.0
    resumed: bool = False  # True when read back from a previous study, not re-run

    @property
    def ok(self) -> bool:
        """Whether the run succeeded (``status`` is "ok")."""
        return self.status == _OK

    def to_json(self) -> dict:
        """The record as the JSON object of ``<name>.json``: its fields (``wall_time_s`` in
        s) without ``resumed``, plus ``format`` (FORMAT_VERSION)."""
        data = dataclasses.asdict(self)
        data.pop("resumed")
        data["format"] = FORMAT_VERSION
        return data

    @classmethod
    def from_json(cls, data: dict) -> RunRecord:
        """The record read back from a :meth:`to_json` object, marked ``resumed``."""
        data = dict(data)
        data.pop("format", None)
        return cls(**data, resumed=True)


def run_variation(payload: dict) -> dict:
    """Worker entry point: runs one variation given as plain data, returns a record dict.

    ``payload`` holds name, hash, backend, labels, the scenario as YAML text and the
    metrics function. Never raises for a failing run: the error goes into the record.
    """
    from drake_osprey.simulation import SimulationError, simulate
    from drake_osprey.studies.engines import scenario_from_payload

    start = time.perf_counter()
    record = {
        "name": payload["name"],
        "hash": payload["hash"],
        "labels": dict(payload["labels"]),
        "metrics": {},
        "error": None,
    }
    metrics = payload["metrics"]
    try:
        scenario = scenario_from_payload(payload)  # the full YAML, or a base and changes
        try:
            result = simulate(
                scenario, backend=payload["backend"], engine=payload.get("engine", "drake")
            )
        except SimulationError as err:
            record["status"] = _FAILED
            record["error"] = f"SimulationError: {err}"
            if err.result is not None and len(err.result.t) > 1:
                try:
                    record["metrics"] = _plain(metrics(err.result))
                except Exception:  # partial metrics are a bonus, never a second failure
                    pass
        else:
            record["metrics"] = _plain(metrics(result))
            record["status"] = _OK
    except Exception as err:  # a failing run is recorded, never lost
        record["status"] = _FAILED
        record["error"] = f"{type(err).__name__}: {err}\n{traceback.format_exc(limit=8)}"
    record["wall_time_s"] = time.perf_counter() - start
    return record


#: compiled runs (a few ms each) go to a worker in chunks of at most this many, so that
#: one submission's overhead (pickling, a pipe round trip) is shared; Drake runs
#: (hundreds of ms) go one by one
COMPILED_CHUNK = 25


def run_batch(payloads: list[dict]) -> list[dict]:
    """Worker entry point for several runs: :func:`run_variation` on each, in order."""
    return [run_variation(payload) for payload in payloads]


def _chunks(todo: list[dict], workers: int) -> list[list[dict]]:
    """Drake runs one per chunk; compiled runs in chunks of at most COMPILED_CHUNK, at
    least four chunks per worker (so a slow chunk does not leave a worker idle)."""
    compiled = [p for p in todo if p.get("engine") == "compiled"]
    chunks = [[p] for p in todo if p.get("engine") != "compiled"]
    size = max(1, min(COMPILED_CHUNK, -(-len(compiled) // (4 * workers))))
    chunks += [compiled[i : i + size] for i in range(0, len(compiled), size)]
    return chunks


def _plain(value):
    """Numpy scalars/arrays to JSON-friendly Python values."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    return value


@dataclass
class StudyResult:
    """The records of a study, in the order of its variations."""

    records: list[RunRecord]
    wall_time_s: float
    workers: int

    @property
    def ok(self) -> list[RunRecord]:
        """The records of the runs that succeeded, in the variations' order."""
        return [r for r in self.records if r.ok]

    @property
    def failed(self) -> list[RunRecord]:
        """The records of the runs that failed, in the variations' order."""
        return [r for r in self.records if not r.ok]

    @property
    def resumed(self) -> list[RunRecord]:
        """The records read back from a previous study instead of re-run."""
        return [r for r in self.records if r.resumed]

    def __getitem__(self, name: str) -> RunRecord:
        for record in self.records:
            if record.name == name:
                return record
        raise KeyError(name)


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


def _load_record(path: Path, digest: str) -> RunRecord | None:
    """The successful record saved at ``path`` for hash ``digest``, else None."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        record = RunRecord.from_json(data)
    except (OSError, ValueError, TypeError):
        return None
    if data.get("format") != FORMAT_VERSION or record.hash != digest or not record.ok:
        return None
    if not _well_formed(record, path.stem):  # a valid hash does not make valid content
        return None
    return record


def _well_formed(record: RunRecord, name: str) -> bool:
    """The fields of a saved record have the types a fresh record has."""
    number = (int, float)
    return (
        record.name == name
        and isinstance(record.metrics, dict)
        and all(isinstance(k, str) for k in record.metrics)
        and isinstance(record.labels, dict)
        and (record.error is None or isinstance(record.error, str))
        and isinstance(record.wall_time_s, number)
        and not isinstance(record.wall_time_s, bool)
    )


def _save(out: Path | None, record: RunRecord) -> None:
    if out is None:
        return
    text = json.dumps(record.to_json(), indent=2, allow_nan=True) + "\n"
    atomic_write(out / f"{record.name}.json", lambda f: f.write(text.encode()))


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
    any thread: forking then is unsafe) they come from a "forkserver" that imports them
    once ("spawn" where neither exists).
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


def _terminate(executor) -> None:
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
    Without one, :func:`worker_count` processes (``max_workers`` capped at the number of
    runs and of CPUs) of :func:`default_executor` (closed at the end, killed on Ctrl-C);
    one worker runs in this process. ``metrics``: a picklable module-level
    function ``SimulationResult -> dict`` run in the worker (its name and ``version``
    attribute, not its code, enter the hash: bump ``version`` when it changes).
    ``out_dir``: the study folder, one ``<name>.json`` per run; with ``resume`` the
    successful records found there for the same variation hash are reused instead of
    re-run. ``progress``: None picks a bar (terminal) or lines; False shows nothing.
    ``engine``: "auto" (default), "compiled" or "drake" (see
    :mod:`drake_osprey.studies.engines`; the first compiled run is checked against Drake).
    """
    _check_variations(variations)
    out = Path(out_dir) if out_dir is not None else None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    records: dict[str, RunRecord] = {}
    todo: list[dict] = []
    for variation in variations:
        digest = variation_hash(variation, metrics)
        if resume and out is not None:
            previous = _load_record(out / f"{variation.name}.json", digest)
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
    from drake_osprey.studies.engines import (
        EngineMismatch,
        assign_engines,
        cross_check_task,
        forget_checks,
    )

    by_name = {v.name: v.scenario for v in variations}
    pool_wanted = executor is not None or worker_count(max_workers, len(todo)) > 1
    # With workers, the first-run cross-checks run in the pool next to the compiled runs
    # (a Drake run is most of a compiled study's serial time); compiled records are held
    # back until every check has passed.
    checks = assign_engines(
        todo, [by_name[p["name"]] for p in todo], engine, defer_checks=pool_wanted
    )
    for payload in todo:  # the full YAML only where no compact form was assigned
        if "scenario_base_yaml" not in payload:
            payload["scenario_yaml"] = by_name[payload["name"]].to_yaml()
    bar = ProgressBar(len(todo), label=label, enabled=progress)

    held: list[dict] = []  # compiled records waiting for the cross-checks

    def finish(record_data: dict, engine_of_run: str = "drake") -> None:
        if engine_of_run == "compiled" and pending_checks:
            held.append(record_data)
            return
        record = RunRecord(**record_data)
        records[record.name] = record
        _save(out, record)
        bar.update(record.ok, record.name)

    pending_checks = set()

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
            for base_yaml, check_name in checks:
                future = executor.submit(cross_check_task, base_yaml, check_name)
                futures[future] = None
                pending_checks.add(future)
            futures.update(
                (executor.submit(run_batch, chunk), chunk)
                for chunk in _chunks(todo, max(int(workers or 1), 1))
            )
            for future in concurrent.futures.as_completed(futures):
                chunk = futures[future]
                if chunk is None:  # a cross-check
                    mismatch = future.result()
                    if mismatch is not None:
                        forget_checks()
                        raise EngineMismatch(mismatch)
                    pending_checks.discard(future)
                    if not pending_checks:
                        for record_data in held:
                            finish(record_data)
                        held.clear()
                    continue
                try:
                    batch = future.result()
                except Exception as err:  # the worker itself died (killed, out of memory)
                    batch = [
                        {
                            "name": payload["name"],
                            "hash": payload["hash"],
                            "labels": dict(payload["labels"]),
                            "status": _FAILED,
                            "error": f"worker failure: {type(err).__name__}: {err}",
                        }
                        for payload in chunk
                    ]
                for payload, record_data in zip(chunk, batch):
                    finish(record_data, payload.get("engine", "drake"))
    except BaseException:  # Ctrl-C, or a failure in this process: stop the workers now
        if own_executor is not None:
            _terminate(own_executor)
            own_executor = None
        raise
    finally:
        if own_executor is not None:
            own_executor.shutdown(wait=True, cancel_futures=True)
    ordered = [records[v.name] for v in variations]
    return StudyResult(records=ordered, wall_time_s=time.perf_counter() - start, workers=workers)
