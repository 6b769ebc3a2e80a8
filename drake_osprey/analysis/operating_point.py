"""Where the closed loop is linearized: :class:`OperatingPoint` and :func:`operating_point`.

An operating point is the loop's state at one time of a simulated run, by block and by the
blocks' named state groups (:mod:`drake_osprey.systems.layout`): the plant's x, the
reference model's x_m, the controller's integrals and e(0), the gust's d_g. It is found by
running the scenario on the chosen backend (``fused`` by default, or ``python``) to that
time with :func:`~drake_osprey.loop.run.simulate_diagram`, and reading the Simulator's
context. The loop is not at an equilibrium there (the reference command and the gust move
it), so the linearization is the frozen-time first-order model about that point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_osprey.loop.backends import DEFAULT_BACKEND, check_backend
from drake_osprey.loop.build import add_closed_loop
from drake_osprey.loop.run import simulate_diagram
from drake_osprey.scenario import Scenario

__all__ = ["OperatingPoint", "operating_point", "resolve_time"]

#: the blocks whose state makes an operating point
BLOCKS_WITH_STATE = ("plant", "reference_model", "controller", "gust")


@dataclass(frozen=True)
class OperatingPoint:
    """The loop's state at ``time`` [s]: ``groups`` maps (block, group) to its values (the
    group's units: state units for x and x_m, output units times s for the integrals, the
    gust length's unit for d_g); ``control`` is the u applied to the plant there [input
    units] and ``output`` the plant's y [output units]; ``backend`` ran the trajectory."""

    time: float
    groups: dict
    control: np.ndarray
    output: np.ndarray
    backend: str

    def block_state(self, block: str, layout) -> np.ndarray:
        """The state vector of ``block`` in the order of ``layout`` (a StateLayout)."""
        parts = []
        for group, size in layout.groups:
            try:
                values = np.asarray(self.groups[(block, group)], dtype=float)
            except KeyError:
                raise ValueError(
                    f"operating point: {block} has no state group {group!r}"
                ) from None
            if values.shape != (size,):
                raise ValueError(f"operating point: {block}.{group} has {values.size} entries")
            parts.append(values)
        return np.concatenate(parts) if parts else np.zeros(0)


def resolve_time(scenario: Scenario, at) -> float:
    """The time [s] that ``at`` names: a number in [0, final_time], or "end" (the end of
    the run: the scenario's final_time). ValueError naming ``at`` otherwise."""
    if isinstance(at, str):
        if at == "end":
            return float(scenario.final_time)
        raise ValueError(f"at: must be a time in s or 'end', got {at!r}")
    try:
        t = float(at)
    except (TypeError, ValueError):
        raise ValueError(f"at: must be a time in s or 'end', got {at!r}") from None
    if not (np.isfinite(t) and 0.0 <= t <= scenario.final_time):
        raise ValueError(f"at: must be in [0, final_time = {scenario.final_time:g}] s, got {at!r}")
    return t


def operating_point(
    scenario: Scenario, at="end", *, backend: str = DEFAULT_BACKEND
) -> OperatingPoint:
    """Runs ``scenario`` on ``backend`` to the time ``at`` names (:func:`resolve_time`) and
    returns the loop's state there."""
    check_backend(backend)
    t = resolve_time(scenario, at)
    builder = DiagramBuilder()
    loop = add_closed_loop(builder, scenario, backend=backend)
    loop.add_loggers(builder)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulate_diagram(diagram, loop, simulator=simulator, final_time=t)
    context = simulator.get_context()
    groups = {}
    fused = loop.internals.fused
    layouts = loop.state_layouts()
    for block in BLOCKS_WITH_STATE:
        if fused is not None:
            sub = fused.system.GetMyContextFromRoot(context)
            z = sub.get_continuous_state_vector().CopyToVector()
            z = z + fused.offset(context)
            values = z[fused.state_slices[block]]
        else:
            sub = loop.blocks[block].GetMyContextFromRoot(context)
            values = sub.get_continuous_state_vector().CopyToVector()
        layout = layouts[block]
        for group, _ in layout.groups:
            groups[(block, group)] = values[layout.slice(group)].copy()
    if ("controller", "initial_error") not in groups and (
        loop.internals.initial_error_latch is not None
    ):
        groups[("controller", "initial_error")] = loop.initial_error(context).copy()
    return OperatingPoint(
        time=t,
        groups=groups,
        control=_signal(loop, "control", context),
        output=_signal(loop, "output", context),
        backend=backend,
    )


def _signal(loop, name: str, root_context) -> np.ndarray:
    """The value of the loop's signal ``name`` in ``root_context``."""
    port = loop.get_output_port(name)
    return np.array(port.Eval(port.get_system().GetMyContextFromRoot(root_context)), dtype=float)
