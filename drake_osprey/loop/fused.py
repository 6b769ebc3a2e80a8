"""The ``fused`` backend: the closed loop's symbolic form as one C++ system.

:func:`add_fused_loop` builds the loop from the Python blocks (with the same open
connections, exported as inputs), converts that Diagram with ``ToSymbolic()`` and
evaluates its time derivatives and every signal on symbolic state, time and inputs. The
expressions (the blocks' own equations, composed by Drake's wiring) become a
``SymbolicVectorSystem``: one C++ evaluation per derivative, no Python. What is not
continuous dynamics stays outside, unchanged in meaning:

- the witness functions (u_m switching times, gust onset and end) live in
  :class:`~drake_osprey.systems.witnesses.SwitchingTimeWitnesses` and
  :class:`~drake_osprey.systems.witnesses.GustWitnesses` (d_g read from the state);
- the controller's e(0) is an input held by an
  :class:`~drake_osprey.systems.witnesses.InitialValueLatch`, captured at initialization
  exactly like the Python controller's.

The C++ state is the deviation z' = z - z(0) of the blocks' state z from its initial value
(the scenario's x(0) and x_m(0), or a drawn x(0) latched at initialization), so a default
context (z' = 0) starts where the scenario says. Signals that depend on an open input go
to separate stateless systems, grouped by the inputs they read, so Drake sees no false
algebraic loop through the open connections.
"""

from __future__ import annotations

import numpy as np
from pydrake.symbolic import Expression, MakeVectorVariable, Variable
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, Multiplexer, SymbolicVectorSystem

from drake_osprey.loop.fused_state import Derive, FusedInternals
from drake_osprey.loop.lean import add_lean_loop
from drake_osprey.loop.ports import CONNECTIONS, SIGNALS, ClosedLoop, LoopInternals
from drake_osprey.loop.python import add_initial_state_source, block_state_slices, python_diagram
from drake_osprey.scenario import Scenario
from drake_osprey.symbolic.affine import flatten_affine
from drake_osprey.symbolic.codegen import Untranslatable
from drake_osprey.symbolic.extract import symbolic_form
from drake_osprey.symbolic.readout import NumpyReadout
from drake_osprey.systems.witnesses import (
    GustWitnesses,
    InitialValueLatch,
    SwitchingTimeWitnesses,
)

__all__ = ["FusedInternals", "add_fused_loop"]


def _reads(expressions, variables) -> bool:
    """True when any expression contains any of ``variables``."""
    return any(_as_expression(e).GetVariables().include(v) for e in expressions for v in variables)


def _as_expression(value) -> Expression:
    return value if isinstance(value, Expression) else Expression(value)


def _stateless(time, inputs, outputs, name):
    """A SymbolicVectorSystem without dynamics (one inert state: Drake 1.51 aborts in
    SymbolicVectorSystem::DoCalcTimeDerivatives for a system without state inside a
    continuous diagram)."""
    inert = MakeVectorVariable(1, f"{name}_inert")
    return SymbolicVectorSystem(
        time=time,
        state=inert,
        input=inputs,
        dynamics=np.array([0.0 * inert[0]], dtype=object),
        output=outputs,
    )


