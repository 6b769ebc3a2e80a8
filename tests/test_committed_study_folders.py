"""The committed study folders are their commands' own: a rerun into them is accepted.

A study folder that holds a file its command did not write is refused before anything
runs (``drake_osprey.io.study_folder``); scripts that read a study's records live in
``benchmarks/``, not beside them.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from drake_osprey.io.study_folder import open_study

DOCS = Path(__file__).resolve().parents[1] / "docs"


def _committed_study_folders() -> list:
    """(folder under docs/, command) of every committed study folder: docs/robustness and
    each folder of docs/tuning (a self-tune study's holds self_tuning.json)."""
    folders = [("robustness", "robustness")]
    for path in sorted(p for p in (DOCS / "tuning").iterdir() if p.is_dir()):
        command = "self-tune" if (path / "self_tuning.json").exists() else "tune"
        folders.append((f"tuning/{path.name}", command))
    return folders


def test_every_tuning_folder_is_a_study_folder():
    folders = dict(_committed_study_folders())
    assert folders["tuning/sample_rate_200"] == "tune"
    assert folders["tuning/self_tune"] == "self-tune"
    assert len(folders) >= 6


@pytest.mark.parametrize("folder, command", _committed_study_folders())
def test_committed_study_folder_is_accepted_by_its_command(tmp_path, folder, command):
    copy = tmp_path / "study"
    shutil.copytree(DOCS / folder, copy)
    open_study(copy, command)  # raises ValueError naming any foreign file


@pytest.mark.parametrize(
    "folder, command, script",
    [
        ("robustness", "robustness", "lqr_limits.py"),
        ("tuning/sample_rate_200", "tune", "stability_edge.py"),
    ],
)
def test_a_foreign_script_in_a_study_folder_is_refused(tmp_path, folder, command, script):
    copy = tmp_path / "study"
    shutil.copytree(DOCS / folder, copy)
    (copy / script).write_text("print()\n")
    with pytest.raises(ValueError, match=f"did not write: {re.escape(script)}"):
        open_study(copy, command)
