"""What a study's worker process runs: :func:`run_variation` (one run) and
:func:`run_batch` (several), on plain data, returning plain record dicts.

A payload holds the run's name, hash, backend, labels, engine, the Scenario (or its YAML
text, :func:`~drake_osprey.studies.engines.scenario_from_payload`) and the metrics
function: scenarios and module-level functions pickle, Drake objects do not. A
worker never raises for a failing run; the error goes into the record.
"""

from __future__ import annotations

import time
import traceback

import numpy as np

from drake_osprey.studies.records import FAILED, OK

__all__ = ["COMPILED_CHUNK", "chunks", "failed_batch", "run_batch", "run_variation"]


def run_variation(payload: dict) -> dict:
    """Worker entry point: runs one variation given as plain data, returns a record dict.

    ``payload`` holds name, hash, backend, labels, the scenario (a Scenario or its YAML
    text) and the metrics function. Never raises for a failing run: the error goes into
    the record; a run interrupted by Ctrl-C (in this process) raises
    ``KeyboardInterrupt`` instead.
    """
    from drake_osprey.loop.limits import INTERRUPTED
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
        scenario = scenario_from_payload(payload)
        try:
            result = simulate(
                scenario, backend=payload["backend"], engine=payload.get("engine", "drake")
            )
        except SimulationError as err:
            if err.signal == INTERRUPTED:  # Ctrl-C in this process: stop the study, no record
                raise KeyboardInterrupt from None
            record["status"] = FAILED
            record["error"] = f"SimulationError: {err}"
            if err.result is not None and len(err.result.t) > 1:
                try:
                    record["metrics"] = _plain(metrics(err.result))
                except Exception:  # partial metrics are a bonus, never a second failure
                    pass
        else:
            record["metrics"] = _plain(metrics(result))
            record["status"] = OK
    except Exception as err:  # a failing run is recorded, never lost
        record["status"] = FAILED
        record["error"] = f"{type(err).__name__}: {err}\n{traceback.format_exc(limit=8)}"
    record["wall_time_s"] = time.perf_counter() - start
    return record


def run_batch(payloads: list[dict]) -> list[dict]:
    """Worker entry point for several runs: :func:`run_variation` on each, in order."""
    return [run_variation(payload) for payload in payloads]


def failed_batch(payloads: list[dict], err: BaseException) -> list[dict]:
    """The records of ``payloads`` when the worker running them died (killed, out of
    memory) instead of returning."""
    return [
        {
            "name": payload["name"],
            "hash": payload["hash"],
            "labels": dict(payload["labels"]),
            "status": FAILED,
            "error": f"worker failure: {type(err).__name__}: {err}",
        }
        for payload in payloads
    ]


#: compiled runs are short next to one submission's overhead (pickling, a pipe round
#: trip), so they go to a worker in chunks of at most this many that share it; Drake runs
#: are long enough to go one by one
COMPILED_CHUNK = 25


def chunks(todo: list[dict], workers: int) -> list[list[dict]]:
    """Drake runs one per chunk; compiled runs in chunks of at most COMPILED_CHUNK, at
    least four chunks per worker (so a slow chunk does not leave a worker idle)."""
    compiled = [p for p in todo if p.get("engine") == "compiled"]
    batches = [[p] for p in todo if p.get("engine") != "compiled"]
    size = max(1, min(COMPILED_CHUNK, -(-len(compiled) // (4 * workers))))
    batches += [compiled[i : i + size] for i in range(0, len(compiled), size)]
    return batches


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
