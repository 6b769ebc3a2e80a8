"""Progress (drake_osprey.studies.progress): a tqdm bar, plain lines, or nothing."""

from __future__ import annotations

import io
import re
import time

from drake_osprey.studies.progress import ProgressBar, format_duration
from drake_osprey.studies.runner import ProgressBar as RunnerProgressBar


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_runner_uses_this_progress_bar():
    assert RunnerProgressBar is ProgressBar


def test_plain_line_per_item_when_not_a_terminal():
    stream = io.StringIO()
    bar = ProgressBar(3, label="runs", stream=stream)
    assert bar.mode == "lines"
    bar.update(True, "mc_000")
    bar.update(False, "mc_001")
    bar.set_best(0.25, "J")
    bar.update(True, "mc_002")
    lines = stream.getvalue().splitlines()
    assert len(lines) == 3
    assert lines[0].startswith("runs 1/3 mc_000: ok; elapsed 00:0")
    assert "runs 2/3 mc_001: FAILED" in lines[1] and "1 failed" in lines[1]
    assert re.search(r"[\d.]+ runs/s, ETA \d\d:\d\d", lines[0])
    assert lines[2].endswith("1 failed, best J 0.25")
    assert "\r" not in stream.getvalue()


def test_nothing_when_disabled():
    for stream in (io.StringIO(), Terminal()):
        bar = ProgressBar(3, stream=stream, enabled=False)
        for _ in range(3):
            bar.update()
        assert stream.getvalue() == "" and bar.done == 3


def test_bar_on_a_terminal_shows_rate_eta_and_ticks():
    stream = Terminal()
    bar = ProgressBar(4, label="runs", stream=stream, refresh_s=0.05)
    assert bar.mode == "bar"
    bar.update(True, "a")
    bar.set_best(1.5, "J")
    text = stream.getvalue()
    assert "1/4" in text and "run/s" in text and "<" in text  # tqdm's [elapsed<ETA, rate]
    assert "best J 1.5" in text
    # the clock moves between finished items (refreshed by the bar's thread)
    before = stream.getvalue()
    deadline = time.monotonic() + 20.0
    while stream.getvalue() == before and time.monotonic() < deadline:
        time.sleep(0.05)
    assert stream.getvalue() != before
    for _ in range(3):
        bar.update()
    assert "4/4" in stream.getvalue()
    assert bar._thread is None  # closed with the last item


def test_format_duration():
    assert format_duration(0) == "00:00"
    assert format_duration(61.4) == "01:01"
    assert format_duration(3725) == "1:02:05"
