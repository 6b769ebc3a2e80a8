"""drake-osprey reproduce: the paper's trends on our numbers, files, determinism."""

from __future__ import annotations

import csv
import math
import re

import numpy as np
import pytest

from drake_osprey.cli import main
from drake_osprey.scenario import paper_scenario
from drake_osprey.studies.reproduce import (
    MonteCarloParameters,
    ReproductionParameters,
    load_parameters,
    monte_carlo_initial_states,
    paper_tables,
    reproduce,
    write_docs_copy,
)


@pytest.fixture(scope="module")
def full(tmp_path_factory):
    """One full reproduction (default parameters, 20 s runs), shared by the tests."""
    out = tmp_path_factory.mktemp("reproduction")
    return reproduce(out, max_workers=2, progress=False)


def _csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows


def _records(full, prefix):
    return [r for r in full.study.records if r.name.startswith(prefix)]


def test_every_run_succeeds(full):
    assert not full.study.failed
    # Monte Carlo, 6 (Q, R) pairs, the exact-signum run, robust
    assert len(full.study.records) == 5 + 6 + 1 + 1


def test_every_monte_carlo_run_tracks(full):
    mc = _records(full, "monte_carlo_")
    assert len(mc) == 5
    for record in mc:
        assert max(record.metrics["max_steady_state_error"].values()) < 1e-3
    assert full.trends["every_run_tracks"]


def test_J_with_u_grows_with_R_for_R_at_least_one(full):
    rows = _csv(full.out_dir / "tables" / "table_3.csv")
    by_R = sorted((float(r["R"].split()[0]), float(r["ours J (u)"])) for r in rows)
    large = [J for R, J in by_R if R >= 1.0]
    assert len(large) == 3
    assert all(a < b for a, b in zip(large, large[1:]))


def test_J_with_u_bar_is_twice_the_error_term(full):
    # Q = R^-1 and u_bar = -R^-1 e give u_bar^T R u_bar = e^T Q e: J(u_bar) = int e^T Q e.
    for record in _records(full, "weights_"):
        m = record.metrics
        assert m["J_u_bar"] == pytest.approx(2.0 * m["J_error_term"], rel=1e-9)
        assert m["J_u"] == pytest.approx(m["J_error_term"] + m["J_effort_term"], rel=1e-9)


def test_optimal_mse_below_robust_and_decreasing_with_Q(full):
    rows = _csv(full.out_dir / "tables" / "table_4.csv")
    assert rows[0]["controller"] == "robust"
    robust = float(rows[0]["ours MSE"])
    optimal = [(float(r["Q"].split()[0]), float(r["ours MSE"])) for r in rows[1:]]
    assert [q for q, _ in optimal] == [10.0, 100.0, 1000.0]
    assert all(mse < robust for _, mse in optimal)
    assert all(a[1] > b[1] for a, b in zip(optimal, optimal[1:]))


def test_table_columns_and_ratios(full):
    tables = paper_tables()
    rows = _csv(full.out_dir / "tables" / "table_1.csv")
    assert [r["output"] for r in rows] == [r.label for r in tables.table_1.rows]
    for row, paper in zip(rows, tables.table_1.rows):
        assert float(row["paper"]) == paper.value
        assert float(row["ratio ours/paper"]) == pytest.approx(
            float(row["ours"]) / paper.value, rel=1e-12
        )
    # Table 2 "ours" is the mean over the five runs of each run's RMS error
    mc = _records(full, "monte_carlo_")
    for row, paper in zip(_csv(full.out_dir / "tables" / "table_2.csv"), tables.table_2.rows):
        mean = np.mean([r.metrics["rms_error"][paper.output] for r in mc])
        assert float(row["ours"]) == pytest.approx(mean, rel=1e-12)


def test_paper_ratios_of_table_3(full):
    # the brief's ratios 98.7, 9.87, 1, 0.230, 1.32 follow from the data file's J values
    rows = _csv(full.out_dir / "tables" / "table_3_normalized.csv")
    paper = [float(r["paper J/J(I)"]) for r in rows]
    assert paper == pytest.approx([98.7, 9.87, 1.0, 0.230, 1.32], rel=3e-3)
    unit = next(r for r in _csv(full.out_dir / "tables" / "table_3.csv") if r["R"] == "1 I")
    for row, raw in zip(rows, _csv(full.out_dir / "tables" / "table_3.csv")):
        assert float(row["ours J/J(I) (u)"]) == pytest.approx(
            float(raw["ours J (u)"]) / float(unit["ours J (u)"]), rel=1e-12
        )


