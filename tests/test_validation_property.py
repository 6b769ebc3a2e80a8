"""Property: a valid scenario with one leaf replaced by junk either runs or fails with one
of our errors (a one-line ValueError naming a dotted path, or SimulationError), never with
another exception. Checked through the YAML route (from_data) and on dataclasses built
directly in Python (the check at construction must cope with any type)."""

from __future__ import annotations

import dataclasses
import math
import os
import re
import typing

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydrake.common.yaml import yaml_load_data
from pydrake.systems.analysis import SimulatorConfig

from drake_osprey.scenario import MetricsParameters, Scenario, load_scenario
from drake_osprey.scenario.overrides import apply_overrides
from drake_osprey.scenario.yaml_io import from_data
from drake_osprey.simulation import SimulationError, simulate

# Short runs; a step floor so that a mutation making the loop stiff fails fast, loudly.
BASE = load_scenario(
    overrides=["final_time=0.5", "metrics.steady_state_window=0.25", "minimum_step_size=1e-4"]
)
BASE_DATA = yaml_load_data(data=BASE.to_yaml())
#: "<dotted path>: <what>" -- one line; the path may carry [i] indices; or a file/--set prefix
MESSAGE = re.compile(r"^(--set )?[A-Za-z_][\w]*(\[\d+\])*(\.[A-Za-z_]\w*(\[\d+\])*)*: \S.*$")


def _leaves(node, path=()):
    """Every path to a scalar, and to every list (so a whole list can be replaced)."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _leaves(value, (*path, key))
    elif isinstance(node, list):
        yield path
        for i, value in enumerate(node):
            yield from _leaves(value, (*path, i))
    else:
        yield path


PATHS = sorted(set(_leaves(BASE_DATA)), key=str)


def _get(path):
    node = BASE_DATA
    for token in path:
        node = node[token]
    return node


def _dotted(path):
    text = ""
    for token in path:
        text += f"[{token}]" if isinstance(token, int) else (f".{token}" if text else token)
    return text


def _junk(original):
    """Random junk for a leaf: wrong type, NaN/inf, wrong-length list, negative, huge."""
    generic = [
        st.just(None),
        st.booleans(),
        st.text(max_size=5),
        st.just(math.nan),
        st.sampled_from([math.inf, -math.inf]),
        st.sampled_from([0, -1, 1e30, -1e30, 1e300, 2**40]),
        st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=3),
        st.dictionaries(st.sampled_from(["a", "start"]), st.integers(-2, 2), max_size=2),
    ]
    if isinstance(original, bool):
        generic.append(st.just(not original))
    elif isinstance(original, (int, float)):
        generic.append(st.sampled_from([-original, original * 1e30, -abs(original) - 1]))
    elif isinstance(original, list):
        generic.append(st.just(original[:-1]))
        generic.append(st.just([*original, original[-1] if original else 0]))
    return st.one_of(generic)


@st.composite
def mutation(draw):
    path = draw(st.sampled_from(PATHS))
    return path, draw(_junk(_get(path)))


def _raw(schema, data):
    """Builds dataclasses from data WITHOUT type conversion (lists become tuples, junk stays)."""
    if dataclasses.is_dataclass(schema) and isinstance(data, dict):
        hints = typing.get_type_hints(schema)
        names = {f.name for f in dataclasses.fields(schema)}
        return schema(**{k: _raw(hints[k], v) for k, v in data.items() if k in names})
    if schema is SimulatorConfig:
        return from_data(SimulatorConfig, data, "simulator")  # it cannot hold junk
    if typing.get_origin(schema) is tuple and isinstance(data, list):
        args = typing.get_args(schema)
        return tuple(_raw(args[0], v) for v in data)
    if isinstance(data, list):
        return tuple(data)
    return data


def _clamped(scenario: Scenario) -> Scenario:
    """A valid mutated scenario run for at most 0.5 s (a huge final_time is valid)."""
    if scenario.final_time > 0.5:
        window = min(scenario.metrics.steady_state_window, 0.25)
        scenario = scenario.replace(
            final_time=0.5,
            metrics=dataclasses.replace(scenario.metrics, steady_state_window=window),
        )
    return scenario


def _check_outcome(build):
    try:
        scenario = build()  # construction validates
        assert scenario.validate() is scenario
    except ValueError as err:
        assert MESSAGE.match(str(err)), str(err)
        return "invalid"
    try:
        result = simulate(_clamped(scenario))
    except SimulationError as err:
        assert "\n" not in str(err) and err.result is not None
        assert re.match(r"^(simulation diverged|integrator failed) at t = ", str(err)), str(err)
        return "failed"
    assert not result.failed
    result.summary()  # the metrics of any run that completes
    return "ran"


#: OSPREY_HYPOTHESIS_EXAMPLES=2000 explores more (randomly); the default 40 is fixed-seed.
_EXAMPLES = int(os.environ.get("OSPREY_HYPOTHESIS_EXAMPLES", "40"))
SETTINGS = settings(
    max_examples=_EXAMPLES,
    deadline=None,
    derandomize=_EXAMPLES <= 40,
    suppress_health_check=[HealthCheck.too_slow],
)


@SETTINGS
@given(mutation())
def test_mutated_yaml_runs_or_fails_with_our_errors(change):
    path, value = change
    _check_outcome(
        lambda: from_data(Scenario, apply_overrides(BASE_DATA, [(_dotted(path), value)]))
    )


@SETTINGS
@given(mutation())
def test_mutated_dataclasses_run_or_fail_with_our_errors(change):
    path, value = change
    data = apply_overrides(BASE_DATA, [(_dotted(path), value)])
    _check_outcome(lambda: _raw(Scenario, data))


@pytest.mark.parametrize("build", ["yaml", "dataclass"])
def test_unmutated_base_runs(build):
    maker = (
        (lambda: from_data(Scenario, BASE_DATA))
        if build == "yaml"
        else (lambda: _raw(Scenario, BASE_DATA))
    )
    assert _check_outcome(maker) == "ran"


def test_paths_cover_every_section():
    tops = {p[0] for p in PATHS}
    assert {f.name for f in dataclasses.fields(Scenario)} <= tops
    assert isinstance(BASE.metrics, MetricsParameters)
