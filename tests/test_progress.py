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


def test_a_study_has_one_display_with_the_plans_total(tmp_path, capsys):
    """The robustness study (several batches) shows one display: every run line counts
    against the same planned total, each stage is named, and the plan bounds the runs."""
    import dataclasses

    from drake_osprey.studies.robustness import QUICK, run_robustness
    from drake_osprey.studies.robustness.study import planned_runs

    p = dataclasses.replace(
        QUICK,
        controllers=("robust_optimal",),
        imperfections=("gust_factor",),
        iterations=1,
        draws=1,
        maps=(),
    )
    # 1 nominal run, the sweep's 2 ends and 1 bisection level, 1 draw each
    assert planned_runs(p) == 1 + (2 + 1) * 1
    result = run_robustness(tmp_path, p, max_workers=1, progress=True, figures=False)
    lines = capsys.readouterr().err.splitlines()
    runs = [re.match(r"^robustness (\d+)/(\d+) \S+: ok; ", line) for line in lines]
    runs = [m for m in runs if m]
    assert [int(m.group(1)) for m in runs] == list(range(1, len(result["records"]) + 1))
    assert {int(m.group(2)) for m in runs} == {planned_runs(p)}
    stages = [line.split(" (elapsed")[0] for line in lines if line.startswith("robustness: ")]
    assert stages[0] == "robustness: nominal runs"
    assert "robustness: bisection step 1 of 2" in stages
    assert stages[-1] == "robustness: writing the envelope, the report and the figures"
    assert len(runs) + len(stages) == len(
        [line for line in lines if line.startswith("robustness")]
    )


def test_a_shared_display_grows_past_its_plan_and_ends_at_what_was_done():
    from drake_osprey.studies.progress import active_progress, announce, command_progress

    stream = io.StringIO()
    with command_progress("study", 2, enabled=True, stream=stream) as bar:
        assert active_progress() is bar
        announce("first batch")
        bar.update(True, "a")
        bar.expect(2)  # a batch of two more than planned
        bar.update(True, "b")
        bar.update(True, "c")
        announce("first batch")  # the same stage again: no new line
    assert active_progress() is None
    assert stream.getvalue().splitlines()[0].startswith("study: first batch (elapsed ")
    totals = re.findall(r"^study \d+/(\d+) ", stream.getvalue(), re.M)
    assert totals == ["2", "3", "3"]


def test_self_tune_shows_one_display_of_its_runs(paper, capsys):
    import dataclasses

    from drake_osprey.scenario.tuning import SelfTuningParameters
    from drake_osprey.studies.tuning.self_tune import self_tune

    window = SelfTuningParameters(convergence_window=1.0)  # within the 2 s run
    short = paper.replace(
        final_time=2.0, controller=dataclasses.replace(paper.controller, self_tuning=window)
    )
    result = self_tune(short, max_episodes=1, progress=True)
    lines = capsys.readouterr().err.splitlines()
    runs = re.findall(r"^self-tune (\d+)/(\d+) (.+): ok; ", "\n".join(lines), re.M)
    assert [(int(k), int(n)) for k, n, _ in runs] == [(1, 3), (2, 3), (3, 3)]
    assert [name for _, _, name in runs] == ["episode 1", "frozen gains", "eq. (54)'s gains"]
    assert lines[0].startswith("self-tune: episode 1 of at most 1: adapting the gains")
    assert len(result.episodes) == 1
