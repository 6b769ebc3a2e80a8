"""The registry of controller kinds is what the schema allows and what the command line offers."""

from __future__ import annotations

import argparse
import dataclasses

import pytest

from drake_osprey.cli import build_parser, main
from drake_osprey.cli.common import scenario_from_args
from drake_osprey.scenario.controllers import (
    CONTROLLER_KINDS,
    KIND_VALUES,
    ControllerKind,
    controller_kind,
    kinds_text,
)
from drake_osprey.scenario.tuning import SelfTuningParameters

#: the controllers of the package, written out (not read from the registry)
NAMES = ["robust_optimal", "robust", "analytic", "lqr", "self_tuning"]
#: those with a discrete-time Drake system (discrete_controller.py, DiscreteLqrController)
DISCRETE = {"robust_optimal", "robust", "lqr"}


def _with_controller(paper, **changes):
    return paper.replace(controller=dataclasses.replace(paper.controller, **changes))


def test_the_registry_names_every_controller_once():
    assert list(CONTROLLER_KINDS) == NAMES
    assert all(isinstance(k, ControllerKind) and k.name == n for n, k in CONTROLLER_KINDS.items())
    assert KIND_VALUES == ("robust_optimal", "robust", "analytic", "lqr")
    with pytest.raises(TypeError):
        CONTROLLER_KINDS["pid"] = CONTROLLER_KINDS["lqr"]  # read-only
    assert CONTROLLER_KINDS["self_tuning"].kind == "robust_optimal"
    assert [n for n, k in CONTROLLER_KINDS.items() if k.model_based] == ["analytic", "lqr"]


def test_equation_numbers_read_as_in_the_paper():
    assert CONTROLLER_KINDS["robust_optimal"].equations_text == "eq. (23)-(25)"
    assert CONTROLLER_KINDS["robust"].equations_text == "eq. (23), (24)"
    assert CONTROLLER_KINDS["analytic"].equations_text == "eq. (8), (9), (19)"
    assert CONTROLLER_KINDS["lqr"].equations_text == "not in the paper"
    assert kinds_text(["a"]) == "a" and kinds_text(["a", "b", "c"]) == "a, b or c"


def test_the_schema_allows_exactly_the_registered_kinds(paper):
    for kind in KIND_VALUES:
        assert _with_controller(paper, kind=kind).controller.kind == kind
    for bad in ("self_tuning", "pid"):
        with pytest.raises(ValueError) as info:
            _with_controller(paper, kind=bad)
        assert str(info.value) == (
            f"controller.kind: must be one of robust_optimal, robust, analytic, lqr, got {bad!r}"
        )


def test_sample_rate_is_allowed_for_the_discrete_time_kinds_only(paper):
    for kind in KIND_VALUES:
        if kind in DISCRETE:
            assert _with_controller(paper, kind=kind, sample_rate=100.0).controller.sample_rate
            continue
        with pytest.raises(ValueError) as info:
            _with_controller(paper, kind=kind, sample_rate=100.0)
        assert str(info.value) == (
            "controller.sample_rate: the discrete-time controller is robust_optimal, robust "
            f"or lqr only, got kind {kind!r} (use null)"
        )
    assert {n for n, k in CONTROLLER_KINDS.items() if k.discrete_time} == DISCRETE


def test_self_tuning_is_allowed_for_the_robust_kinds_only(paper):
    for kind in KIND_VALUES:
        changes = dict(kind=kind, self_tuning=SelfTuningParameters())
        if kind in ("robust_optimal", "robust"):
            assert _with_controller(paper, **changes).controller.self_tuning is not None
            continue
        with pytest.raises(ValueError) as info:
            _with_controller(paper, **changes)
        assert str(info.value) == (
            "controller.self_tuning: needs the continuous-time robust_optimal or robust "
            f"controller (kind {kind!r}, sample_rate None); use null"
        )


def _simulate_choices() -> list[str]:
    parser = build_parser("simulate")
    (sub,) = [a for a in parser._actions if isinstance(a.choices, dict)]
    (flag,) = [a for a in sub.choices["simulate"]._actions if "--controller" in a.option_strings]
    return list(flag.choices)


def test_simulate_offers_every_registered_controller_and_each_makes_a_valid_scenario():
    assert _simulate_choices() == NAMES
    for name in NAMES:
        scenario = scenario_from_args(argparse.Namespace(controller=name, overrides=[]))
        assert controller_kind(scenario.controller).name == name
    tuned = scenario_from_args(argparse.Namespace(controller="self_tuning", overrides=[]))
    assert tuned.controller.kind == "robust_optimal"
    assert tuned.controller.self_tuning == SelfTuningParameters()
    # the scenario's own self-tuning options stay
    mine = ["controller.self_tuning.gamma_K=5000"]
    kept = scenario_from_args(argparse.Namespace(controller="self_tuning", overrides=mine))
    assert kept.controller.self_tuning.gamma_K == 5000.0
    # choosing a fixed-gain kind keeps controller.self_tuning as before (it sets the kind)
    robust = scenario_from_args(argparse.Namespace(controller="robust", overrides=mine))
    assert robust.controller.kind == "robust" and robust.controller.self_tuning.gamma_K == 5000


def test_simulate_help_describes_every_controller(capsys):
    with pytest.raises(SystemExit):
        main(["simulate", "--help"])
    text = capsys.readouterr().out
    listed = text.split("Controllers (--controller NAME", 1)[1].split("Exit codes", 1)[0]
    rows = [line.split()[0] for line in listed.splitlines()[1:] if line.startswith("  ")]
    assert rows[: len(NAMES)] == NAMES
    assert "lqr             LQR with integral action" in listed
    assert "eq. (8), (9), (19)" in listed
