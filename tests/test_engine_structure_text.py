"""A structure is one code: two scenarios with the same structure key generate the same
module text, so a study that compiles a structure from its first run runs every other run
of it on that run's own equations (its magnitudes, draws and x(0) reach the code only as
run-time inputs)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from drake_osprey import paper_scenario
from drake_osprey.engine.imperfect_source import imperfect_loop_source
from drake_osprey.engine.structure import structure_key
from drake_osprey.loop.imperfect import needs_wiring
from drake_osprey.studies.robustness.parameters import IMPERFECTIONS, MAPS, RobustnessParameters
from drake_osprey.studies.robustness.study import _scenario


def _text(scenario) -> str:
    from drake_osprey.engine.source import loop_source

    source = imperfect_loop_source(scenario) if needs_wiring(scenario) else loop_source(scenario)
    return source.text


def _between(good: float, bad: float, log: bool, fraction: float) -> float:
    if log:
        return math.exp(math.log(good) + fraction * (math.log(bad) - math.log(good)))
    return good + fraction * (bad - good)


def _draw(base, k: int) -> tuple:
    x0 = base.initial_state_vector + np.random.default_rng(k).uniform(-0.05, 0.05, 8)
    return tuple(x0.tolist())


@pytest.mark.parametrize("controller", ["robust_optimal", "robust", "lqr", "analytic"])
def test_same_structure_key_generates_the_same_text(controller):
    base = paper_scenario().shortened(2.0, 0.5)
    p = RobustnessParameters()
    names = list(IMPERFECTIONS) if controller != "analytic" else ["parameter_uncertainty"]
    for name in names:
        good, bad, log, _, _ = IMPERFECTIONS[name]
        one, two = _between(good, bad, log, 0.3), _between(good, bad, log, 0.7)
        a = _scenario(base, controller, ((name, one),), _draw(base, 1), 1, p)
        b = _scenario(base, controller, ((name, two),), _draw(base, 2), 2, p)
        assert structure_key(a) == structure_key(b), name  # magnitudes are run-time inputs
        assert _text(a) == _text(b), name
    if controller == "analytic":
        return  # no discrete-time version: no sample-rate map
    grid = MAPS["sample_rate_delay"]
    for samples in grid.y_values:
        a, b = (
            _scenario(
                base,
                controller,
                (("sample_rate", rate), ("delay_samples", samples)),
                _draw(base, k),
                k,
                p,
            )
            for k, rate in ((1, grid.x_values[0]), (2, grid.x_values[-1]))
        )
        assert structure_key(a) == structure_key(b), samples
        assert _text(a) == _text(b), samples


def test_a_different_structure_key_is_a_different_text():
    """The property above is not vacuous: saturation on or off changes the key and the code."""
    base = paper_scenario().shortened(2.0, 0.5)
    on = base.replace(
        imperfections=dataclasses.replace(base.imperfections, saturation=(1.0, 100.0, 1.0, 14.0))
    )
    rate = base.replace(
        imperfections=dataclasses.replace(base.imperfections, rate_limit=(10.0, 1e3, 10.0, 140.0))
    )
    assert structure_key(on) != structure_key(rate)
    assert _text(on) != _text(rate)
