"""A study folder is one command's (:mod:`drake_osprey.io.study_folder`): foreign, changed
and non-regular files refused before anything runs, own records resumed, stale outputs
removed."""

from __future__ import annotations

import json
import os

import pytest

from drake_osprey.io.study_folder import MANIFEST, open_study


def test_a_users_file_in_the_folder_is_refused_and_kept(tmp_path):
    out = tmp_path / "study"
    out.mkdir()
    (out / "report.md").write_text("my notes")
    (out / "notes.txt").write_text("mine")
    with pytest.raises(ValueError) as info:
        open_study(out, "robustness")
    assert str(info.value) == (
        f"--out {out}: holds files drake-osprey robustness did not write: notes.txt, "
        "report.md; use a new folder (nothing was changed)"
    )
    assert (out / "report.md").read_text() == "my notes"
    assert sorted(os.listdir(out)) == ["notes.txt", "report.md"]


def test_a_non_regular_output_target_is_refused_up_front(tmp_path):
    out = tmp_path / "study"
    out.mkdir()
    os.mkfifo(out / "report.md")
    os.symlink(tmp_path / "elsewhere.md", out / "envelope.md")
    with pytest.raises(ValueError) as info:
        open_study(out, "robustness")
    message = str(info.value)
    assert "envelope.md (a symbolic link)" in message and "report.md (a FIFO)" in message


def test_own_outputs_are_republished_and_stale_ones_removed(tmp_path):
    out = tmp_path / "study"
    first = open_study(out, "robustness")
    (out / "runs").mkdir()
    (out / "runs" / "a.json").write_text("{}")
    for name in ("report.md", "curves_noise.png", "curves_saturation.png"):
        (out / name).write_text(name)
    assert first.publish() == []
    manifest = json.loads((out / MANIFEST).read_text())
    assert manifest["complete"] and sorted(manifest["files"]) == [
        "curves_noise.png",
        "curves_saturation.png",
        "report.md",
    ]
    # a smaller rerun: resumed, writes the report and one figure; the other figure goes
    second = open_study(out, "robustness")
    (out / "report.md").write_text("new report")
    os.replace(_written(tmp_path, "curves_noise.png"), out / "curves_noise.png")
    assert second.publish() == ["curves_saturation.png"]
    assert sorted(os.listdir(out)) == [MANIFEST, "curves_noise.png", "report.md", "runs"]
    assert (out / "runs" / "a.json").exists()


def _written(tmp_path, name):
    path = tmp_path / f"new_{name}"
    path.write_text("new")
    return path


def test_an_output_changed_after_the_study_is_refused(tmp_path):
    out = tmp_path / "study"
    folder = open_study(out, "tune")
    (out / "tuning.md").write_text("written by tune")
    folder.publish()
    (out / "tuning.md").write_text("edited by hand")
    with pytest.raises(
        ValueError, match=r"tuning\.md \(changed since drake-osprey tune wrote it\)"
    ):
        open_study(out, "tune")


def test_another_commands_folder_is_refused(tmp_path):
    out = tmp_path / "study"
    open_study(out, "tune").publish()
    with pytest.raises(ValueError) as info:
        open_study(out, "robustness")
    assert str(info.value) == (
        f"--out {out}: holds the outputs of drake-osprey tune, not of drake-osprey "
        "robustness; use another folder"
    )


def test_a_foreign_file_among_the_records_is_refused(tmp_path):
    out = tmp_path / "study"
    open_study(out, "robustness").publish()
    (out / "runs").mkdir()
    (out / "runs" / "r.json").write_text("{}")
    (out / "runs" / "script.py").write_text("")
    with pytest.raises(ValueError, match=r"runs/script\.py"):
        open_study(out, "robustness")


def test_the_cli_refuses_a_users_folder_before_the_study_runs(tmp_path, capsys):
    from drake_osprey.cli import main

    out = tmp_path / "study"
    out.mkdir()
    (out / "tuning.md").write_text("mine")
    code = main(["self-tune", "--out", str(out)])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: --out {out}: holds files ")
    assert os.listdir(out) == ["tuning.md"]


def test_out_naming_a_file_says_it_is_a_file(tmp_path, capsys):
    from drake_osprey.cli import main

    target = tmp_path / "f"
    target.write_text("")
    assert main(["simulate", "--out", str(target)]) == 2
    assert capsys.readouterr().err == f"error: --out {target}: is a file, not a folder\n"


def test_a_tune_folder_from_before_manifests_is_resumed(tmp_path):
    out = tmp_path / "old"
    out.mkdir()
    for name in ("tuning.json", "tuning.md", "objective_history.png"):
        (out / name).write_text(name)
    folder = open_study(out, "tune")
    (out / "tuning.md").write_text("again")
    os.replace(_written(tmp_path, "tuning.json"), out / "tuning.json")
    assert folder.publish() == ["objective_history.png"]
    # without the summary file, the same names may be the user's: refused
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "tuning.md").write_text("my notes")
    with pytest.raises(ValueError, match=r"did not write: tuning\.md;"):
        open_study(mine, "tune")
