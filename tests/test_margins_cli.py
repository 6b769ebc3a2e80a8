"""``drake-osprey margins``: writes its table and figures; bad input is one line, exit 2."""

from __future__ import annotations

import subprocess
import sys

import pytest

pytest.importorskip("control")


def _run(args, tmp_path):
    return subprocess.run(
        [sys.executable, "-m", "drake_osprey.cli", "margins", *args],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
    )


@pytest.mark.slow
def test_margins_command_writes_the_table_and_the_figures(tmp_path):
    out = tmp_path / "margins"
    done = _run(["--out", str(out), "--times", "end", "--controllers", "lqr"], tmp_path)
    assert done.returncode == 0, done.stderr
    names = sorted(p.name for p in out.iterdir())
    assert "margins.md" in names and "margins.csv" in names
    assert "bode_lqr_plant_input.png" in names and "nyquist_lqr_plant_output.png" in names
    rows = (out / "margins.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * 5  # header, 4 loops + all, at two break points
    again = _run(["--out", str(out), "--times", "end", "--controllers", "lqr"], tmp_path)
    assert again.returncode == 0, again.stderr  # its own previous study is replaced


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--times", "99"], "--times"),
        (
            ["--controllers", "bogus"],
            "error: --controllers: unknown or gain-adapting controller 'bogus'; known: "
            "robust_optimal, robust, analytic, lqr\n",
        ),
        (["--set", "controller.sign=exact"], "controller.sign"),
    ],
)
def test_margins_command_refuses_bad_input_in_one_line(tmp_path, args, message):
    done = _run(["--out", str(tmp_path / "m"), *args], tmp_path)
    assert done.returncode == 2
    assert message in done.stderr and len(done.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "m").exists()


def test_margins_command_refuses_a_folder_of_other_files(tmp_path):
    (tmp_path / "m").mkdir()
    (tmp_path / "m" / "notes.txt").write_text("mine")
    done = _run(["--out", str(tmp_path / "m")], tmp_path)
    assert done.returncode == 2 and "notes.txt" in done.stderr
