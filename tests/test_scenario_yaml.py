"""Scenarios as YAML: the printed effective scenario loads back equal, --set overrides
land where they say, and summary.json records the scenario that ran."""

from __future__ import annotations

import json

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load_data

from drake_osprey.cli import main
from drake_osprey.scenario import Scenario, load_scenario, paper_scenario
from drake_osprey.scenario.overrides import apply_overrides, parse_override
from drake_osprey.scenario.yaml_io import from_data


@pytest.fixture(scope="module")
def paper():
    return paper_scenario()


def test_default_is_the_shipped_paper_file(paper):
    assert load_scenario() == paper
    # a few of the paper's numbers, read independently of the loader (eq. 48, 54, x(0))
    assert paper.model.A[2][1] == -37.35
    assert np.allclose(np.diag(paper.controller.beta), [72.4, 81.0, 79.6, 80.8], rtol=0)
    assert paper.initial_state == (1.0, 0.0, 0.2, 0.0, 0.0, 0.2, 0.2, 0.0)


def test_yaml_round_trip_is_exact(paper):
    changed = load_scenario(
        overrides=["controller.sign=exact", "final_time=30", "simulator.accuracy=3.3e-7"]
    )
    for scenario in (paper, changed):
        again = load_scenario(data=scenario.to_yaml())
        assert again == scenario and hash(again) == hash(scenario)
        assert again.to_yaml() == scenario.to_yaml()
    assert changed != paper  # equality is not trivially true


def test_equality_sees_simulator_fields(paper):
    assert paper.with_simulator(accuracy=1e-6) != paper
    assert paper.with_simulator(accuracy=paper.simulator.accuracy) == paper


def test_overrides_land_at_their_path(paper):
    s = load_scenario(
        overrides=[
            "controller.sign=exact",
            "final_time=30",
            "controller.beta[1][1]=70",
            "model.A.0.0=-0.2",
            "initial_state=[0, 0, 0, 0, 0, 0, 0, 0]",
            "gust.enabled=false",
            "simulator.integration_scheme=radau3",
            ("seed", 7),
        ]
    )
    assert s.controller.sign == "exact" and s.final_time == 30.0
    assert s.controller.beta[1][1] == 70.0 and s.controller.beta[0][0] == 72.4
    assert s.model.A[0][0] == -0.2 and s.model.A[0][1] == paper.model.A[0][1]
    assert s.initial_state == (0.0,) * 8
    assert s.gust.enabled is False
    assert s.simulator.integration_scheme == "radau3"
    assert s.seed == 7
    # later overrides win
    assert load_scenario(overrides=["final_time=30", "final_time=25"]).final_time == 25.0


def test_parse_override_values_are_yaml():
    assert parse_override("a.b=exact") == ("a.b", "exact")
    assert parse_override("a=30") == ("a", 30)
    assert parse_override("a=[1, 2.5]") == ("a", [1, 2.5])
    assert parse_override("a=true") == ("a", True)
    path, value = parse_override("a=.nan")
    assert path == "a" and value != value
    assert parse_override("a=x=y") == ("a", "x=y")


def test_apply_overrides_does_not_mutate_its_input():
    data = {"a": {"b": [1, 2]}}
    out = apply_overrides(data, ["a.b[1]=5"])
    assert out == {"a": {"b": [1, 5]}} and data == {"a": {"b": [1, 2]}}


def test_scenario_command_round_trip(tmp_path, capsys):
    args = ["--set", "controller.sign=exact", "--set", "final_time=30"]
    assert main(["scenario", *args]) == 0
    printed = capsys.readouterr().out
    expected = load_scenario(overrides=["controller.sign=exact", "final_time=30"])
    assert load_scenario(data=printed) == expected
    path = tmp_path / "s.yaml"
    path.write_text(printed)
    assert main(["scenario", "--scenario", str(path)]) == 0
    assert capsys.readouterr().out == printed  # printing a printed scenario is a fixed point
    out_file = tmp_path / "t.yaml"
    assert main(["scenario", "--scenario", str(path), "--out", str(out_file)]) == 0
    assert out_file.read_text() == printed


def test_summary_records_the_effective_scenario(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["--set", "final_time=1", "--set", "metrics.steady_state_window=0.5"]
    code = main(["simulate", "--out", str(out), "--no-figures", "--sign", "exact", *args])
    capsys.readouterr()
    assert code == 0
    summary = json.loads((out / "summary.json").read_text())
    recorded = from_data(Scenario, summary["scenario"]).validate()
    expected = load_scenario(overrides=[*args[1::2], "controller.sign=exact"])
    assert recorded == expected
    assert summary["failed"] is False and summary["final_time"] == pytest.approx(1.0, abs=1e-12)
    # the infinite step end survives the trip through strict JSON
    assert recorded.reference_command.channels[1][0].end == float("inf")
    assert yaml_load_data(data=recorded.to_yaml()) == yaml_load_data(data=expected.to_yaml())