def test_report_gathers_figures_tables_assumptions_and_wall_time(full):
    text = full.report.read_text()
    for heading in ("## Table 1", "## Table 2", "## Table 3", "## Table 4", "## Assumptions"):
        assert heading in text
    assert "## Where and why our numbers differ" in text
    links = re.findall(r"\]\(([^)]+)\)", text)
    figures = [link for link in links if link.endswith(".png")]
    assert len(figures) == 6
    for link in links:
        assert (full.out_dir / link).is_file(), link
    assert re.search(r"Wall time of `drake-osprey reproduce`: \*\*[0-9.]+ s\*\*", text)
    assert "seed = 1" in text and "last 5 s" in text
    assert "n/a" not in text


def test_docs_copy_rewrites_links(full, tmp_path):
    target = write_docs_copy(full.out_dir, tmp_path / "docs" / "reproduction.md")
    text = target.read_text()
    links = re.findall(r"\]\(([^)]+)\)", text)
    assert links and all(link.startswith("reproduction/") for link in links)
    for link in links:
        assert (target.parent / link).is_file(), link


def test_cli_resumes_the_finished_study(full, capsys):
    code = main(["reproduce", "--out", str(full.out_dir), "--no-progress"])
    out = capsys.readouterr().out
    assert code == 0
    assert "wall time:" in out and "every_run_tracks: yes" in out
    assert "13 reused from a previous run" in full.report.read_text()


@pytest.mark.parametrize("style", ["paper", "panels"])
def test_cli_figure_style_reaches_the_paper_run_figures(full, style, monkeypatch, capsys):
    import drake_osprey.io.figures as figures

    drawn = {}
    original = figures.paper_figures

    def spy(result, style="panels"):
        out = original(result, style)
        drawn.update({name: len(fig.axes) for name, fig in out.items()})
        drawn["style"] = style
        return out

    monkeypatch.setattr(figures, "paper_figures", spy)
    code = main(["reproduce", "--out", str(full.out_dir), "--quiet", "--figure-style", style])
    capsys.readouterr()
    assert code == 0
    from drake_osprey.io.figures import PAPER_FIGURES

    m = paper_scenario().model.m
    assert drawn.pop("style") == style
    written = sorted(p.name for p in (full.out_dir / "paper_run").glob("figure_*.png"))
    assert sorted(drawn) == written and len(written) == 6
    for name, axes in drawn.items():  # one axis (paper), one per channel (panels)
        assert axes == (1 if style == "paper" or name in PAPER_FIGURES else m), name
    # the report says which layout its figures have
    from drake_osprey.studies.reproduce.sections import FIGURE_LAYOUTS

    assert FIGURE_LAYOUTS[style] in full.report.read_text()


def test_tables_identical_with_one_and_two_workers(tmp_path):
    params = ReproductionParameters(
        final_time=3.0,
        monte_carlo=MonteCarloParameters(steady_state_window=1.0),
        window_starts=(1.0,),
    )
    one = reproduce(tmp_path / "one", params, max_workers=1, figures=False, progress=False)
    two = reproduce(tmp_path / "two", params, max_workers=2, figures=False, progress=False)
    assert one.tables.keys() == two.tables.keys()
    for key in one.tables:
        a = (one.out_dir / "tables" / f"{key}.csv").read_text()
        b = (two.out_dir / "tables" / f"{key}.csv").read_text()
        assert a == b, key


def test_monte_carlo_draw_is_seeded_per_run_and_bounded():
    x0 = paper_scenario().initial_state
    mc = MonteCarloParameters()
    states = monte_carlo_initial_states(x0, mc)
    assert len(states) == 5 and len(set(states)) == 5
    assert monte_carlo_initial_states(x0, MonteCarloParameters(runs=3)) == states[:3]
    delta = np.array(states) - np.array(x0)
    assert np.all(np.abs(delta) <= np.array(mc.half_widths) + 1e-6)
    other = monte_carlo_initial_states(x0, MonteCarloParameters(seed=2))
    assert other != states


