"""Offline tuning: du/dt against finite differences, the search box and the
scoring, `tune --quick` end to end with a resumed re-run, bad inputs."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from drake_osprey.cli import main
from drake_osprey.scenario import load_scenario
from drake_osprey.scenario.tuning import TuningParameters
from drake_osprey.studies.records import RunRecord
from drake_osprey.studies.tuning.gain_search import decode, encode
from drake_osprey.studies.tuning.scoring import score


def test_control_rate_against_finite_differences(paper):
    """The exact du/dt (eq. 23-24 differentiated) against central differences of the
    logged u on a finely stepped run."""
    import dataclasses

    from drake_osprey.simulation import simulate
    from drake_osprey.studies.tuning.runs import control_rate

    metrics = dataclasses.replace(paper.metrics, steady_state_window=0.5)
    s = paper.replace(final_time=1.0, metrics=metrics)
    s = s.with_simulator(max_step_size=1e-3, accuracy=1e-8)
    r = simulate(s)
    u_dot = control_rate(r)
    dt = np.diff(r.t)
    fd = np.diff(r.u, axis=0) / dt[:, None]
    mid = 0.5 * (u_dot[1:] + u_dot[:-1])
    scale = np.max(np.abs(u_dot), axis=0)
    assert np.max(np.abs(fd - mid) / scale) < 0.02


def test_decode_maps_the_unit_box_to_the_bounds_on_a_log_scale(paper):
    p = TuningParameters(K_bounds=(10.0, 1000.0), beta_bounds=(5.0, 5.0))
    lo = decode(np.zeros(3), paper, p).controller
    hi = decode(np.ones(3), paper, p).controller
    mid = decode(np.full(3, 0.5), paper, p).controller
    assert lo.K[1][1] == pytest.approx(10.0) and hi.K[2][2] == pytest.approx(1000.0)
    assert mid.K[0][0] == pytest.approx(100.0)  # geometric mean
    assert lo.beta[3][3] == hi.beta[0][0] == 5.0  # fixed coordinate
    assert hi.boundary_layer_width == pytest.approx(1e-2)
    assert mid.self_tuning is None
    # encode is decode's inverse inside the box
    z = np.array([0.2, 0.7, 0.4])
    np.testing.assert_allclose(encode(decode(z, paper, p), p), z, atol=1e-12)


def _record(ok=True, du=100.0, ss=0.001, ise=0.5, final_time=5.0):
    metrics = {
        "ise": ise,
        "final_time": final_time,
        "rms_error": [0.01] * 4,
        "max_steady_state_error": [ss] * 4,
        "peak_abs_u": [1.0] * 4,
        "peak_abs_du_dt": [du, 1.0, 1.0, 1.0],
    }
    return RunRecord(name="r", hash="h", status="ok" if ok else "failed", metrics=metrics)


def test_score_feasibility_and_violation():
    p = TuningParameters(max_abs_du_dt=200.0, max_steady_state=0.01)
    good = score([_record(), _record(ise=1.5)], p, 5.0)
    assert good.feasible and good.objective == pytest.approx(1.0)
    bad = score([_record(du=300.0), _record(ss=0.02)], p, 5.0)
    assert not bad.feasible
    assert bad.violation == pytest.approx(0.5 + 1.0)
    assert bad.fitness > 10 > good.fitness
    stopped = score([_record(final_time=2.0)], p, 5.0)  # a run that did not finish
    assert stopped.failed_runs == 1 and stopped.objective is None


@pytest.mark.slow
def test_tune_quick_end_to_end_and_resume(tmp_path):
    out = tmp_path / "tune"
    cmd = [
        sys.executable,
        "-m",
        "drake_osprey.cli",
        "tune",
        "--quick",
        "--out",
        str(out),
        "--set",
        "tuning.max_abs_du_dt=400",
        "--workers",
        "2",
    ]
    first = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert first.returncode in (0, 1), first.stderr
    report = json.loads((out / "tuning.json").read_text())
    assert len(report["history"]) == 8
    assert report["held_out"]["draws"] == 2
    text = (out / "tuning.md").read_text()
    assert "eq. (54)" in text and "objective_history.png" in text
    assert (out / "objective_history.png").stat().st_size > 1000
    runs = len(list((out / "evaluations").glob("*.json"))) + len(
        list((out / "validation").glob("*.json"))
    )
    assert runs == (1 + 8) * 2 + 2 * 2
    # the fragment merges into the paper scenario; the full scenario loads
    tuned = load_scenario(str(out / "tuned_scenario.yaml"))
    from pydrake.common.yaml import yaml_load_data

    gains = yaml_load_data(data=(out / "tuned_gains.yaml").read_text())["controller"]
    merged = load_scenario(overrides=[(f"controller.{k}", v) for k, v in gains.items()])
    assert merged.controller.K == tuned.controller.K
    second = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert second.returncode == first.returncode
    again = json.loads((out / "tuning.json").read_text())
    assert again["resumed_runs"] == runs  # every evaluation reused
    assert again["history"] == report["history"]


@pytest.mark.parametrize(
    "override, message",
    [
        (
            [
                "tuning.K_bounds=[3,3]",
                "tuning.beta_bounds=[1,1]",
                "tuning.Lambda_bounds=[2,2]",
                "tuning.width_bounds=[0.001,0.001]",
            ],
            "error: tuning: the search box is empty",
        ),
        (["tuning.beta_bounds=[50,10]"], "error: tuning.beta_bounds: lower bound 50 is above"),
        (["tuning.max_evaluations=0"], "error: tuning.max_evaluations: must be an integer"),
        (["tuning.population=-3"], "error: tuning.population: must be an integer"),
        (["tuning.objective=speed"], "error: tuning.objective: must be one of"),
        (["tuning.max_abs_du_dt=-1"], "error: tuning.max_abs_du_dt: must be positive"),
    ],
)
def test_tune_bad_input(tmp_path, capsys, override, message):
    argv = ["tune", "--out", str(tmp_path / "t")]
    for o in override:
        argv += ["--set", o]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith(message) and err.count("\n") == 1
    assert not (tmp_path / "t").exists()  # nothing ran


def test_tune_bad_input_exit_code(tmp_path):
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "drake_osprey.cli",
            "tune",
            "--out",
            str(tmp_path / "t"),
            "--set",
            "tuning.objective=bogus",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert proc.stderr.startswith("error: tuning.objective:")


def _sampled(paper, rate=200.0, final_time=1.0, gain=100.0):
    import dataclasses

    from drake_osprey.studies.tuning.common import fixed_gain_scenario

    s = paper.replace(
        final_time=final_time,
        metrics=dataclasses.replace(paper.metrics, steady_state_window=0.5 * final_time),
        controller=dataclasses.replace(paper.controller, sample_rate=rate),
    )
    return fixed_gain_scenario(s, [gain] * 4 + [30.0] * 4 + [2.0] * 4)


def test_sampled_control_rate_is_the_largest_jump_times_fs(paper):
    """Discrete-time controller at 200 Hz: the logged u is piecewise constant, changing
    only at the sample instants k / f_s; the sampled du/dt's peak equals the largest jump
    between consecutive logged values times f_s, and run_metrics uses it."""
    from drake_osprey.simulation import simulate
    from drake_osprey.studies.tuning.runs import (
        du_dt_definition,
        run_metrics,
        sampled_control_rate,
    )

    r = simulate(_sampled(paper))
    # u changes only across a sample instant: a change between the logged samples i and
    # i + 1 has a k / f_s in [t_i, t_{i+1}) (the log at t_k is taken before the update),
    # and no two changes share one sample instant
    changed = np.flatnonzero(np.any(np.diff(r.u, axis=0) != 0.0, axis=1))
    k = np.ceil(r.t[changed] * 200.0 - 1e-6)
    assert np.all(k / 200.0 < r.t[changed + 1] - 1e-12)
    assert np.unique(k).size == k.size
    rate = sampled_control_rate(r)
    assert rate.shape == (200, 4)  # t_0 .. t_200: 200 periods
    jumps = np.max(np.abs(np.diff(r.u, axis=0)), axis=0) * 200.0
    np.testing.assert_allclose(np.max(np.abs(rate), axis=0), jumps, rtol=1e-12)
    assert du_dt_definition(r.scenario) == "sampled"
    np.testing.assert_allclose(run_metrics(r)["peak_abs_du_dt"], jumps, rtol=1e-12)
    np.testing.assert_allclose(run_metrics(r)["peak_abs_u"], np.max(np.abs(r.u), axis=0))


def test_score_ranks_later_divergence_above_earlier():
    """Runs that diverge later give a lower (better) fitness; any feasible one is below."""
    p = TuningParameters(max_steady_state=0.01)
    early = score([_record(ok=False, final_time=0.5)], p, 5.0)
    late = score([_record(ok=False, final_time=4.0)], p, 5.0)
    good = score([_record()], p, 5.0)
    assert early.shortfall == pytest.approx(0.9) and late.shortfall == pytest.approx(0.2)
    assert early.fitness > late.fitness > 10.0 > good.fitness


def test_tune_refuses_du_dt_limit_on_continuous_imperfect_loop(tmp_path, capsys):
    """Neither du/dt formula holds for the continuous controller with imperfections."""
    argv = ["tune", "--out", str(tmp_path / "t"), "--set", "tuning.max_abs_du_dt=300"]
    argv += ["--set", "imperfections.input_delay=0.01"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: tuning.max_abs_du_dt: ") and err.count("\n") == 1
    assert not (tmp_path / "t").exists()


def test_interrupted_tune_resumes_from_its_saved_evaluations(tmp_path, paper):
    """A tune stopped after its first generation (KeyboardInterrupt from the progress
    stream) resumes: the re-run reuses every saved run and its history starts with the
    same candidates."""
    from drake_osprey.cli.tune import QUICK
    from drake_osprey.studies.tuning.gain_search import tune

    params = TuningParameters(**QUICK, max_abs_du_dt=400.0)

    class StopAfterFirstGeneration:
        def write(self, text):
            if text.startswith("tune: ") and " candidates evaluated, best objective " in text:
                raise KeyboardInterrupt  # the display's line after the first generation

        def flush(self):
            pass

    with pytest.raises(KeyboardInterrupt):
        tune(paper, params, tmp_path, max_workers=1, progress=StopAfterFirstGeneration())
    saved = sorted(p.name for p in (tmp_path / "evaluations").glob("*.json"))
    assert len(saved) == (1 + QUICK["population"]) * QUICK["search_draws"]
    result = tune(
        paper, params, tmp_path, validation_backend="fused", max_workers=1, progress=None
    )
    assert result.resumed_runs == len(saved)
    assert len(result.history) == QUICK["max_evaluations"]


def test_tuning_figures_have_per_channel_panels_with_units(paper):
    from drake_osprey.studies.tuning.figures import plot_gains, plot_objective_history
    from drake_osprey.studies.tuning.runs import GainLog

    t = np.linspace(0.0, 10.0, 11)
    log = GainLog(t, np.tile(np.arange(1.0, 13.0), (11, 1)), 4)
    names, units = paper.model.output_names, paper.model.output_units
    fig = plot_gains(log, names, np.ones(12), output_units=units, switching_times=(2.0, 4.0))
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert len(fig.axes) == 8
    assert "K pitch rate\n[u/(rad/s)]" in labels and "K velocity\n[u/(m/s)]" in labels
    assert "beta yaw rate\n[u/s]" in labels
    history = [
        {
            "objective": 0.3 - 0.01 * k,
            "feasible": k % 2 == 0,
            "best": 0.3,
            "gains": {
                "K": [100.0 + k, 100.0 + k, 120.0, 100.0],
                "beta": [50.0] * 4,
                "Lambda": [2.0 + k] * 4,
                "boundary_layer_width": 1e-3,
            },
        }
        for k in range(6)
    ]
    fig = plot_objective_history(history, "ise", names, units)
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels[0] == "mean int e^T Q e dt [Q-weighted e^2 s]"
    # K searched per channel (4 panels with units), Lambda shared, beta and eps fixed
    assert "K (pitch rate)\n[u/(rad/s)]" in labels and "K (velocity)\n[u/(m/s)]" in labels
    assert "Lambda (all channels)\n[1/s]" in labels and len(labels) == 1 + 4 + 1
