"""The ``python`` backend: the paper's loop as Python LeafSystems wired in a builder.

:func:`add_python_blocks` adds the blocks (plant, gust, reference command and model, the
controller and the analytic controller of eq. 8-9) and wires every connection of
:data:`~drake_osprey.loop.ports.CONNECTIONS` that is not left open;
:func:`add_python_loop` is the backend of :func:`~drake_osprey.loop.build.add_closed_loop`;
:func:`python_diagram` is the same blocks as a Diagram of their own, the one that the
``fused`` backend and the compiled engine convert to symbolic form.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import AffineSystem, MatrixGain, PassThrough, RandomSource

from drake_osprey.loop.ports import (
    CONNECTIONS,
    SIGNALS,
    ClosedLoop,
    LoopInternals,
    connection_flags,
)
from drake_osprey.scenario import Scenario
from drake_osprey.systems.analytic_controller import AnalyticOptimalController
from drake_osprey.systems.controllers import CONTROLLER_BLOCKS, make_controller
from drake_osprey.systems.gust import DiscreteGust
from drake_osprey.systems.plant import AircraftPlant
from drake_osprey.systems.reference_command import ReferenceCommand
from drake_osprey.systems.reference_model import ReferenceModel
from drake_osprey.systems.witnesses import InitialValueLatch

__all__ = [
    "add_initial_state_source",
    "add_python_blocks",
    "add_python_loop",
    "block_state_slices",
    "python_diagram",
]


def add_python_blocks(
    builder,
    scenario: Scenario,
    connections: dict,
    name=lambda s: s,
    initial_state_input=False,
    initial_error_input=False,
    design: Scenario | None = None,
):
    """The Python LeafSystems of the loop, wired in ``builder`` except the open
    connections. Returns (blocks, outputs, inputs, seen): each open connection gets a
    ``PassThrough`` whose input is the one port standing for all its consumers; ``seen``
    maps each connection to the output port its consumers read. ``design``: the scenario
    the controllers are designed on (D of Lemma 1, the LQR model); default ``scenario``."""
    model = scenario.model
    n = model.n
    factors = scenario.lemma1  # the true plant's, for the analytic (full-knowledge) controller
    design = scenario if design is None else design
    kind = CONTROLLER_BLOCKS[scenario.controller.kind]
    blocks = {
        "plant": AircraftPlant(model, scenario.initial_state_vector, initial_state_input),
        "reference_model": ReferenceModel(scenario.reference_model, model.C_matrix),
        "controller": make_controller(scenario, design, initial_error_input),
        "analytic_controller": AnalyticOptimalController(
            model,
            scenario.reference_model,
            scenario.weights,
            tuple(factors),
            # a drawn plant's A and B are run-time inputs of the generated code: so are
            # the matrices of eq. (8) that follow them
            model_parameters=bool(scenario.imperfections.parameter_uncertainty),
        ),
        "reference_command": ReferenceCommand(scenario.reference_command),
        "gust": DiscreteGust(scenario.gust, n),
    }
    selector = np.zeros((1, n))
    selector[0, scenario.gust.velocity_index] = 1.0
    blocks["velocity_selector"] = MatrixGain(selector)
    blocks = {key: builder.AddNamedSystem(name(key), system) for key, system in blocks.items()}
    if kind.reads_plant_state:
        builder.Connect(
            blocks["plant"].GetOutputPort("state"), blocks["controller"].GetInputPort("state")
        )

    def out(block, port):
        return blocks[block].GetOutputPort(port)

    outputs = {signal: out(*source) for signal, source in SIGNALS.items()}
    outputs["control"] = out(*kind.control_source)  # the u that drives the plant
    builder.Connect(out("plant", "state"), blocks["velocity_selector"].get_input_port())
    builder.Connect(blocks["velocity_selector"].get_output_port(), blocks["gust"].get_input_port())
    builder.Connect(out("plant", "state"), blocks["analytic_controller"].GetInputPort("state"))
    builder.Connect(
        out("reference_model", "reference_state"),
        blocks["analytic_controller"].GetInputPort("reference_state"),
    )
    inputs, seen = {}, {}
    for connection, (signal, consumers) in CONNECTIONS.items():
        source = outputs[signal]
        if not connections[connection]:
            size = source.size()
            entry = builder.AddNamedSystem(name(f"{connection}_entry"), PassThrough(size))
            inputs[connection] = entry.get_input_port()
            source = entry.get_output_port()
        seen[connection] = source
        for block, port in consumers:
            builder.Connect(source, blocks[block].GetInputPort(port))
    return blocks, outputs, inputs, seen


def add_initial_state_source(builder, distribution, center, name):
    """RandomSource -> x(0) = offset + scale * sample (feedthrough). Returns its output."""
    kind = {"uniform": RandomDistribution.kUniform, "gaussian": RandomDistribution.kGaussian}
    n = len(center)
    # The sample is latched at Initialize, so later periodic draws are never read.
    source = builder.AddNamedSystem(
        name("initial_state_random_source"),
        RandomSource(kind[distribution.kind], n, math.inf),
    )
    scale, offset = distribution.affine(center)
    affine = builder.AddNamedSystem(
        name("initial_state_draw"),
        AffineSystem(D=np.diag(scale), y0=offset),
    )
    builder.Connect(source.get_output_port(), affine.get_input_port())
    return affine.get_output_port()


def add_python_loop(builder, scenario, connections, distribution, design=None, prefix=""):
    """The ``python`` backend of :func:`~drake_osprey.loop.build.add_closed_loop`: the
    blocks in ``builder`` (names prefixed by ``prefix``) and, with ``distribution``, the
    RandomSource draw of x(0) and the latches of x(0) and e(0)."""

    def name(base: str) -> str:
        return f"{prefix}{base}"

    random_x0 = distribution is not None
    blocks, outputs, inputs, seen = add_python_blocks(
        builder, scenario, connections, name, random_x0, random_x0, design
    )
    latch = e0_latch = None
    if random_x0:
        # The plant copies the draw into x at Initialize (an unrestricted update, applied
        # first); a latch records the draw; e(0) is latched after it, from the new y.
        draw = add_initial_state_source(builder, distribution, scenario.initial_state_vector, name)
        builder.Connect(draw, blocks["plant"].get_initial_state_input_port())
        latch = builder.AddNamedSystem(
            name("initial_state_latch"), InitialValueLatch(scenario.model.n, True)
        )
        builder.Connect(draw, latch.GetInputPort("plus"))
        e0_latch = builder.AddNamedSystem(
            name("initial_error_latch"), InitialValueLatch(scenario.model.m)
        )
        builder.Connect(seen["output_feedback"], e0_latch.GetInputPort("plus"))
        builder.Connect(seen["reference_output"], e0_latch.GetInputPort("minus"))
        builder.Connect(
            e0_latch.GetOutputPort("value"),
            blocks["controller"].get_initial_error_input_port(),
        )
    outputs = dict(outputs)
    return ClosedLoop(
        scenario=scenario,
        backend="python",
        connections=connections,
        internals=LoopInternals(
            outputs=outputs,
            inputs=inputs,
            log_sources=[(port, {signal: slice(None)}) for signal, port in outputs.items()],
            initial_state_latch=latch,
            initial_error_latch=e0_latch,
        ),
        blocks=blocks,
        initial_state_distribution=distribution,
    )


def block_state_slices(diagram, blocks) -> dict:
    """Block name -> slice of ``diagram``'s continuous state vector it owns (plant,
    reference model, controller, gust), found by writing markers into each block's own
    context."""
    context = diagram.CreateDefaultContext()
    layout = {}
    for name in ("plant", "reference_model", "controller", "gust"):
        sub = blocks[name].GetMyMutableContextFromRoot(context)
        size = sub.num_continuous_states()
        context.SetContinuousState(np.zeros(context.num_continuous_states()))
        sub.SetContinuousState(np.arange(1, size + 1, dtype=float))
        where = np.flatnonzero(context.get_continuous_state_vector().CopyToVector())
        if not (where.size == size and np.all(np.diff(where) == 1)):
            raise RuntimeError(f"fuse: state of {name!r} is not contiguous")
        layout[name] = slice(int(where[0]), int(where[0]) + size)
    return layout


def python_diagram(scenario: Scenario, connections: dict | None = None, design=None):
    """The Python blocks of the loop as a Diagram of their own, for symbolic conversion:
    every signal exported as an output port, every open connection and the controller's
    e(0) ("initial_error") as input ports. Returns (diagram, blocks)."""
    connections = connection_flags(None) if connections is None else connections
    builder = DiagramBuilder()
    blocks, outputs, inputs, _ = add_python_blocks(
        builder, scenario, connections, initial_error_input=True, design=design
    )
    for signal, port in outputs.items():
        builder.ExportOutput(port, signal)
    for connection, port in inputs.items():
        builder.ExportInput(port, connection)
    builder.ExportInput(blocks["controller"].get_initial_error_input_port(), "initial_error")
    return builder.Build(), blocks
