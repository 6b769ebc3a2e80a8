"""The record of a self-tuning study's finished episodes, ``self_tuning_partial.json``.

:func:`~drake_osprey.studies.tuning.self_tune.self_tune` with an ``out_dir`` saves the
record after each finished episode (atomically, so a study stopped at any moment by Ctrl-C,
its ``--timeout`` or a kill keeps every finished episode whole) and, when the folder holds
the record of the same study (the same starting scenario and backend: :func:`study_hash`),
continues from its last episode instead of starting over. An episode depends only on the
gains it starts from, and JSON keeps every float exactly, so the resumed study ends with the
same gains as an uninterrupted one. The record is removed when the study's outputs are
written (:func:`discard_episodes`).

Each episode is kept with its gain log (t in s, [diag K, diag beta, diag Lambda] per logged
sample), whether the convergence criterion held and its largest relative gain rate in the
window (1/s); the episode's signals are not kept (a resumed episode's result is None).
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import numpy as np

__all__ = [
    "PARTIAL",
    "discard_episodes",
    "load_episodes",
    "save_episodes",
    "study_hash",
]

#: the record's file name in the study folder
PARTIAL = "self_tuning_partial.json"

#: bumped when the record's content changes, so an older record is not resumed
FORMAT_VERSION = 1


def study_hash(start, backend: str) -> str:
    """SHA-256 of what decides a self-tuning study's episodes: the scenario of its first
    episode (``start``: starting gains and ``controller.self_tuning`` included) and the
    backend."""
    from drake_osprey.studies.runner import scenario_digest_text

    text = f"self-tune format {FORMAT_VERSION}\nbackend {backend}\n"
    return hashlib.sha256((text + scenario_digest_text(start)).encode()).hexdigest()


def save_episodes(out_dir, episodes: list, digest: str | None = None) -> Path:
    """Writes the finished ``episodes`` ([(result, GainLog, converged, worst rate)]) of the
    study ``digest`` (:func:`study_hash`) to ``out_dir/self_tuning_partial.json``
    atomically; the path."""
    from drake_osprey.io.atomic import atomic_write

    rows = [
        {
            "episode": k + 1,
            "converged": bool(c),
            "max_relative_rate": float(w),
            "gains": log.final().tolist(),
            "log": {"t": np.asarray(log.t).tolist(), "gains": np.asarray(log.gains).tolist()},
        }
        for k, (_, log, c, w) in enumerate(episodes)
    ]
    path = Path(out_dir) / PARTIAL
    data = {"format": FORMAT_VERSION, "hash": digest, "interrupted": True}
    # compact: the gain logs (a row per logged sample) are most of it
    text = json.dumps({**data, "finished_episodes": rows}, separators=(",", ":")) + "\n"
    atomic_write(path, lambda f: f.write(text.encode()))
    return path


def load_episodes(out_dir, digest: str, m: int) -> list:
    """The finished episodes saved in ``out_dir`` for the study ``digest`` as
    [(None, GainLog, converged, worst rate)], m outputs; [] when there is no record, it is
    another study's or it is not well formed (the study then starts over)."""
    from drake_osprey.studies.tuning.runs import GainLog

    try:
        data = json.loads((Path(out_dir) / PARTIAL).read_text(encoding="utf-8"))
        if data.get("format") != FORMAT_VERSION or data.get("hash") != digest:
            return []
        episodes = []
        for k, row in enumerate(data["finished_episodes"]):
            t = np.asarray(row["log"]["t"], dtype=float)
            gains = np.asarray(row["log"]["gains"], dtype=float)
            worst, converged = row["max_relative_rate"], row["converged"]
            well_formed = (
                row["episode"] == k + 1
                and isinstance(converged, bool)
                and isinstance(worst, (int, float))
                and not isinstance(worst, bool)
                and math.isfinite(worst)
                and t.ndim == 1
                and t.size >= 1
                and gains.shape == (t.size, 3 * m)
                and np.all(np.isfinite(gains))
                and np.all(np.isfinite(t))
            )
            if not well_formed:
                return []
            episodes.append((None, GainLog(t, gains, m), converged, float(worst)))
        return episodes
    except (OSError, ValueError, TypeError, KeyError, AttributeError):
        return []


def discard_episodes(out_dir) -> None:
    """Removes the record from ``out_dir`` (the study's outputs are written)."""
    path = Path(out_dir) / PARTIAL
    if path.is_file() and not path.is_symlink():
        path.unlink()
