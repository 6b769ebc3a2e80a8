"""The catalogue of bad scenarios (tests/bad_scenarios.yaml): each gives its exact one-line
message from Python (ValueError) and through the CLI (exit code 2, one stderr line)."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from drake_osprey.cli import main
from drake_osprey.scenario import load_scenario, paper_scenario, validation_bypassed

CATALOGUE = yaml.safe_load((Path(__file__).parent / "bad_scenarios.yaml").read_text())
BY_NAME = {case["name"]: case for case in CATALOGUE}


def _load(case):
    if "yaml" in case:
        return load_scenario(data=case["yaml"])
    return load_scenario(overrides=case["set"])


def test_catalogue_is_large_and_unique():
    assert len(CATALOGUE) >= 30
    assert len(BY_NAME) == len(CATALOGUE)
    assert all("\n" not in case["message"] for case in CATALOGUE)


@pytest.mark.parametrize("name", sorted(BY_NAME))
def test_bad_scenario_message(name):
    case = BY_NAME[name]
    with pytest.raises(ValueError) as info:
        _load(case)
    assert str(info.value) == case["message"]


def _cli_args(case, tmp_path):
    """(arguments, expected message): a YAML case goes through a file, named in the error."""
    if "yaml" in case:
        path = tmp_path / "bad.yaml"
        path.write_text(case["yaml"])
        return ["--scenario", str(path)], case["message"].replace("<yaml text>", str(path))
    return [arg for item in case["set"] for arg in ("--set", item)], case["message"]


@pytest.mark.parametrize(
    "name",
    [
        "beta wrong shape",
        "A_m not Hurwitz",
        "final time NaN",
        "unknown simulator key",
        "gust velocity index negative",
        "minimum step above maximum",
        "YAML alias bomb",
        "YAML duplicate root key",
        "YAML non-string key",
        "YAML underscore root key",
        "gust enabled off",
        "output name with a terminal control sequence",
        "more than 64 reference segments",
    ],
)
@pytest.mark.parametrize("command", ["simulate", "scenario"])
def test_bad_scenario_through_main(name, command, tmp_path, capsys):
    case = BY_NAME[name]
    out = tmp_path / "out"
    extra = ["--out", str(out)] if command == "simulate" else []
    args, message = _cli_args(case, tmp_path)
    code = main([command, *extra, *args])
    captured = capsys.readouterr()
    assert code == 2
    assert captured.err == f"error: {message}\n"
    assert not out.exists()  # nothing was built, nothing written


@pytest.mark.parametrize(
    "name",
    [
        "beta wrong shape",
        "not YAML",
        "unknown top-level key in a file",
        "YAML integer of 400 digits",
    ],
)
def test_bad_scenario_through_console(name, tmp_path):
    case = BY_NAME[name]
    args = [sys.executable, "-m", "drake_osprey.cli", "simulate", "--out", str(tmp_path / "o")]
    extra, message = _cli_args(case, tmp_path)
    proc = subprocess.run(args + extra, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert proc.stderr.splitlines() == [f"error: {message}"]


def test_missing_file_is_one_line(tmp_path, capsys):
    missing = tmp_path / "nope.yaml"
    assert main(["scenario", "--scenario", str(missing)]) == 2
    assert capsys.readouterr().err == f"error: {missing}: no such scenario file\n"


# Dataclasses built directly from Python (no YAML conversion) get the same checks.
def _rows(a):
    return tuple(tuple(v for v in row) for row in a)


@pytest.fixture(scope="module")
def paper():
    return paper_scenario()


def _direct_cases(p):
    """(changes for ``p.replace``, expected message or None for a valid scenario)."""
    ctrl, model, gust = p.controller, p.model, p.gust
    beta_bool = [list(r) for r in ctrl.beta]
    beta_bool[0][0] = True
    A_str = [list(r) for r in model.A]
    A_str[1][1] = "-7.17"
    return [
        (dict(final_time="20"), "final_time: must be positive and finite, got '20'"),
        (dict(final_time=True), "final_time: must be positive and finite, got True"),
        (dict(final_time=float("nan")), "final_time: must be positive and finite, got nan"),
        (
            dict(controller=dataclasses.replace(ctrl, beta=_rows(beta_bool))),
            "controller.beta[0][0]: must be a number, got True",
        ),
        (
            dict(model=dataclasses.replace(model, A=_rows(A_str))),
            "model.A[1][1]: must be a number, got '-7.17'",
        ),
        (
            dict(gust=dataclasses.replace(gust, velocity_index=-1)),
            "gust.velocity_index: must be an integer in [0, 8), got -1",
        ),
        (
            dict(gust=dataclasses.replace(gust, velocity_index=0.0)),
            "gust.velocity_index: must be an integer in [0, 8), got 0.0",
        ),
        (
            dict(gust=dataclasses.replace(gust, enabled=1)),
            "gust.enabled: must be true or false, got 1",
        ),
        (
            dict(controller=dataclasses.replace(ctrl, sign=None)),
            "controller.sign: must be one of boundary_layer, exact, got None",
        ),
        (
            dict(initial_state=np.array(p.initial_state)),
            None,  # a numpy vector is fine
        ),
        (dict(seed=-3), "seed: must be an integer in [0, 4294967296), got -3"),
        (dict(metrics="fast"), "metrics: must be a MetricsParameters, got 'fast'"),
        (
            dict(divergence_bound=float("inf")),
            "divergence_bound: must be positive and finite, got inf",
        ),
    ]


def test_direct_construction_is_checked(paper):
    for changes, message in _direct_cases(paper):
        if message is None:
            scenario = paper.replace(**changes)
            assert scenario.validate() is scenario
            continue
        with pytest.raises(ValueError) as info:  # construction validates
            paper.replace(**changes)
        assert str(info.value) == message
        with validation_bypassed():
            scenario = paper.replace(**changes)
        with pytest.raises(ValueError) as info:  # validate() re-checks a bypassed one
            scenario.validate()
        assert str(info.value) == message


def test_with_simulator_rejects_wrong_types(paper):
    with pytest.raises(ValueError, match=r"^simulator.accuracy: must be a float, got 'tight'$"):
        paper.with_simulator(accuracy="tight")
    with pytest.raises(ValueError, match=r"^simulator.acuracy: unknown SimulatorConfig field$"):
        paper.with_simulator(acuracy=1e-6)


def test_paper_scenario_is_valid(paper):
    assert paper.validate() is paper