def test_parameters_validate_and_load():
    scenario = paper_scenario()
    with pytest.raises(ValueError, match=r"monte_carlo\.half_widths"):
        ReproductionParameters(monte_carlo=MonteCarloParameters(half_widths=(1.0,))).validate(
            scenario
        )
    with pytest.raises(ValueError, match=r"monte_carlo\.steady_state_window"):
        ReproductionParameters(
            final_time=3.0,
            monte_carlo=MonteCarloParameters(steady_state_window=5.0),
            window_starts=(1.0,),
        ).validate(scenario)
    with pytest.raises(ValueError, match=r"accuracy"):
        ReproductionParameters(accuracy=-1.0).validate(scenario)
    params = load_parameters(data="monte_carlo: {runs: 3, seed: 9}\naccuracy: 1.0e-6\n")
    assert params.monte_carlo.runs == 3 and params.monte_carlo.seed == 9
    assert math.isclose(params.accuracy, 1e-6)
    assert params.monte_carlo.half_widths == MonteCarloParameters().half_widths


def test_cli_bad_parameters_exit_2(tmp_path, capsys):
    bad = tmp_path / "params.yaml"
    bad.write_text("monte_carlo: {runs: 0}\n")
    code = main(["reproduce", "--out", str(tmp_path / "out"), "--params", str(bad)])
    assert code == 2
    assert "monte_carlo.runs" in capsys.readouterr().err


def test_exact_sign_run_agrees_with_boundary_layer(full):
    """The paper's exact signum and the boundary layer give the same RMS errors (1%)."""
    [exact] = [r for r in full.study.records if r.name == "exact_sign"]
    [paper] = [r for r in full.study.records if r.name == "weights_Q1_R1"]
    assert exact.ok and paper.ok
    for name, value in paper.metrics["rms_error"].items():
        assert exact.metrics["rms_error"][name] == pytest.approx(value, rel=1e-2), name
    assert "exact signum (controller.sign = exact" in full.report.read_text()


# Report fidelity: the report's sentences say what its tables hold
def test_table_4_gives_both_error_definitions(full):
    """The sum column equals the sum over outputs of RMS_i^2 (= (1/T) int e_i^2 dt), an
    independent route through the records' RMS errors; the summary counts both ways."""
    rows = _csv(full.out_dir / "tables" / "table_4.csv")
    names = ["robust"] + [f"weights_Q{float(r['Q'].split()[0]):g}_R{float(r['R'].split()[0]):g}"
                          for r in rows[1:]]  # fmt: skip
    sum_larger = 0
    for row, name in zip(rows, names):
        rms = full.study[name].metrics["rms_error"]
        total = sum(v**2 for v in rms.values())
        np.testing.assert_allclose(float(row["ours MSE (sum)"]), total, rtol=1e-3)
        np.testing.assert_allclose(float(row["ours MSE"]), total / len(rms), rtol=1e-3)
        sum_larger += total > float(row["paper MSE"])
    report = full.report.read_text()
    assert f"as their sum, {sum_larger} of {len(rows)} are" in report


def test_table_3_small_R_rows_are_stated_as_not_reproduced(full):
    rows = _csv(full.out_dir / "tables" / "table_3_normalized.csv")
    small = [r for r in rows if float(r["R"].split()[0]) < 1.0]
    assert len(small) == 2
    # the paper's J/J(I) rises again at the smallest R; ours (with u) keeps falling
    paper = [float(r["paper J/J(I)"]) for r in small]
    ours = [float(r["ours J/J(I) (u)"]) for r in small]
    assert paper[1] > paper[0] and ours[1] < ours[0]
    assert "R = 0.1 I and R = 0.01 I are therefore **not reproduced**" in full.report.read_text()


def test_table_1_is_reported_at_a_converged_accuracy(full):
    match = re.search(
        r"Table 1 is computed at integrator accuracy (\S+), where it has converged: the paper "
        r"scenario at accuracy (\S+) changes its max steady-state errors by at most ([0-9.e-]+) %",
        full.report.read_text(),
    )
    assert match is not None
    assert float(match.group(1)) == 1e-8 and float(match.group(2)) == 1e-9
    assert float(match.group(3)) < 5.0
    rows = _csv(full.out_dir / "tables" / "table_1.csv")
    roll = next(r for r in rows if r["output"] == "Roll rate")
    assert float(roll["ours"]) < 2e-7  # not the 1.6e-6 ripple of accuracy 1e-5
