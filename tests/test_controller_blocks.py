"""The controller table (drake_osprey.systems.controllers) and the blocks' state layouts.

Every kind builds the block the paper (or the README's baselines) names for it, designed on
the design scenario; the layout the table gives for a kind is the one its block declares its
state from; every block with state exposes a layout of its state's size.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_osprey.loop import add_closed_loop
from drake_osprey.scenario import load_scenario
from drake_osprey.scenario.controllers import CONTROLLER_KINDS, KIND_VALUES
from drake_osprey.systems.actuator import Actuator
from drake_osprey.systems.controllers import (
    CONTROLLER_BLOCKS,
    controller_state_layout,
    make_controller,
    make_discrete_controller,
)
from drake_osprey.systems.discrete_controller import DiscreteRobustController
from drake_osprey.systems.gust import DiscreteGust
from drake_osprey.systems.lqr_controller import DiscreteLqrController, LqrController, lqr_design
from drake_osprey.systems.pade_delay import PadeDelay
from drake_osprey.systems.plant import AircraftPlant
from drake_osprey.systems.reference_model import ReferenceModel
from drake_osprey.systems.robust_controller import RobustOptimalController
from drake_osprey.systems.self_tuning_controller import SelfTuningController

M = 4  # outputs of the paper's model

#: (overrides, continuous block, state size with e(0) held, with e(0) an input, discrete
#: block or None); sizes from the blocks' docstrings: [int e, int Sgn(e), e(0)] (3m),
#: self-tuning adds c, diag K, diag beta, diag Lambda (4m), LQR holds int e (m)
CASES = {
    "robust_optimal": ([], RobustOptimalController, 3 * M, 2 * M, DiscreteRobustController),
    "robust": ([("controller.kind", "robust")], RobustOptimalController, 3 * M, 2 * M,
               DiscreteRobustController),
    "analytic": ([("controller.kind", "analytic")], RobustOptimalController, 3 * M, 2 * M, None),
    "lqr": ([("controller.kind", "lqr")], LqrController, M, M, DiscreteLqrController),
    "self_tuning": ([("controller.self_tuning.adapt", True)], SelfTuningController, 7 * M,
                    6 * M, None),  # continuous-time only: the scenario refuses a sample rate
}  # fmt: skip


def test_the_table_has_every_controller_kind():
    """The blocks' table covers every ``controller.kind`` of the kinds registry, the cases
    here every registered controller, and the registry's ``discrete_time`` says which ones
    the table can sample."""
    assert set(CONTROLLER_BLOCKS) == set(KIND_VALUES)
    assert set(CASES) == set(CONTROLLER_KINDS)
    for name, kind in CONTROLLER_KINDS.items():
        sampled = CONTROLLER_BLOCKS[kind.kind].discrete is not None and not kind.adapts_gains
        assert kind.discrete_time == sampled, name


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("initial_error_input", [False, True])
def test_each_kind_builds_its_block_with_the_tables_layout(case, initial_error_input):
    overrides, block_type, held_size, input_size, _ = CASES[case]
    scenario = load_scenario(overrides=overrides)
    block = make_controller(scenario, initial_error_input=initial_error_input)
    assert type(block) is block_type
    layout = controller_state_layout(scenario.controller, M, initial_error_input)
    assert block.state_layout == layout
    size = input_size if initial_error_input else held_size
    assert layout.size == size
    assert block.CreateDefaultContext().num_continuous_states() == size
    assert block.HasInputPort("initial_error") == initial_error_input
    kind = scenario.controller.kind
    assert block.HasInputPort("state") == CONTROLLER_BLOCKS[kind].reads_plant_state
    assert block.HasInputPort("state") == (kind == "lqr")


def test_only_analytic_drives_the_plant_from_the_analytic_controller():
    sources = {kind: blocks.control_source for kind, blocks in CONTROLLER_BLOCKS.items()}
    assert sources.pop("analytic") == ("analytic_controller", "optimal_control")
    assert set(sources.values()) == {("controller", "control")}


@pytest.mark.parametrize("case", [c for c in CASES if CASES[c][4] is not None])
def test_each_sampled_kind_builds_its_discrete_block(case):
    overrides, _, _, _, block_type = CASES[case]
    scenario = load_scenario(overrides=[*overrides, ("controller.sample_rate", 250.0)])
    block = make_discrete_controller(scenario)
    assert type(block) is block_type
    assert block.sample_period == pytest.approx(1 / 250.0, rel=1e-15)
    assert block.HasInputPort("state") == (scenario.controller.kind == "lqr")
    context = block.CreateDefaultContext()
    assert context.get_discrete_state_vector().size() == block.state_layout.size


def test_a_scenario_without_sample_rate_has_no_discrete_controller():
    with pytest.raises(ValueError, match=r"^controller\.sample_rate: is null;"):
        make_discrete_controller(load_scenario())


def test_unknown_kind_is_refused_in_one_line():
    scenario = load_scenario()
    # a ControllerParameters whose kind bypassed the scenario's validation
    controller = dataclasses.replace(scenario.controller)
    object.__setattr__(controller, "kind", "pid")
    with pytest.raises(ValueError, match=r"^controller\.kind: no controller blocks for 'pid'"):
        controller_state_layout(controller, M)


def test_controllers_are_designed_on_the_design_scenario():
    """D of Lemma 1 and the LQR gains come from ``design``, not from the loop's plant."""
    nominal = load_scenario(overrides=[("controller.kind", "lqr")])
    A = nominal.model.A_matrix * 1.3  # another plant: the LQR design would differ
    plant = nominal.replace(
        model=dataclasses.replace(nominal.model, A=tuple(map(tuple, A.tolist())))
    )
    designed = lqr_design(nominal.model, nominal.lqr)
    assert not np.allclose(designed.K_x, lqr_design(plant.model, plant.lqr).K_x, atol=1e-6)
    for block in (
        make_controller(plant, design=nominal),
        make_discrete_controller(
            plant.replace(controller=dataclasses.replace(plant.controller, sample_rate=100.0)),
            design=nominal,
        ),
    ):
        context = block.CreateDefaultContext()
        x = np.random.default_rng(3).normal(size=nominal.model.n)
        block.GetInputPort("state").FixValue(context, x)
        block.GetInputPort("output").FixValue(context, np.zeros(M))
        block.GetInputPort("reference_output").FixValue(context, np.zeros(M))
        simulator = Simulator(block, context)
        simulator.AdvanceTo(0.005)  # past the discrete block's first sample (t = 0), not its next
        u = block.GetOutputPort("control").Eval(simulator.get_context())
        # z = 0 up to t = 0.005 (e = 0: the continuous z stays 0; z_0 = 0 at the first sample)
        np.testing.assert_allclose(u, -designed.K_x @ x, rtol=1e-12, atol=1e-12)
    robust = load_scenario()
    flipped = robust.model.B_matrix.copy()
    flipped[:, 0] *= -1.0  # C B's first column flips sign: Lemma 1's D changes
    other = robust.replace(
        model=dataclasses.replace(robust.model, B=tuple(map(tuple, flipped.tolist())))
    )
    assert not np.array_equal(other.lemma1.D, robust.lemma1.D)
    block = make_controller(other, design=robust)
    np.testing.assert_array_equal(block.matrices.D, robust.lemma1.D)


