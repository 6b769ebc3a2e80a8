"""Degenerate and unbounded study inputs are one-line errors with exit 2, before anything
runs or is written (:data:`~drake_osprey.scenario.budget.STUDY_LIMITS`)."""

from __future__ import annotations

import pytest

from drake_osprey.cli import main

CASES = [
    (
        ["robustness", "--draws", "1000000000"],
        "--draws: must be an integer in [1, 10000], got 1000000000",
    ),
    (
        ["robustness", "--iterations", "100000"],
        "--iterations: must be an integer in [0, 40], got 100000",
    ),
    (
        ["robustness", "--controllers", ""],
        "--controllers: must name at least one, got none",
    ),
    (
        ["tune", "--set", "tuning.max_evaluations=100000000"],
        "tuning.max_evaluations: must be an integer in [1, 100000], got 100000000",
    ),
    (
        ["tune", "--set", "tuning.search_draws=100000"],
        "tuning.search_draws: must be an integer in [1, 10000], got 100000",
    ),
    (
        ["tune", "--set", "controller.kind=lqr"],
        "controller.kind: tune searches the gains K, beta, Lambda and the boundary layer of "
        "the robust_optimal, robust controllers, got 'lqr'",
    ),
    (
        ["tune", "--set", "tuning.final_time=1e-300"],
        "tuning.final_time: must be at least 100 derived minimum steps = 1e-09 s, got 1e-300",
    ),
    (
        ["self-tune", "--max-episodes", "100000000"],
        "--max-episodes: must be an integer in [1, 1000], got 100000000",
    ),
    (
        ["self-tune", "--set", "final_time=2", "--set", "metrics.steady_state_window=1"],
        "controller.self_tuning.convergence_window: must not exceed final_time = 2 s, got 5",
    ),
    (
        ["simulate", "--set", "controller.sample_rate=1e-300"],
        "controller.sample_rate: the sample period 1 / 1e-300 Hz is longer than the run "
        "(final_time = 20 s): the controller would never sample",
    ),
    (
        ["simulate", "--set", "seed=4294967297"],
        "seed: must be an integer in [0, 4294967296), got 4294967297",
    ),
    # a flag's bad value is named by the flag (and the field it sets)
    (
        ["simulate", "--final-time", "-1"],
        "--final-time (final_time): must be positive and finite, got -1.0",
    ),
    (
        ["simulate", "--accuracy", "nan"],
        "--accuracy (simulator.accuracy): must be positive and finite, got nan",
    ),
    (
        ["simulate", "--timeout", "0"],
        "--timeout (wall_clock_limit): must be positive and finite, got 0.0",
    ),
    # the same field set by --set is named by its path
    (["simulate", "--set", "final_time=-1"], "final_time: must be positive and finite, got -1.0"),
    (
        ["robustness", "--imperfections", "wind"],
        "--imperfections: unknown 'wind'; known: "
        "sample_rate, input_delay, noise, saturation, rate_limit, actuator_lag, "
        "parameter_uncertainty, gust_factor",
    ),
    (
        ["robustness", "--maps", "altitude"],
        "--maps: unknown map 'altitude'; known: sample_rate_delay, noise_saturation",
    ),
    (
        ["robustness", "--timeout", "1e300"],
        "--timeout: must be at most 1e+08 s (about 3 years), got 1e+300",
    ),
    (
        ["tune", "--timeout", "1e10"],
        "--timeout: must be at most 1e+08 s (about 3 years), got 1e+10",
    ),
    (
        ["self-tune", "--timeout", "1e300"],
        "--timeout: must be at most 1e+08 s (about 3 years), got 1e+300",
    ),
    (["tune", "--tuning", "no_such.yaml"], "no_such.yaml: no such tuning file"),
    (
        ["self-tune", "--set", "controller.self_tuning.K_bounds=[1, 2]"],
        "controller.K[0][0]: must lie in controller.self_tuning.K_bounds [1, 2], got 300",
    ),
]


@pytest.mark.parametrize(("args", "message"), CASES, ids=[" ".join(c[0]) for c in CASES])
def test_degenerate_study_input_is_one_line_and_exit_2(args, message, tmp_path, capsys):
    out = tmp_path / "out"
    assert main([args[0], "--out", str(out), *args[1:]]) == 2
    assert capsys.readouterr().err == f"error: {message}\n"
    assert not out.exists()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["--scaling-times", "0"],
            "--scaling-times: must be a positive number of seconds, got 0.0",
        ),
        (["--final-time", "nan"], "--final-time: must be a positive number of seconds, got nan"),
    ],
)
def test_bench_flags_are_named_before_anything_runs(args, message, capsys):
    pytest.importorskip("control")
    pytest.importorskip("scipy")
    assert main(["bench", *args]) == 2
    assert capsys.readouterr().err == f"error: {message}\n"
