"""Progress of a batch of runs, built on tqdm.

On a terminal, a tqdm bar with elapsed time, rate and ETA that keeps ticking while a run is
in progress (refreshed every ``refresh_s`` seconds by a small daemon thread, not only when a
run finishes; the thread starts at the first finished item, so a process pool created
after the bar still forks from a single-threaded process), plus the number of failed runs
and, where a search runs, the best value so far. Not on a terminal (a log file, CI), one
plain line per finished run. Disabled (``enabled=False``, the command line's ``--quiet``),
nothing at all.

A command that runs several batches (the robustness study: the nominal runs, each
bisection level, the maps) shows one display for the whole command:
:func:`command_progress` opens it with the planned number of runs (an upper bound; the
ETA is that of the plan), every :func:`~drake_osprey.studies.runner.run_study` inside it
reports into it, and :func:`announce` names each stage on it (the batch's label, the
engine's compilation, the report), so no stage runs silently.

tqdm was chosen over rich: it is small, has no dependencies of its own, writes to any
stream, and is what most scientific Python packages already pull in.
"""

from __future__ import annotations

import contextlib
import sys
import threading
import time

__all__ = ["ProgressBar", "active_progress", "announce", "command_progress", "format_duration"]

#: the command-wide displays open now (innermost last)
_ACTIVE: list = []


def format_duration(seconds: float) -> str:
    """A duration as ``M:SS`` (or ``H:MM:SS``), as tqdm writes it; ``seconds`` in s."""
    seconds = max(0, int(round(seconds)))
    hours, rest = divmod(seconds, 3600)
    minutes, secs = divmod(rest, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}" if hours else f"{minutes:02d}:{secs:02d}"


class ProgressBar:
    """Progress of ``total`` items on ``stream`` (default stderr).

    ``enabled``: None picks the mode from the stream (a tqdm bar on a terminal, plain lines
    otherwise), True forces output (a bar on a terminal, plain lines otherwise), False
    prints nothing. ``update(ok, name=None)`` is called once per finished item;
    ``set_best(value, what)`` shows the best value so far; ``close()`` ends the bar (also
    called when the last item finishes). Also a context manager.
    """

    def __init__(
        self,
        total: int,
        label: str = "runs",
        stream=None,
        enabled: bool | None = None,
        *,
        refresh_s: float = 0.5,
        shared: bool = False,
    ):
        self.total = int(total)
        self.label = label
        self.shared = shared  # a command's display: grows, closed by its owner only
        self.stage = ""
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", None)
        tty = bool(isatty and isatty())
        if enabled is False or (self.total <= 0 and not shared):
            self.mode = "off"
        elif tty:
            self.mode = "bar" if self.total > 1 or enabled else "off"
        else:
            self.mode = "lines"
        self.enabled = self.mode != "off"
        self.done = 0
        self.failed = 0
        self.best: tuple[str, float] | None = None
        self.start = time.perf_counter()
        self._bar = None
        self._stop = threading.Event()
        self._thread = None
        self._lock = threading.Lock()
        if self.mode == "bar":
            from tqdm import tqdm

            self._bar = tqdm(
                total=self.total,
                desc=label,
                file=self.stream,
                unit="run",
                dynamic_ncols=True,
                leave=True,
            )
        self._refresh_s = refresh_s

    def _start_ticking(self) -> None:
        if self._bar is not None and self._thread is None and self._refresh_s > 0:
            if not self._stop.is_set():
                self._thread = threading.Thread(
                    target=self._tick, args=(self._refresh_s,), daemon=True, name="progress"
                )
                self._thread.start()

    def _tick(self, period: float) -> None:
        while not self._stop.wait(period):
            with self._lock:
                if self._bar is not None:
                    self._bar.refresh()

    def _postfix(self) -> str:
        parts = []
        if self.failed:
            parts.append(f"{self.failed} failed")
        if self.best is not None:
            parts.append(f"best {self.best[0]} {self.best[1]:.6g}")
        return ", ".join(parts)

    def set_stage(self, stage: str) -> None:
        """Names what the command does now (``label: stage``); in plain-lines mode one line
        per new stage."""
        if stage == self.stage:
            return
        self.stage = stage
        if self.mode == "bar":
            with self._lock:
                self._bar.set_description_str(f"{self.label}: {stage}", refresh=True)
            self._start_ticking()
        elif self.mode == "lines":
            elapsed = format_duration(time.perf_counter() - self.start)
            self.stream.write(f"{self.label}: {stage} (elapsed {elapsed})\n")
            self.stream.flush()

    def expect(self, more: int) -> None:
        """Makes room for ``more`` items beyond those done (a plan that was too small)."""
        needed = self.done + int(more)
        if needed > self.total:
            self.total = needed
            with self._lock:
                if self._bar is not None:
                    self._bar.total = needed
                    self._bar.refresh()

    def set_best(self, value: float, what: str = "") -> None:
        """Shows ``what value`` as the best so far (a search's objective, its own unit)."""
        self.best = (what, float(value))
        with self._lock:
            if self._bar is not None:
                self._bar.set_postfix_str(self._postfix(), refresh=True)

    def update(self, ok: bool = True, name: str | None = None) -> None:
        """One more item finished (``ok`` False counts it as failed)."""
        self.done += 1
        self.failed += 0 if ok else 1
        if self.mode == "bar":
            with self._lock:
                self._bar.set_postfix_str(self._postfix(), refresh=False)
                self._bar.update(1)
            self._start_ticking()
        elif self.mode == "lines":
            elapsed = time.perf_counter() - self.start
            rate = self.done / elapsed if elapsed > 0 else float("inf")
            remaining = (self.total - self.done) / rate if rate > 0 else 0.0
            what = f" {name}" if name else ""
            unit = "runs" if self.shared else self.label
            status = "ok" if ok else "FAILED"
            extra = self._postfix()
            self.stream.write(
                f"{self.label} {self.done}/{self.total}{what}: {status}; "
                f"elapsed {format_duration(elapsed)}, {rate:.2f} {unit}/s, "
                f"ETA {format_duration(remaining)}{', ' + extra if extra else ''}\n"
            )
            self.stream.flush()
        if self.done >= self.total and not self.shared:
            self.close()

    def close(self) -> None:
        """Stops the refresh thread and closes the bar (idempotent); a command's display
        ends at what was done (the plan was an upper bound)."""
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=2.0)
            self._thread = None
        with self._lock:
            if self._bar is not None:
                if self.shared:
                    self._bar.total = self.done
                    self._bar.refresh()
                self._bar.close()
                self._bar = None

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


@contextlib.contextmanager
def command_progress(label: str, planned: int, enabled: bool | None = None, stream=None):
    """One display for a whole command: ``planned`` runs (an upper bound) under ``label``;
    every run_study inside reports into it. ``enabled`` as for :class:`ProgressBar`."""
    bar = ProgressBar(planned, label=label, stream=stream, enabled=enabled, shared=True)
    _ACTIVE.append(bar)
    try:
        yield bar
    finally:
        _ACTIVE.remove(bar)
        bar.close()


def active_progress() -> ProgressBar | None:
    """The display of the command running now (:func:`command_progress`), or None."""
    return _ACTIVE[-1] if _ACTIVE else None


def announce(stage: str) -> None:
    """Names the current stage on the command's display (nothing without one)."""
    bar = active_progress()
    if bar is not None:
        bar.set_stage(stage)
