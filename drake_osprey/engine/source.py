"""The generated source of the paper's continuous loop: :func:`loop_source`.

The Python blocks' Diagram (:func:`~drake_osprey.loop.python.python_diagram`, the one the
``fused`` backend converts) in symbolic form (:func:`~drake_osprey.symbolic.extract
.symbolic_form`) on symbolic time t, state z (the blocks' own state, not a deviation) and
e(0): its time derivatives become ``rhs``, every signal of
:data:`~drake_osprey.loop.ports.SIGNALS` ``signals``, and the gust end
(:func:`drake_osprey.equations.gust_end_guard` on the symbolic d_g, eq. 51) ``guard``.
"""

from __future__ import annotations

import hashlib

import numpy as np
from pydrake.symbolic import Expression, MakeVectorVariable, Variable

from drake_osprey.engine.code import MOMENTS, LoopSource, identity, module_text
from drake_osprey.engine.code import integrands as integrand_source
from drake_osprey.equations import gust_end_guard
from drake_osprey.loop.ports import SIGNALS
from drake_osprey.loop.python import block_state_slices, python_diagram
from drake_osprey.symbolic.codegen import SourceWriter, Untranslatable
from drake_osprey.symbolic.extract import symbolic_form
from drake_osprey.systems.controllers import controller_state_layout
from drake_osprey.systems.layout import gust_layout, plant_layout, reference_model_layout

__all__ = ["loop_source"]


def loop_source(scenario) -> LoopSource:
    """The generated source of ``scenario``'s continuous loop (no imperfections, all
    connections closed). Raises :class:`~drake_osprey.symbolic.codegen.Untranslatable`
    for what it cannot express."""
    model = scenario.model
    n, m = model.n, model.m
    diagram, blocks = python_diagram(scenario)
    layout = block_state_slices(diagram, blocks)
    default = diagram.CreateDefaultContext()
    if default.num_discrete_state_groups() or default.num_abstract_states():
        raise Untranslatable("the loop has discrete or abstract state")
    z0 = default.get_continuous_state_vector().CopyToVector()
    z = MakeVectorVariable(len(z0), "z")
    e0 = MakeVectorVariable(m, "e0")
    t = Variable("t")
    form = symbolic_form(diagram, t, z, inputs={"initial_error": e0}, outputs=tuple(SIGNALS))
    derivatives, signals = form.derivatives, form.outputs
    names = {v.get_id(): f"z[{i}]" for i, v in enumerate(z)}
    names.update({v.get_id(): f"p[{j}]" for j, v in enumerate(e0)})
    names[t.get_id()] = "t"

    rhs = SourceWriter(names)
    rhs_out = [rhs.expression(d) for d in derivatives]
    readout = SourceWriter(names)
    signal_out, signal_slices, start = [], {}, 0
    for signal, values in signals.items():
        signal_out += [readout.expression(v) for v in values]
        signal_slices[signal] = slice(start, start + len(values))
        start += len(values)
    integrands = integrand_source(names, [signals[s] for s in MOMENTS])
    gust_index = layout["gust"].start
    has_guard = bool(scenario.gust.enabled)
    guard = SourceWriter(names)
    guard_out = guard.expression(gust_end_guard(scenario.gust, Expression(z[gust_index])))
    sizes = dict(
        N_STATE=len(z0),
        N_SIGNALS=start,
        N_INTEGRANDS=len(integrands[1]),
        DISCRETE_START=len(z0),
        N_DISCRETE=0,
        NOISE_START=len(z0),
        N_NOISE=0,
    )
    text = module_text(
        sizes,
        (rhs, rhs_out),
        (readout, signal_out),
        (guard, guard_out),
        (SourceWriter(names), []),
        identity(names, z),
        integrands,
    )
    entry_names = [""] * len(z0)
    layouts = {
        "plant": plant_layout(model),
        "reference_model": reference_model_layout(n),
        # python_diagram's controller reads e(0) from its "initial_error" input
        "controller": controller_state_layout(scenario.controller, m, True),
        "gust": gust_layout(),
    }
    for block, cut in layout.items():
        entry_names[cut] = layouts[block].entry_names()
    return LoopSource(
        text=text,
        digest=hashlib.sha256(text.encode()).hexdigest(),
        z0=np.array(z0, dtype=float),
        state_slices=dict(layout),
        signal_slices=signal_slices,
        entry_names=tuple(entry_names),
        has_gust_guard=has_guard,
        m=m,
    )
