"""The linear vs 6-DOF comparison: its measures on a short run, and the docs page quotes
the tables its command wrote."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drake_osprey.loop.sixdof import SHIPPED_SCENARIO, trim_of
from drake_osprey.studies.aircraft.comparison import CASES, comparison_markdown, run_case

DOCS = Path(__file__).resolve().parents[1] / "docs" / "aircraft"


def test_measures_of_a_linearized_run():
    row = run_case(SHIPPED_SCENARIO, "a_linearized", "robust_optimal", final_time=6.0)
    result = row.result
    assert row.failure is None and row.end_time == pytest.approx(6.0)
    u = result.u  # the linear model's inputs are deviations from trim already
    for i, name in enumerate(result.input_names):
        assert row.peak_input[name] == pytest.approx(np.max(np.abs(u[:, i])))
        rate = np.abs(np.diff(u[:, i])) / np.diff(result.t)
        assert row.peak_rate[name] == pytest.approx(rate.max())
        assert row.saturated_time[name] == 0.0  # far from the limits of the trim
    trim = trim_of(result.scenario)
    assert trim.inputs[1] + row.peak_input["throttle"] < 1.0
    text = comparison_markdown([row], {})
    assert "| a_linearized | robust_optimal | yes |" in text


def test_docs_page_quotes_the_command_output():
    generated = (DOCS / "comparison" / "comparison.md").read_text(encoding="utf-8")
    page = (DOCS / "comparison.md").read_text(encoding="utf-8")
    assert generated.strip() in page
    for case in CASES:
        assert f"| {case} | robust_optimal |" in generated
    assert (DOCS / "comparison" / "outputs.png").is_file()


def test_output_folder_refuses_foreign_files(tmp_path):
    from drake_osprey.studies.aircraft.comparison import check_comparison_dir

    assert check_comparison_dir(tmp_path / "new") == tmp_path / "new"
    (tmp_path / "old").mkdir()
    (tmp_path / "old" / "comparison.md").write_text("previous")
    assert check_comparison_dir(tmp_path / "old") == tmp_path / "old"
    (tmp_path / "old" / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match="holds 'notes.txt'"):
        check_comparison_dir(tmp_path / "old")
    (tmp_path / "link").symlink_to(tmp_path / "new_target")
    with pytest.raises(ValueError, match="is not a folder"):
        check_comparison_dir(tmp_path / "link")
