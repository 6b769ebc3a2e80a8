"""SimulationResult by signal name, as tables, and resampled on a uniform grid."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from drake_osprey.io.files import write_run
from drake_osprey.result_access import uniform_times
from drake_osprey.simulation import simulate


def test_names_select_the_rows_of_C(paper_result):
    model = paper_result.scenario.model
    for i, name in enumerate(model.output_names):
        np.testing.assert_array_equal(paper_result[name], paper_result.y[:, i])
        np.testing.assert_array_equal(paper_result[f"{name}_ref"], paper_result.y_m[:, i])
        # e = y - y_m (eq. 5), up to the rounding of the subtraction
        np.testing.assert_allclose(
            paper_result[f"e_{name}"],
            paper_result[name] - paper_result[f"{name}_ref"],
            rtol=0,
            atol=1e-12,
        )
    for j, name in enumerate(model.input_names):
        np.testing.assert_array_equal(paper_result[f"u_{name}"], paper_result.u[:, j])
    np.testing.assert_array_equal(paper_result["t"], paper_result.t)
    assert "pitch_rate" in paper_result and "pitch" not in paper_result


def test_unknown_name_lists_the_names(paper_result):
    with pytest.raises(KeyError, match="'pitch'.*pitch_rate, velocity"):
        paper_result["pitch"]


def test_names_and_values_are_those_of_the_csv(paper_result, tmp_path):
    write_run(paper_result, tmp_path, figures=False)
    with open(tmp_path / "trajectory.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    assert tuple(header) == paper_result.signal_names
    for k, name in enumerate(header):
        # the CSV holds 10 significant digits
        np.testing.assert_allclose(data[:, k], paper_result[name], rtol=1e-9, atol=1e-300)
    # summary.json's per-output entries use the same names (the outputs' columns)
    summary = json.loads((tmp_path / "summary.json").read_text())
    outputs = list(paper_result.output_names)
    assert outputs == list(header[1 : 1 + len(outputs)])
    for key in ("rms_error", "max_steady_state_error"):
        assert list(summary[key]) == outputs, key


def test_structured_array(paper_result):
    table = paper_result.to_structured_array()
    assert table.dtype.names == paper_result.signal_names
    assert table.shape == paper_result.t.shape
    np.testing.assert_array_equal(table["yaw_rate"], paper_result.y[:, 3])
    np.testing.assert_array_equal(table["u_star_thrust"], paper_result.u_star[:, 1])


def test_to_dataframe(paper_result):
    pd = pytest.importorskip("pandas")
    frame = paper_result.to_dataframe()
    assert isinstance(frame, pd.DataFrame)
    assert tuple(frame.columns) == paper_result.signal_names
    np.testing.assert_array_equal(frame["roll_rate"].to_numpy(), paper_result.y[:, 2])


def test_uniform_times():
    grid = uniform_times(0.0, 1.0, 0.1)
    assert grid.size == 11 and grid[-1] == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(np.diff(grid), 0.1, rtol=0, atol=1e-12)
    assert uniform_times(0.0, 0.95, 0.1)[-1] == pytest.approx(0.9, abs=1e-12)
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="^sample_period: must be a positive"):
            uniform_times(0.0, 1.0, bad)


@pytest.fixture(scope="module")
def short_runs():
    """The paper scenario over 5 s as run by default, and with steps of at most 1 ms."""
    from drake_osprey.scenario import paper_scenario

    base = paper_scenario().replace(final_time=5.0)
    return simulate(base), simulate(base.with_simulator(max_step_size=1e-3))


def test_resample_is_within_the_linear_interpolation_bound(short_runs):
    coarse, fine = short_runs
    period = 0.01
    uniform = coarse.resample(period)
    np.testing.assert_allclose(np.diff(uniform.t), period, rtol=0, atol=1e-12)
    assert uniform.t[0] == coarse.t[0] and uniform.t[-1] == pytest.approx(5.0, abs=1e-9)
    assert uniform.extras["sample_period"] == period
    assert uniform.steps == coarse.steps  # the integrator's statistics are kept
    h = float(np.max(np.diff(coarse.t)))
    assert h > 5 * 1e-3, "the default run should take much larger steps than the fine run"
    assert np.max(np.diff(fine.t)) <= 1e-3 + 1e-9
    for name in ("pitch_rate", "velocity", "e_roll_rate", "u_thrust", "w_hat_yaw_rate"):
        truth_at_nodes = np.interp(coarse.t, fine.t, fine[name])
        node_error = np.max(np.abs(coarse[name] - truth_at_nodes))
        # max |f''| from the fine run's second differences
        tf, yf = fine.t, fine[name]
        keep = np.diff(tf) > 1e-6
        tf, yf = tf[np.r_[keep, True]], yf[np.r_[keep, True]]
        slopes = np.diff(yf) / np.diff(tf)
        curvature = np.max(np.abs(np.diff(slopes) / (0.5 * (tf[2:] - tf[:-2]))))
        bound = node_error + h**2 / 8 * curvature + (1e-3) ** 2 / 8 * curvature
        truth = np.interp(uniform.t, fine.t, fine[name])
        error = np.max(np.abs(uniform[name] - truth))
        assert error <= 1.05 * bound + 1e-12, (name, error, bound)


def test_resample_evaluates_the_reference_command_exactly(short_runs):
    coarse, _ = short_runs
    uniform = coarse.resample(0.01)
    schedule = coarse.scenario.reference_command
    expected = np.array([schedule.evaluate(float(t)) for t in uniform.t])
    np.testing.assert_array_equal(uniform.u_m, expected)
    # the step of channel 1 switches on at t = 2 s (eq. 53)
    assert uniform.u_m[uniform.t < 2.0 - 1e-9, 0].max() == 0.0
    assert uniform.u_m[(uniform.t >= 2.0) & (uniform.t < 4.0), 0].min() == 0.2


def test_sample_period_writes_a_uniform_csv(short_runs, tmp_path):
    coarse, _ = short_runs
    summary = write_run(coarse, tmp_path, figures=False, sample_period=0.05)
    data = np.loadtxt(tmp_path / "trajectory.csv", delimiter=",", skiprows=1)
    assert data.shape[0] == 101
    np.testing.assert_allclose(np.diff(data[:, 0]), 0.05, rtol=0, atol=1e-9)
    assert summary["trajectory_sample_period"] == 0.05
    # the metrics stay those of the integrator's steps
    assert summary["rms_error"] == coarse.rms_error()


@pytest.mark.parametrize("value", ["0", "-0.01", "nan", "inf"])
def test_bad_sample_period_is_refused_before_anything_runs(value, tmp_path, capsys):
    from drake_osprey.cli import main

    out = tmp_path / "out"
    assert main(["simulate", "--out", str(out), "--sample-period", value]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert err[0].startswith("error: --sample-period: must be a positive number of seconds")
    assert not out.exists()


def test_simulate_sample_period_and_paper_style(tmp_path):
    from drake_osprey.cli import main

    args = ["simulate", "--out", str(tmp_path), "--final-time", "6", "--sample-period", "0.1"]
    assert main([*args, "--figure-style", "paper"]) == 0
    data = np.loadtxt(tmp_path / "trajectory.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(data[:, 0], np.arange(61) * 0.1, rtol=0, atol=1e-9)
    assert (tmp_path / "figure_6_control_input.png").stat().st_size > 0
