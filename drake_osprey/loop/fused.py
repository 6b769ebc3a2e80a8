"""The fastest path: the whole closed loop's symbolic form as one C++ system.

:func:`fuse_closed_loop` builds the closed loop from the Python blocks
(:func:`drake_osprey.loop.closed_loop.build_closed_loop` with ``backend="python"``), converts
the Diagram with ``ToSymbolic()``, and evaluates its time derivatives and every exported
output on symbolic state and time. The resulting expressions (the blocks' own equations,
composed by Drake's wiring) become one ``SymbolicVectorSystem``: one C++ evaluation per
derivative instead of one per block, and no Python at all. What is not continuous
dynamics stays outside, unchanged in meaning:

- the witness functions (u_m switching times, gust onset and end) live in
  :class:`~drake_osprey.loop.compiled.SwitchingTimeWitnesses` and
  :class:`~drake_osprey.loop.compiled.GustWitnesses`, which run per integrator step;
- the controller's e(0) (a zero-derivative state of the Python controller) becomes an
  input held by :class:`~drake_osprey.loop.compiled.InitialErrorLatch`, captured by an
  initialization event exactly like the Python controller's.

The fused Diagram exports the same output ports as ``build_closed_loop`` plus ``signals``
(every exported signal stacked, for one cheap logger).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.symbolic import Expression, MakeVectorVariable, Variable
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, SymbolicVectorSystem

from drake_osprey.loop.closed_loop import EXPORTED_PORTS, build_closed_loop
from drake_osprey.loop.compiled import GustWitnesses, InitialErrorLatch, SwitchingTimeWitnesses
from drake_osprey.scenario import Scenario

__all__ = ["FusedClosedLoop", "fuse_closed_loop"]


@dataclass
class FusedClosedLoop:
    """Handles of a fused closed loop (see module docstring)."""

    scenario: Scenario
    diagram: Diagram
    system: SymbolicVectorSystem
    state_slices: dict  # block name -> slice of the fused state vector
    signal_slices: dict  # exported port name -> slice of the ``signals`` output

    def set_initial_conditions(self, root_context, x0=None, x_m0=None) -> None:
        """Writes x(0) and x_m(0) (default: the scenario's) into ``root_context``."""
        s = self.scenario
        x0 = s.initial_state_vector if x0 is None else np.asarray(x0, float)
        x_m0 = s.reference_model.initial_state_vector(s.model.n) if x_m0 is None else x_m0
        context = self.system.GetMyMutableContextFromRoot(root_context)
        state = context.get_continuous_state_vector().CopyToVector()
        state[self.state_slices["plant"]] = x0
        state[self.state_slices["reference_model"]] = np.asarray(x_m0, float)
        context.SetContinuousState(state)

    def split(self, signals: np.ndarray) -> dict:
        """Splits logged ``signals`` (time-major) into the exported signals."""
        return {name: signals[:, cut] for name, cut in self.signal_slices.items()}


def _state_layout(diagram, loop):
    """Slices of the diagram's continuous state vector owned by each block, found by
    writing markers into each block's own context."""
    context = diagram.CreateDefaultContext()
    layout = {}
    for name in ("plant", "reference_model", "controller", "gust"):
        system = getattr(loop, name)
        sub = system.GetMyMutableContextFromRoot(context)
        size = sub.num_continuous_states()
        context.SetContinuousState(np.zeros(context.num_continuous_states()))
        sub.SetContinuousState(np.arange(1, size + 1, dtype=float))
        full = context.get_continuous_state_vector().CopyToVector()
        where = np.flatnonzero(full)
        if size and not (where.size == size and np.all(np.diff(where) == 1)):
            raise RuntimeError(f"fuse: state of {name!r} is not contiguous")
        layout[name] = slice(int(where[0]), int(where[0]) + size) if size else slice(0, 0)
    return layout


def fuse_closed_loop(
    scenario: Scenario,
    builder: DiagramBuilder | None = None,
    name: str = "osprey_closed_loop_fused",
):
    """Builds the fused closed loop (see module docstring).

    With ``builder``, adds it there and returns a :class:`FusedClosedLoop` whose
    ``diagram`` is the added subsystem; otherwise builds a standalone Diagram.
    """
    python_diagram, loop = build_closed_loop(scenario, backend="python")
    layout = _state_layout(python_diagram, loop)
    m = scenario.model.m
    controller = layout["controller"]
    e0_cut = slice(controller.start + 2 * m, controller.start + 3 * m)

    symbolic = python_diagram.ToSymbolic()
    context = symbolic.CreateDefaultContext()
    total = context.num_continuous_states()
    z = MakeVectorVariable(total, "z")
    t = Variable("t")
    context.SetTime(Expression(t))
    context.SetContinuousState(z)
    with np.errstate(invalid="ignore"):
        derivatives = symbolic.EvalTimeDerivatives(context).CopyToVector()
        outputs = {port: symbolic.GetOutputPort(port).Eval(context) for port in EXPORTED_PORTS}

    keep = np.ones(total, dtype=bool)
    keep[e0_cut] = False  # e(0) is an input from the latch, not integrated
    state_vars = z[keep]
    e0_vars = z[e0_cut]
    signal_slices, stacked, start = {}, [], 0
    for port, values in outputs.items():
        signal_slices[port] = slice(start, start + len(values))
        stacked.extend(values)
        start += len(values)
    distance_index = layout["gust"].start
    stacked.append(Expression(z[distance_index]))  # gust distance for its witnesses
    # new state indices after dropping e(0)
    new_index = np.cumsum(keep) - 1
    # (a block keeps a prefix of its entries: only the controller's e(0) tail is dropped)
    state_slices = {
        block: slice(int(new_index[cut.start]), int(new_index[cut.start]) + int(keep[cut].sum()))
        for block, cut in layout.items()
    }

    inner = DiagramBuilder()
    system = inner.AddNamedSystem(
        "closed_loop_cpp",
        SymbolicVectorSystem(
            time=t,
            state=state_vars,
            input=e0_vars,
            dynamics=derivatives[keep],
            output=np.array(stacked, dtype=object),
        ),
    )
    sizes = [s.stop - s.start for s in signal_slices.values()] + [1]
    demux = inner.AddNamedSystem("signals_split", Demultiplexer(sizes))
    inner.Connect(system.get_output_port(), demux.get_input_port())
    latch = inner.AddNamedSystem("initial_error_latch", InitialErrorLatch(m))
    ports = list(signal_slices)
    inner.Connect(demux.get_output_port(ports.index("output")), latch.GetInputPort("output"))
    inner.Connect(
        demux.get_output_port(ports.index("reference_output")),
        latch.GetInputPort("reference_output"),
    )
    inner.Connect(latch.GetOutputPort("initial_error"), system.get_input_port())
    inner.AddNamedSystem(
        "reference_command_witnesses",
        SwitchingTimeWitnesses(scenario.reference_command.switching_times()),
    )
    gust = inner.AddNamedSystem("gust_witnesses", GustWitnesses(scenario.gust))
    inner.Connect(demux.get_output_port(len(ports)), gust.GetInputPort("distance"))
    for i, port in enumerate(ports):
        inner.ExportOutput(demux.get_output_port(i), port)
    inner.ExportOutput(system.get_output_port(), "signals")
    diagram = inner.Build()
    diagram.set_name(name)
    if builder is not None:
        diagram = builder.AddNamedSystem(name, diagram)
    return FusedClosedLoop(scenario, diagram, system, state_slices, signal_slices)
