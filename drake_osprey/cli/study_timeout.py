"""The overall wall-clock limit of a study command (``robustness``, ``tune``,
``self-tune``): ``--timeout SECONDS``.

When it is reached, :class:`StudyTimeout` (a ``KeyboardInterrupt``, so the study stops as
on Ctrl-C: its worker processes killed, every finished run's record already saved) is
raised in the main thread; the command then prints one line and exits 1. Rerunning the
same command resumes from the saved records.
"""

from __future__ import annotations

import math
import signal
import sys
from contextlib import contextmanager

__all__ = [
    "MAX_STUDY_TIMEOUT",
    "StudyTimeout",
    "add_study_timeout_flag",
    "check_timeout",
    "study_deadline",
    "timed_out",
]


class StudyTimeout(KeyboardInterrupt):
    """The study's ``--timeout`` was reached (raised by :func:`study_deadline`)."""


def add_study_timeout_flag(p) -> None:
    """Adds ``--timeout SECONDS`` (the whole study's wall-clock limit) to the parser ``p``."""
    p.add_argument(
        "--timeout",
        type=float,
        default=None,
        metavar="SECONDS",
        dest="study_timeout",  # not the scenario's per-run wall_clock_limit
        help="wall-clock limit of the whole study (default: none); when reached the study "
        "stops, keeps the records of its finished runs (rerun to resume) and exits 1",
    )


#: the longest ``--timeout`` (s, about 3 years): the interval timer takes no more
MAX_STUDY_TIMEOUT = 1e8


def check_timeout(seconds) -> None:
    """One-line ValueError unless ``seconds`` (s) is None or a positive finite number of at
    most :data:`MAX_STUDY_TIMEOUT`."""
    if seconds is not None and not (math.isfinite(seconds) and seconds > 0):
        raise ValueError(f"--timeout: must be a positive number of seconds, got {seconds}")
    if seconds is not None and seconds > MAX_STUDY_TIMEOUT:
        raise ValueError(
            f"--timeout: must be at most {MAX_STUDY_TIMEOUT:g} s (about 3 years), got {seconds:g}"
        )


@contextmanager
def study_deadline(seconds: float | None):
    """Raises :class:`StudyTimeout` in the main thread ``seconds`` (s) after entering (no
    limit for None or where there is no SIGALRM)."""
    if seconds is None or not hasattr(signal, "setitimer"):
        yield
        return

    def expire(signum, frame):
        raise StudyTimeout(seconds)

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, float(seconds))
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)


def timed_out(seconds: float, out) -> int:
    """Prints the one-line message of a study stopped by its ``--timeout`` of ``seconds``
    (s), whose finished runs' records are kept in ``out``; returns 1."""
    print(
        f"error: --timeout of {seconds:g} s reached: the study stopped; the records of its "
        f"finished runs are kept in {out} (rerun the same command to resume)",
        file=sys.stderr,
    )
    return 1
