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
