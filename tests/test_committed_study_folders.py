"""The committed study folders are their commands' own: a rerun into them is accepted.

A study folder that holds a file its command did not write is refused before anything
runs (``drake_osprey.io.study_folder``); scripts that read a study's records live in
``benchmarks/``, not beside them.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from drake_osprey.io.study_folder import open_study

DOCS = Path(__file__).resolve().parents[1] / "docs"


@pytest.mark.parametrize(
    "folder, command",
    [("robustness", "robustness"), ("tuning/paper_unconstrained", "tune")],
)
def test_committed_study_folder_is_accepted_by_its_command(tmp_path, folder, command):
    copy = tmp_path / "study"
    shutil.copytree(DOCS / folder, copy)
    open_study(copy, command)  # raises ValueError naming any foreign file


def test_a_foreign_script_in_the_robustness_folder_is_refused(tmp_path):
    copy = tmp_path / "study"
    shutil.copytree(DOCS / "robustness", copy)
    (copy / "lqr_limits.py").write_text("print()\n")
    with pytest.raises(ValueError, match=r"did not write: lqr_limits\.py"):
        open_study(copy, "robustness")