def add_fused_loop(
    builder,
    scenario: Scenario,
    connections,
    distribution,
    design=None,
    prefix="",
    lean=False,
    lean_moments=True,
):
    """Adds the fused loop (see module docstring) and returns its :class:`ClosedLoop`.

    ``lean``: no signal output ports (for :func:`~drake_osprey.loop.run.simulate`
    without ``customize``): just the core, its witnesses and the e(0) latch, so no
    readout is evaluated during the run (the signals come from the logged z' after it).
    Applies to a closed loop with a fixed x(0) whose signals translate; otherwise the
    full loop is built. The lean core then also carries the run's integrals
    M = int s s^T dt, s = [e; u], as states of its own (scaled as in
    :mod:`~drake_osprey.loop.quadrature`, so they ride on the steps z' chooses), and the
    RMS, MSE and J come from them; ``lean_moments=False`` leaves them out (the signals'
    trapezoid over the steps then stands in; for benchmarks/lean_quadrature.py)."""
    diagram, blocks = python_diagram(scenario, connections, design)
    state_slices = block_state_slices(diagram, blocks)
    model = scenario.model
    n, m = model.n, model.m
    z0 = diagram.CreateDefaultContext().get_continuous_state_vector().CopyToVector()
    z_dev = MakeVectorVariable(len(z0), "z")  # z' = z - z(0)
    e0 = MakeVectorVariable(m, "e0")  # from the latch, as the controller's input
    x0 = MakeVectorVariable(n, "x0") if distribution is not None else None
    t = Variable("t")
    offset = np.array(z0, dtype=object)
    if x0 is not None:
        offset[state_slices["plant"]] = x0
    with np.errstate(invalid="ignore"):  # flags left by Drake's C++ (NaN placeholders)
        z_full = z_dev + offset
    open_vars = {
        connection: MakeVectorVariable(diagram.GetInputPort(connection).size(), connection)
        for connection in CONNECTIONS
        if not connections[connection]
    }
    form = symbolic_form(
        diagram,
        t,
        z_full,
        inputs={"initial_error": e0, **open_vars},
        outputs=tuple(SIGNALS),
    )
    derivatives, signals = form.derivatives, form.outputs

    def name(base):
        return f"{prefix}{base}"

    inner = DiagramBuilder()
    latched = [("initial_error", e0)] + ([("initial_state", x0)] if x0 is not None else [])
    core_inputs = latched + [(c, v) for c, v in open_vars.items()]
    groups = _signal_groups(signals, open_vars)
    # The core's output is z' only: reading d_g (the gust witness) or the state for the
    # logger then costs no signal evaluation. The signals are separate stateless systems
    # (evaluated only when a port is read); those that read no open input are computed
    # after the run from the same expressions (readout.NumpyReadout), not logged.
    core_out = [("raw_state", z_dev)]
    derived = None
    if frozenset() in groups:
        parameters = [("e0", e0)] + ([("x0", x0)] if x0 is not None else [])
        closed = {s: signals[s] for s in groups[frozenset()]}
        try:
            derived = NumpyReadout(t, z_dev, parameters, closed)
        except Untranslatable:
            derived = None
    if lean and not open_vars and x0 is None and derived is not None:
        # the lean loop's few systems go straight into the caller's builder: a Diagram
        # around them makes every state access and cache invalidation one level deeper
        # (benchmarks/diagram_depth.py measures the cost)
        lean_loop = add_lean_loop(
            builder,
            scenario,
            t,
            z_dev,
            e0,
            derivatives,
            signals,
            state_slices,
            z0,
            derived,
            prefix,
            lean_moments,
        )
        if lean_loop is not None:
            return lean_loop(connections)
    core_input = np.concatenate([v for _, v in core_inputs])
    core = inner.AddNamedSystem(
        "closed_loop_cpp",
        SymbolicVectorSystem(
            time=t,
            state=z_dev,
            input=core_input,
            dynamics=flatten_affine(derivatives, list(z_dev) + list(core_input)),
            output=np.concatenate([np.asarray(e, dtype=object) for _, e in core_out]),
        ),
    )
    systems = [(core, core_inputs, core_out)]
    for i, (group, names) in enumerate(sorted(groups.items(), key=lambda kv: sorted(kv[0]))):
        inputs = [("raw_state", z_dev)] + latched + [(c, open_vars[c]) for c in sorted(group)]
        outs = [(s, signals[s]) for s in names]
        readout = inner.AddNamedSystem(
            f"signals_cpp_{i}",
            _stateless(t, np.concatenate([v for _, v in inputs]), _stack(outs), f"r{i}"),
        )
        systems.append((readout, inputs, outs))

    # split every system's output into named ports
    ports, log_sources = {}, []
    for k, (system, _, outs) in enumerate(systems):
        demux = inner.AddNamedSystem(f"split_{k}", Demultiplexer([len(e) for _, e in outs]))
        inner.Connect(system.get_output_port(), demux.get_input_port())
        cuts, start = {}, 0
        for j, (label, values) in enumerate(outs):
            ports[label] = demux.get_output_port(j)
            cuts[label] = slice(start, start + len(values))
            start += len(values)
        stacked = "signals" if k == 0 else f"signals_{k}"
        inner.ExportOutput(system.get_output_port(), stacked)
        logged = {s: c for s, c in cuts.items() if s in SIGNALS}
        if derived is not None and set(logged) <= set(derived.slices):
            continue  # computed after the run from the logged z'
        log_sources.append((stacked, logged))

    # latches, open inputs, witnesses
    e0_latch = inner.AddNamedSystem("initial_error_latch", InitialValueLatch(m))
    x0_latch = None
    if x0 is not None:
        draw = add_initial_state_source(
            inner, distribution, scenario.initial_state_vector, lambda s: s
        )
        # latched first, so that the e(0) latch sees y(0) of the drawn x(0)
        x0_latch = inner.AddNamedSystem("initial_state_latch", InitialValueLatch(n, True))
        inner.Connect(draw, x0_latch.GetInputPort("plus"))
    sources = {"initial_error": e0_latch.GetOutputPort("value"), "raw_state": ports["raw_state"]}
    if x0_latch is not None:
        sources["initial_state"] = x0_latch.GetOutputPort("value")
    exported = set()
    for system, inputs, _ in systems:
        mux = inner.AddSystem(Multiplexer([len(v) for _, v in inputs]))
        inner.Connect(mux.get_output_port(), system.get_input_port())
        for j, (label, _) in enumerate(inputs):
            if label in sources:
                inner.Connect(sources[label], mux.get_input_port(j))
            elif label in exported:
                inner.ConnectInput(label, mux.get_input_port(j))
            else:
                inner.ExportInput(mux.get_input_port(j), label)
                exported.add(label)
    # e(0) = (y seen by the controller) - (y_m seen by it)
    for latch_port, connection in (("plus", "output_feedback"), ("minus", "reference_output")):
        if connections[connection]:
            inner.Connect(ports[CONNECTIONS[connection][0]], e0_latch.GetInputPort(latch_port))
        else:
            inner.ConnectInput(connection, e0_latch.GetInputPort(latch_port))
    inner.AddNamedSystem(
        "reference_command_witnesses",
        SwitchingTimeWitnesses(scenario.reference_command.switching_times()),
    )
    gust = inner.AddNamedSystem(
        "gust_witnesses", GustWitnesses(scenario.gust, len(z_dev), state_slices["gust"].start)
    )
    inner.Connect(ports["raw_state"], gust.GetInputPort("state"))
    for signal in SIGNALS:
        inner.ExportOutput(ports[signal], signal)
    diagram = inner.Build()
    diagram.set_name(name("osprey_closed_loop_fused"))
    diagram = builder.AddNamedSystem(name("osprey_closed_loop_fused"), diagram)
    fused = FusedInternals(
        core, state_slices, np.array(z0, dtype=float), x0_latch, len(systems) - 1
    )
    if derived is not None:
        log_sources.insert(0, ("signals", Derive(derived, e0_latch, x0_latch)))
    internals = LoopInternals(
        outputs={s: diagram.GetOutputPort(s) for s in SIGNALS},
        inputs={c: diagram.GetInputPort(c) for c in open_vars},
        log_sources=[(diagram.GetOutputPort(p), cuts) for p, cuts in log_sources],
        fused=fused,
        initial_error_latch=e0_latch,
        initial_state_latch=x0_latch,
    )
    return ClosedLoop(
        scenario=scenario,
        backend="fused",
        connections=connections,
        internals=internals,
        system=diagram,
        initial_state_distribution=distribution,
    )


def _stack(outs):
    return np.concatenate([np.asarray(e, dtype=object) for _, e in outs])


def _signal_groups(signals: dict, open_vars: dict) -> dict:
    """frozenset of open connections a signal reads -> the signals that read exactly those."""
    groups: dict = {}
    for signal, values in signals.items():
        reads = frozenset(c for c, v in open_vars.items() if _reads(values, v))
        groups.setdefault(reads, []).append(signal)
    return groups
