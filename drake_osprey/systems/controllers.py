"""Which controller blocks a scenario's ``controller.kind`` puts in the loop: one table.

:data:`CONTROLLER_BLOCKS` maps every controller kind to what the loop builds for it:

- ``robust_optimal`` and ``robust``: the robust controller of eq. (23)-(24)
  (:class:`~drake_osprey.systems.robust_controller.RobustOptimalController`, or
  :class:`~drake_osprey.systems.self_tuning_controller.SelfTuningController` when
  ``controller.self_tuning`` is set) drives the plant; with ``controller.sample_rate`` the
  discrete-time :class:`~drake_osprey.systems.discrete_controller.DiscreteRobustController`
  does;
- ``analytic``: the analytic optimal controller of eq. (9)
  (:class:`~drake_osprey.systems.analytic_controller.AnalyticOptimalController`, always in
  the loop) drives the plant; the robust controller still runs beside it (its w_hat is
  logged against the analytic w) and drives nothing; it has no discrete-time form;
- ``lqr``: the model-based baseline
  (:class:`~drake_osprey.systems.lqr_controller.LqrController`, gains from
  :func:`~drake_osprey.systems.lqr_controller.lqr_design` on the design model), which reads
  the plant state x; sampled: :class:`~drake_osprey.systems.lqr_controller.DiscreteLqrController`.

The controllers are designed on ``design`` (Lemma 1's D, the LQR model): the nominal
scenario when the loop's plant is a perturbed one (parametric uncertainty); default the
scenario itself. The block modules are imported only when their block is built, so a run of
the paper's controller does not load the robustness and self-tuning blocks.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

from drake_osprey.scenario import ControllerParameters, Scenario
from drake_osprey.systems.layout import (
    StateLayout,
    controller_layout,
    lqr_layout,
    self_tuning_layout,
)

__all__ = [
    "CONTROLLER_BLOCKS",
    "ControllerBlocks",
    "controller_state_layout",
    "make_controller",
    "make_discrete_controller",
]


@dataclass(frozen=True)
class ControllerBlocks:
    """What the loop builds for one controller kind (see module docstring).

    ``continuous(scenario, design, initial_error_input)``: the continuous-time block named
    ``controller`` in the loop; ``layout(controller, m, initial_error_input)``: its state
    layout; ``discrete(scenario, design)``: the block sampled at ``controller.sample_rate``
    (None: the kind has none); ``reads_plant_state``: the blocks have an input ``state`` (x)
    to connect to the plant's; ``control_source``: (block, output port) of the loop whose u
    drives the plant when the controller is continuous.
    """

    continuous: Callable
    layout: Callable
    discrete: Callable | None
    reads_plant_state: bool
    control_source: tuple[str, str] = ("controller", "control")


def _robust(scenario: Scenario, design: Scenario, initial_error_input: bool):
    if scenario.controller.self_tuning is not None:  # its module is imported only for it
        from drake_osprey.systems.self_tuning_controller import SelfTuningController

        block = SelfTuningController
    else:
        from drake_osprey.systems.robust_controller import RobustOptimalController

        block = RobustOptimalController
    return block(design.lemma1.D, scenario.controller, scenario.weights, initial_error_input)


def _robust_layout(controller: ControllerParameters, m: int, initial_error_input: bool):
    if controller.self_tuning is not None:
        return self_tuning_layout(m, with_initial_error=not initial_error_input)
    return controller_layout(m, with_initial_error=not initial_error_input)


def _discrete_robust(scenario: Scenario, design: Scenario):
    from drake_osprey.systems.discrete_controller import DiscreteRobustController

    return DiscreteRobustController(
        design.lemma1.D, scenario.controller, scenario.weights, scenario.controller.sample_rate
    )


def _lqr(scenario: Scenario, design: Scenario, initial_error_input: bool):
    from drake_osprey.systems.lqr_controller import LqrController, lqr_design

    gains = lqr_design(design.model, scenario.lqr)
    return LqrController(gains.K_x, gains.K_z, initial_error_input)


def _lqr_layout(controller: ControllerParameters, m: int, initial_error_input: bool):
    return lqr_layout(m)  # e(0) is not part of the LQR law (an initial_error input is unused)


def _discrete_lqr(scenario: Scenario, design: Scenario):
    from drake_osprey.systems.lqr_controller import DiscreteLqrController, lqr_design

    gains = lqr_design(design.model, scenario.lqr)
    return DiscreteLqrController(gains.K_x, gains.K_z, scenario.controller.sample_rate)


#: controller kind -> the blocks the loop builds for it (read-only)
CONTROLLER_BLOCKS: Mapping[str, ControllerBlocks] = MappingProxyType(
    {
        "robust_optimal": ControllerBlocks(_robust, _robust_layout, _discrete_robust, False),
        "robust": ControllerBlocks(_robust, _robust_layout, _discrete_robust, False),
        "analytic": ControllerBlocks(
            _robust,
            _robust_layout,
            None,
            False,
            control_source=("analytic_controller", "optimal_control"),
        ),
        "lqr": ControllerBlocks(_lqr, _lqr_layout, _discrete_lqr, True),
    }
)


def _blocks(kind: str) -> ControllerBlocks:
    try:
        return CONTROLLER_BLOCKS[kind]
    except KeyError:
        raise ValueError(
            f"controller.kind: no controller blocks for {kind!r}; kinds: {list(CONTROLLER_BLOCKS)}"
        ) from None


def make_controller(
    scenario: Scenario, design: Scenario | None = None, initial_error_input: bool = False
):
    """The continuous-time controller block of ``scenario.controller.kind`` (the loop's
    ``controller``), designed on ``design`` (default ``scenario``); with
    ``initial_error_input`` it reads e(0) from an input ``initial_error`` instead of
    capturing it at initialization."""
    design = scenario if design is None else design
    block = _blocks(scenario.controller.kind).continuous
    return block(scenario, design, bool(initial_error_input))


def make_discrete_controller(scenario: Scenario, design: Scenario | None = None):
    """The discrete-time controller block of ``scenario.controller.kind`` sampled at
    ``controller.sample_rate`` (Hz), designed on ``design`` (default ``scenario``).
    ValueError when the scenario has no sample rate or its kind no discrete-time form."""
    controller = scenario.controller
    if controller.sample_rate is None:
        raise ValueError(
            "controller.sample_rate: is null; the scenario has no discrete-time controller"
        )
    block = _blocks(controller.kind).discrete
    if block is None:
        kinds = ", ".join(kind for kind, blocks in CONTROLLER_BLOCKS.items() if blocks.discrete)
        raise ValueError(
            f"controller.sample_rate: the discrete-time controller is {kinds} only, "
            f"got kind {controller.kind!r}"
        )
    return block(scenario, scenario if design is None else design)


def controller_state_layout(
    controller: ControllerParameters, m: int, initial_error_input: bool = False
) -> StateLayout:
    """The state layout of the continuous-time controller block that :func:`make_controller`
    builds for ``controller`` (a scenario's ``controller``) with m outputs; e(0) is left out
    of it when the block reads it as an input (``initial_error_input``)."""
    return _blocks(controller.kind).layout(controller, m, bool(initial_error_input))
