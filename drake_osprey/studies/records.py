"""What a study keeps of its runs: :class:`RunRecord` (also the content of a study folder's
``<name>.json``), :class:`StudyResult`, and saving and reading back a record (resume).

A record is saved atomically (:func:`~drake_osprey.io.atomic.atomic_write`), so a study
killed at any moment leaves every finished record whole; a saved record is reused only when
its format, hash and field types match what a fresh run of the same variation would give.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path

from drake_osprey.io.atomic import atomic_write

__all__ = ["FORMAT_VERSION", "OK", "FAILED", "RunRecord", "StudyResult"]

#: bumped when the content of a run record changes, so old records are not reused (2: the
#: compiled engine's RMS, MSE and J come from its integrals of e and u, not trapezoids; 3: a
#: delay of n samples is n samples, a continuous delay a transport delay, and the Drake
#: path's RMS, MSE and J are integrals too)
FORMAT_VERSION = 3

#: a run record's ``status``
OK = "ok"
FAILED = "failed"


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
        return self.status == OK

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


def load_record(path: Path, digest: str) -> RunRecord | None:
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


def save_record(out: Path | None, record: RunRecord) -> None:
    """Writes ``record`` to ``out/<name>.json`` atomically (nothing when ``out`` is None)."""
    if out is None:
        return
    text = json.dumps(record.to_json(), indent=2, allow_nan=True) + "\n"
    atomic_write(out / f"{record.name}.json", lambda f: f.write(text.encode()))
