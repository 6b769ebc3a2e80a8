"""The Python API names the argument of a wrong type: ``simulate`` and ``connect``."""

from __future__ import annotations

import numpy as np
import pytest

import drake_osprey as osp


@pytest.mark.parametrize("value", [{}, "paper", 3])
def test_simulate_of_something_not_a_scenario_is_a_type_error(value):
    with pytest.raises(TypeError, match=r"^scenario: must be a Scenario \(e\.g\. "):
        osp.simulate(value)


@pytest.mark.parametrize("value", ["no", 0, None, "False"])
def test_a_connect_value_that_is_not_a_bool_is_a_type_error(value):
    with pytest.raises(TypeError) as info:
        osp.simulate(connect={"control": value}, engine="compiled")
    assert str(info.value) == f"connect['control']: must be True or False, got {value!r}"


def test_connect_of_another_type_is_a_type_error():
    with pytest.raises(TypeError, match=r"^connect: must be a mapping"):
        osp.simulate(connect=["control"])


def test_connect_accepts_numpy_booleans():
    from drake_osprey.loop.ports import connection_flags

    flags = connection_flags({"control": np.bool_(False)})
    assert flags["control"] is False and all(v for k, v in flags.items() if k != "control")


def _builder():
    from pydrake.systems.framework import DiagramBuilder

    return DiagramBuilder()


#: (call, the exception, its whole message): each names the Python argument as written
API_CASES = [
    (
        lambda p: osp.add_closed_loop(None, p),
        TypeError,
        "builder: must be a DiagramBuilder, got NoneType",
    ),
    (
        lambda p: osp.add_closed_loop(_builder(), {}),
        TypeError,
        "scenario: must be a Scenario, got dict",
    ),
    (
        lambda p: osp.add_closed_loop(_builder(), p, initial_state_distribution="uniform"),
        TypeError,
        "initial_state_distribution: must be an InitialStateDistribution or None, got str",
    ),
    (
        lambda p: osp.add_closed_loop(_builder(), p, design="paper"),
        TypeError,
        "design: must be a Scenario or None, got str",
    ),
    (
        lambda p: osp.add_closed_loop(_builder(), p, prefix=1),
        TypeError,
        "prefix: must be a string, got int",
    ),
    (
        lambda p: osp.add_closed_loop(_builder(), p, signal_ports="no"),
        TypeError,
        "signal_ports: must be True or False, got 'no'",
    ),
    (
        lambda p: osp.simulate(p, customize="wire"),
        TypeError,
        "customize: must be a function customize(builder, loop) or None, got str",
    ),
    (
        lambda p: osp.simulate(p, initial_state_distribution=0.1),
        TypeError,
        "initial_state_distribution: must be an InitialStateDistribution or None, got float",
    ),
    (
        lambda p: osp.simulate(p, backend="numba"),
        ValueError,
        "backend: must be one of fused, python, got 'numba'",
    ),
    (
        lambda p: osp.simulate(p, engine=None),
        ValueError,
        "engine: must be one of drake, compiled, got None",
    ),
    (
        lambda p: osp.linearize(p, point="end"),
        TypeError,
        "point: must be an OperatingPoint (operating_point(...)) or None, got str",
    ),
    (
        lambda p: osp.linearize(p, break_at="u"),
        ValueError,
        "break_at: must be one of plant_input, plant_output, got 'u'",
    ),
    (
        lambda p: osp.linearize(p, at=-1),
        ValueError,
        "at: must be in [0, final_time = 20] s, got -1",
    ),
]


@pytest.mark.parametrize(("call", "kind", "message"), API_CASES, ids=[c[2] for c in API_CASES])
def test_a_bad_argument_is_named_before_anything_runs(call, kind, message, paper):
    with pytest.raises(kind) as info:
        call(paper)
    assert str(info.value) == message


def test_robustness_parameters_are_named_as_fields_from_python():
    import dataclasses

    from drake_osprey.studies.robustness import QUICK
    from drake_osprey.studies.robustness.study import check_parameters

    with pytest.raises(ValueError) as info:
        check_parameters(dataclasses.replace(QUICK, draws=0))
    assert str(info.value) == "robustness.draws: must be an integer in [1, 10000], got 0"


def _self_tune(*args, **kwargs):
    from drake_osprey.studies.tuning.self_tune import self_tune

    return self_tune(*args, progress=False, **kwargs)


def _tune(scenario, params, out, **kwargs):
    from drake_osprey.studies.tuning.gain_search import tune

    return tune(scenario, params, out, progress=None, **kwargs)


def _robustness(parameters, **kwargs):
    from drake_osprey.studies.robustness import run_robustness

    return run_robustness(None, parameters, figures=False, **kwargs)


def _tuning():
    from drake_osprey.scenario.tuning import TuningParameters

    return TuningParameters()


STUDY_CASES = [
    (lambda p, out: _self_tune({}), TypeError, "scenario: must be a Scenario, got dict"),
    (
        lambda p, out: _self_tune(p, initial_K=-1.0),
        ValueError,
        "initial_K: must be a positive number or None, got -1.0",
    ),
    (
        lambda p, out: _self_tune(p, initial_beta="10"),
        ValueError,
        "initial_beta: must be a positive number or None, got '10'",
    ),
    (
        lambda p, out: _self_tune(p, backend="numba"),
        ValueError,
        "backend: must be one of fused, python, got 'numba'",
    ),
    (
        lambda p, out: _tune({}, _tuning(), out),
        TypeError,
        "scenario: must be a Scenario, got dict",
    ),
    (lambda p, out: _tune(p, {}, out), TypeError, "params: must be a TuningParameters, got dict"),
    (
        lambda p, out: _tune(p, _tuning(), out, validation_backend="drake"),
        ValueError,
        "validation_backend: must be one of fused, python, got 'drake'",
    ),
    (
        lambda p, out: _robustness({}),
        TypeError,
        "parameters: must be a RobustnessParameters, got dict",
    ),
    (
        lambda p, out: _tune(p, _tuning(), out, max_workers=0),
        ValueError,
        "max_workers: must be a positive integer or None, got 0",
    ),
]


@pytest.mark.parametrize(("call", "kind", "message"), STUDY_CASES, ids=[c[2] for c in STUDY_CASES])
def test_a_study_function_names_its_bad_argument_before_running(
    call, kind, message, paper, tmp_path
):
    out = tmp_path / "out"
    with pytest.raises(kind) as info:
        call(paper, out)
    assert str(info.value) == message
    assert not (out / "evaluations").exists() or not any((out / "evaluations").iterdir())