def test_every_block_with_state_exposes_a_layout_of_its_state_size(paper):
    n = paper.model.n
    blocks = {
        AircraftPlant(paper.model): n,
        ReferenceModel(paper.reference_model, paper.model.C_matrix): n,
        DiscreteGust(paper.gust, n): 1,
        Actuator(0.05, [np.inf] * M): M,
        PadeDelay(0.01, np.zeros(M)): M,
    }
    for block, size in blocks.items():
        assert block.state_layout.size == size
        assert block.CreateDefaultContext().num_continuous_states() == size
    assert AircraftPlant(paper.model).state_layout.entry_names()[0] == "plant state 'velocity'"


@pytest.mark.parametrize("case", CASES)
def test_the_loops_controllers_are_the_tables(case):
    """The Drake loop (python backend: the blocks themselves) holds the blocks the table
    builds, with the table's layout, and its discrete-time loop the table's sampled block."""
    overrides, block_type, _, _, discrete_type = CASES[case]
    scenario = load_scenario(overrides=overrides)
    loop = add_closed_loop(DiagramBuilder(), scenario, backend="python")
    assert type(loop.controller) is block_type
    assert loop.state_layouts()["controller"] == controller_state_layout(scenario.controller, M)
    if discrete_type is not None:
        sampled = load_scenario(overrides=[*overrides, ("controller.sample_rate", 250.0)])
        wired = add_closed_loop(DiagramBuilder(), sampled, backend="python")
        assert type(wired.blocks["discrete_controller"]) is discrete_type


@pytest.mark.parametrize("case", CASES)
def test_controller_blocks_convert_to_autodiff_and_symbolic(case):
    """Scalar conversion keeps the block's construction (layout, ports) and, for the
    continuous block, its numbers (derivatives and u at a random state and inputs)."""
    overrides, _, _, _, discrete_type = CASES[case]
    scenario = load_scenario(overrides=overrides)
    block = make_controller(scenario, initial_error_input=True)
    blocks = [block]
    if discrete_type is not None:
        sampled = load_scenario(overrides=[*overrides, ("controller.sample_rate", 250.0)])
        blocks.append(make_discrete_controller(sampled))
    for original in blocks:
        for converted in (original.ToAutoDiffXd(), original.ToSymbolic()):
            assert converted.state_layout == original.state_layout
            assert converted.num_input_ports() == original.num_input_ports()
            assert converted.num_output_ports() == original.num_output_ports()

    rng = np.random.default_rng(11)
    autodiff = block.ToAutoDiffXd()
    context, ad_context = block.CreateDefaultContext(), autodiff.CreateDefaultContext()
    z = rng.normal(size=block.state_layout.size)
    context.SetContinuousState(z)
    ad_context.SetContinuousState(z)
    for port in range(block.num_input_ports()):
        value = rng.normal(size=block.get_input_port(port).size())
        block.get_input_port(port).FixValue(context, value)
        autodiff.get_input_port(port).FixValue(ad_context, value)
    expected = block.EvalTimeDerivatives(context).CopyToVector()
    got = [v.value() for v in autodiff.EvalTimeDerivatives(ad_context).CopyToVector()]
    np.testing.assert_allclose(got, expected, rtol=1e-14, atol=1e-14)
    u = block.GetOutputPort("control").Eval(context)
    u_ad = [v.value() for v in autodiff.GetOutputPort("control").Eval(ad_context)]
    np.testing.assert_allclose(u_ad, u, rtol=1e-14, atol=1e-14)
