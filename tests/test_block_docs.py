"""Every block is documented as a block: ``help()`` and the docs show it under its public
name, with the constructor's parameters and a port table (name, size, unit, direction) that
matches the ports the block really declares."""

from __future__ import annotations

import dataclasses
import inspect
import pydoc

import numpy as np
import pytest

import drake_osprey
import drake_osprey.systems as systems
from drake_osprey.aircraft.parameters import aerosonde
from drake_osprey.scenario import paper_scenario
from drake_osprey.scenario.tuning import SelfTuningParameters
from drake_osprey.systems.lqr_controller import lqr_design
from drake_osprey.systems.template import documented_ports

PAPER = paper_scenario()
M, N = PAPER.model.m, PAPER.model.n
D = PAPER.lemma1.D
LQR = lqr_design(PAPER.model, PAPER.lqr)
SELF_TUNING = dataclasses.replace(PAPER.controller, self_tuning=SelfTuningParameters())
#: a 6-DOF state flying north at 25 m/s, 100 m up (the block refuses u <= 0)
LEVEL_FLIGHT = np.array([0.0, 0.0, -100.0, 25.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])

#: block name -> (its constructor's arguments, the flag that adds its optional ports)
BLOCKS = {
    "AircraftPlant": ((PAPER.model,), "initial_state_input"),
    "DiscreteGust": ((PAPER.gust, N), None),
    "ReferenceCommand": ((PAPER.reference_command,), None),
    "ReferenceModel": ((PAPER.reference_model, PAPER.model.C_matrix), None),
    "RobustOptimalController": ((D, PAPER.controller, PAPER.weights), "initial_error_input"),
    "AnalyticOptimalController": ((PAPER.model, PAPER.reference_model, PAPER.weights), None),
    "DiscreteRobustController": ((D, PAPER.controller, PAPER.weights, 200.0), None),
    "LqrController": ((LQR.K_x, LQR.K_z), "initial_error_input"),
    "DiscreteLqrController": ((LQR.K_x, LQR.K_z, 200.0), "initial_error_input"),
    "Actuator": ((0.05, [np.inf] * M), None),
    "PadeDelay": ((0.01, np.zeros(M)), None),
    "SampledDelay": ((200.0, 2, np.zeros(M)), None),
    "TransportDelay": ((0.01, np.zeros(M)), None),
    "SymmetricSaturation": (([1.0] * M,), None),
    "SelfTuningController": ((D, SELF_TUNING, PAPER.weights), "initial_error_input"),
    "FixedWingAircraft": ((aerosonde(), LEVEL_FLIGHT), None),
}


def _declared(block) -> set[tuple[str, str, int]]:
    ins = (block.get_input_port(i) for i in range(block.num_input_ports()))
    outs = (block.get_output_port(i) for i in range(block.num_output_ports()))
    return {("input", p.get_name(), p.size()) for p in ins} | {
        ("output", p.get_name(), p.size()) for p in outs
    }


def _documented(cls, with_optional: bool) -> set[tuple[str, str, int]]:
    return {
        (p.direction, p.name, p.entries(M, N))
        for p in documented_ports(cls)
        if with_optional or not p.when
    }


def test_every_public_block_is_in_the_table():
    templates = {name[:-1] for name in systems._EXPORTS if name.endswith("_")}
    assert templates == set(BLOCKS)


@pytest.mark.parametrize("name", sorted(BLOCKS))
def test_port_table_is_the_blocks_ports(name):
    cls = getattr(systems, name)
    args, flag = BLOCKS[name]
    assert _declared(cls(*args)) == _documented(cls, with_optional=False)
    if flag is not None:
        assert {p.when for p in documented_ports(cls) if p.when} == {flag}
        assert _declared(cls(*args, **{flag: True})) == _documented(cls, with_optional=True)
    for port in documented_ports(cls):
        assert port.unit and port.signal, port


@pytest.mark.parametrize("name", sorted(BLOCKS))
def test_help_shows_the_public_name_the_constructor_and_the_ports(name):
    cls = getattr(systems, name)
    assert cls.__name__ == cls.__qualname__ == name
    assert getattr(drake_osprey, name, cls) is cls  # the package exports the paper's blocks
    text = pydoc.render_doc(cls, renderer=pydoc.plaintext)
    assert f"class {name}(" in text and "\U0001d4e3" not in text.split("Method resolution")[0]
    construct = inspect.signature(cls._construct)
    parameters = [p for p in construct.parameters if p not in ("self", "converter")]
    assert list(inspect.signature(cls).parameters) == parameters
    assert f"{name}({parameters[0]}" in text  # the signature, as help() prints it
    head = cls.__doc__
    assert "Args:" in head and all(f"    {p}: " in head for p in parameters), name
    for port in documented_ports(cls):
        assert f"{port.direction:<9}  {port.name}" in head, port
    # the other scalar types keep their template names and still convert
    converted = cls(*BLOCKS[name][0]).ToAutoDiffXd()
    assert type(converted).__name__ == f"{name}_\U0001d4e3AutoDiffXd\U0001d4e4"
