"""The generated source of the loop with imperfections: :func:`imperfect_loop_source`.

The Diagram that :func:`~drake_osprey.loop.build.add_closed_loop` builds for a scenario with
imperfections or a discrete-time controller (``python`` backend, :func:`imperfect_diagram`)
in symbolic form: its time derivatives, its periodic discrete update and initialization
events, every logged signal. The numeric parameters of its blocks (h = 1 / f_s, the Pade
T, tau and rate limits, saturation limits, U_ds, perturbed A and B) stay inputs p of the
code (:func:`run_parameters`), so a sweep of magnitudes compiles once. A true transport
delay (:class:`~drake_osprey.systems.transport_delay.TransportDelay`, abstract state) is
cut out of the Diagram: its output becomes entries of z that the integrator fills from a
recorded history (``delay_parts``), its input the generated ``record``; its T and initial
value are run-time inputs too (:func:`run_inputs`).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np
from pydrake.symbolic import Expression, MakeVectorVariable, Variable
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import PassThrough

from drake_osprey.engine.code import MOMENTS, LoopSource, module_text
from drake_osprey.engine.code import integrands as integrand_source
from drake_osprey.equations import gust_end_guard
from drake_osprey.loop.build import add_closed_loop
from drake_osprey.loop.simulator import state_entry_names
from drake_osprey.symbolic.codegen import SourceWriter, Untranslatable
from drake_osprey.symbolic.extract import symbolic_form

__all__ = [
    "TransportDelays",
    "imperfect_diagram",
    "imperfect_loop_source",
    "parameter_owners",
    "run_inputs",
    "run_parameter_groups",
    "run_parameters",
]


#: the loop's blocks that may be a transport delay, in the order of their z entries
DELAY_LABELS = ("measurement_delay", "input_delay")


@dataclass(frozen=True)
class TransportDelays:
    """The transport delays cut out of an :func:`imperfect_diagram`: their labels, T (s),
    widths (entries) and the signal before t = 0 of each (stacked)."""

    labels: tuple = ()
    delays: tuple = ()
    widths: tuple = ()
    before: tuple = ()


def _cut_transport_delays(builder, loop) -> tuple[TransportDelays, dict]:
    """Replaces every TransportDelay of ``loop`` by a PassThrough fed from an exported
    input ``delayed_<j>`` and exports the signal it delayed as ``delay_signal_<j>``.
    Returns (the delays, {the delay's output port: the PassThrough's})."""
    from drake_osprey.systems.transport_delay import TransportDelay

    found, moved = TransportDelays(), {}
    for label in DELAY_LABELS:
        block = loop.blocks.get(label)
        if not isinstance(block, TransportDelay):
            continue
        connections = builder.connection_map()
        consumers = [key for key, source in connections.items() if source[0] is block]
        feeder, index = connections[(block, block.get_input_port().get_index())]
        j, width = len(found.labels), block.get_input_port().size()
        found = TransportDelays(
            found.labels + (label,),
            found.delays + (block.delay,),
            found.widths + (width,),
            found.before + tuple(float(v) for v in block.initial_value),
        )
        output = block.get_output_port()
        builder.RemoveSystem(block)
        stand_in = builder.AddNamedSystem(label, PassThrough(width))
        loop.blocks[label] = stand_in
        for system, port in consumers:
            builder.Connect(stand_in.get_output_port(), system.get_input_port(port))
        builder.ExportInput(stand_in.get_input_port(), f"delayed_{j}")
        builder.ExportOutput(feeder.get_output_port(index), f"delay_signal_{j}")
        moved[output] = stand_in.get_output_port()
    return found, moved


def imperfect_diagram(scenario):
    """The loop that :func:`~drake_osprey.loop.build.add_closed_loop` builds for a scenario
    with imperfections (``python`` backend: the blocks themselves), with the seeded
    ``RandomSource`` and its ``noise_std`` gain replaced by an input port ``noise`` (the
    held sample times noise_std: the engine scales its table at run time, so the noise level
    is not in the code), every transport delay cut out (:func:`_cut_transport_delays`) and
    every logged signal exported. Returns (diagram, loop, {signal: (output port name,
    slice)}, :class:`TransportDelays`)."""
    builder = DiagramBuilder()
    loop = add_closed_loop(builder, scenario, backend="python")
    sources = loop.signal_sources()
    delays, moved = _cut_transport_delays(builder, loop)
    sources = {s: (moved.get(port, port), cut) for s, (port, cut) in sources.items()}
    if "sensor_noise" in loop.blocks:
        builder.RemoveSystem(loop.blocks["sensor_noise"])
        builder.RemoveSystem(loop.blocks["sensor_noise_std"])
        builder.ExportInput(loop.blocks["sensor_noise_adder"].get_input_port(1), "noise")
    ports, readout = {}, {}
    for signal, (port, cut) in sources.items():
        key = (port.get_system().get_name(), port.get_name())
        if key not in ports:
            ports[key] = f"log_{len(ports)}"
            builder.ExportOutput(port, ports[key])
        readout[signal] = (ports[key], cut)
    return builder.Build(), loop, readout, delays


def _continuous_names(diagram, loop) -> list[str]:
    """A name for every continuous state entry (the Drake path's divergence monitor's)."""
    return list(state_entry_names(diagram, loop)[0])


def _owner_slices(diagram) -> dict:
    """System name -> slice of the continuous state it owns (Drake stacks the subsystems'
    states in their order)."""
    slices, start = {}, 0
    for system in diagram.GetSystems():
        size = system.num_continuous_states()
        if size:
            slices[system.get_name()] = slice(start, start + size)
            start += size
    return slices


def _evaluate_symbolic(diagram, N, nc, groups, nn, readout, parameter_groups=(), widths=()):
    """The Diagram's symbolic form on symbolic t, z = [continuous, discrete groups, noise,
    delayed signals (``widths``)] and q (the numeric parameter groups ``parameter_groups``,
    stacked): (z, t, q, derivatives, {exported port: values}, discrete update, z after the
    initialization events)."""
    nd = sum(groups)
    default = diagram.CreateDefaultContext()
    parameters, q = {}, []
    for g in parameter_groups:
        parameters[g] = MakeVectorVariable(default.get_numeric_parameter(g).size(), f"q{g}_")
        q += list(parameters[g])
    z = MakeVectorVariable(N, "z")
    t = Variable("t")
    discrete, start = [], nc
    for size in groups:
        discrete.append(z[start : start + size])
        start += size
    inputs = {"noise": z[nc + nd : nc + nd + nn]} if nn else {}
    start += nn
    for j, width in enumerate(widths):
        inputs[f"delayed_{j}"] = z[start : start + width]
        start += width
    outputs = [name for name, _ in readout.values()]
    outputs += [f"delay_signal_{j}" for j in range(len(widths))]
    form = symbolic_form(
        diagram,
        t,
        z[:nc],
        discrete_state=discrete,
        inputs=inputs or None,
        parameters=parameters,
        outputs=tuple(dict.fromkeys(outputs)),
        update=bool(nd),
        initialization=True,
    )
    initial = form.initial + list(z[nc + nd :])
    return z, t, q, form.derivatives, form.outputs, form.update or [], initial


def parameter_owners(diagram) -> list:
    """The subsystem that owns each numeric parameter group of ``diagram``'s context (Drake
    stacks the subsystems' groups in their order)."""
    owners = []
    for system in diagram.GetSystems():
        owners += [system] * system.num_numeric_parameter_groups()
    return owners


def run_parameter_groups(diagram, loop, scenario) -> tuple:
    """The numeric parameter groups that are run-time inputs p of the generated code: all
    of them (the blocks declare as parameters exactly the magnitudes a study sweeps: h,
    Pade T, tau and rates, saturation limits, U_ds, A and B), except the plant's A and B
    when the scenario has no parametric uncertainty (they stay constants, so the nominal
    model's zeros fold away)."""
    plant = loop.blocks["plant"]
    keep_plant = bool(scenario.imperfections.parameter_uncertainty)
    return tuple(
        g for g, owner in enumerate(parameter_owners(diagram)) if keep_plant or owner is not plant
    )


def run_inputs(scenario, source: LoopSource) -> tuple[np.ndarray, float | None, TransportDelays]:
    """(p, sample period, transport delays) of a run of ``source``'s code, all read from
    the scenario's own :func:`imperfect_diagram` (its blocks are the one source of these
    numbers): p its numeric parameter groups ``source.parameter_groups`` stacked (h = 1 /
    f_s, Pade T, tau, rate and saturation limits, U_ds x gust factor, perturbed A and B),
    the period (s) of its periodic discrete update (None when the loop has no discrete
    state), its transport delays' T and initial values."""
    groups = source.parameter_groups
    if not groups and source.sample_period is None and not source.delay_widths:
        return np.zeros(1), None, TransportDelays()  # nothing to read: no Diagram needed
    diagram, _, _, delays = imperfect_diagram(scenario)
    if delays.widths != source.delay_widths:
        raise ValueError(
            f"delays: the code was generated for transport delays of widths "
            f"{source.delay_widths}, this scenario has {delays.widths}"
        )
    period = None
    if source.sample_period is not None:
        period = float(diagram.GetUniquePeriodicDiscreteUpdateAttribute().period_sec())
    return _parameter_values(diagram.CreateDefaultContext(), groups), period, delays


def run_parameters(scenario, source: LoopSource) -> np.ndarray:
    """p of a run of ``source``'s code (:func:`run_inputs`)."""
    return run_inputs(scenario, source)[0]


def _parameter_values(context, groups: tuple) -> np.ndarray:
    """The numeric parameter groups ``groups`` of ``context``, stacked (p; at least one
    entry, the generated code's p is never empty)."""
    if not groups:
        return np.zeros(1)
    return np.concatenate(
        [context.get_numeric_parameter(g).CopyToVector() for g in groups]
    ).astype(float)


def state_layout(diagram, default, noise_entries: int = 0):
    """How the engine's state z = [x_c; x_d; noise] lays out ``diagram``'s state: the
    number of continuous states, the sizes of the discrete groups, the period (s) of its one
    periodic discrete update (None without discrete state), and z at the ``default``
    context, with ``noise_entries`` zeros for the held noise samples."""
    nc = default.num_continuous_states()
    groups = [
        default.get_discrete_state(g).size() for g in range(default.num_discrete_state_groups())
    ]
    period = None
    if sum(groups):
        attribute = diagram.GetUniquePeriodicDiscreteUpdateAttribute()
        if attribute is None or attribute.offset_sec() != 0.0:
            raise Untranslatable("the discrete updates are not one periodic event at offset 0")
        period = float(attribute.period_sec())
    z0 = np.zeros(nc + sum(groups) + noise_entries)
    z0[:nc] = default.get_continuous_state_vector().CopyToVector()
    start = nc
    for g, size in enumerate(groups):
        z0[start : start + size] = default.get_discrete_state(g).CopyToVector()
        start += size
    return nc, groups, period, z0


def imperfect_loop_source(scenario) -> LoopSource:
    """The generated source of the imperfect loop (:func:`imperfect_diagram`): the time
    derivatives, the periodic discrete update (``EvalUniquePeriodicDiscreteUpdate``: the
    discrete-time controller of eq. 23-24 and the ``SampledDelay`` buffers), the
    initialization events (``ExecuteInitializationEvents``: e(0), u(0)) and every logged
    signal, all evaluated on the converted Diagram's symbolic context."""
    diagram, loop, readout, delays = imperfect_diagram(scenario)
    default = diagram.CreateDefaultContext()
    if default.num_abstract_states():
        raise Untranslatable("the imperfect loop has abstract state")
    nn = scenario.model.m if "sensor_noise" in loop.blocks else 0
    nc, groups, period, z0 = state_layout(diagram, default, nn)
    z0 = np.concatenate([z0, delays.before])  # the delayed signals before t = 0
    nd = sum(groups)
    nq = sum(delays.widths)
    N = nc + nd + nn + nq
    parameter_groups = run_parameter_groups(diagram, loop, scenario)
    try:
        z, t, q, derivatives, outputs, updated, init = _evaluate_symbolic(
            diagram, N, nc, groups, nn, readout, parameter_groups, delays.widths
        )
    except (RuntimeError, TypeError, AttributeError) as err:  # a block that does not convert
        raise Untranslatable(" ".join(str(err).split())[:160]) from None
    names = {v.get_id(): f"z[{i}]" for i, v in enumerate(z)}
    names.update({v.get_id(): f"p[{j}]" for j, v in enumerate(q)})
    names[t.get_id()] = "t"
    rhs = SourceWriter(names)
    rhs_out = [rhs.expression(d) for d in derivatives] + ["0.0"] * (nd + nn + nq)
    signal_writer = SourceWriter(names)
    signal_out, signal_slices, count = [], {}, 0
    for signal, (name, cut) in readout.items():
        values = np.asarray(outputs[name], dtype=object)[cut]
        signal_out += [signal_writer.expression(v) for v in values]
        signal_slices[signal] = slice(count, count + len(values))
        count += len(values)
    integrands = integrand_source(
        names,
        [np.asarray(outputs[readout[s][0]], dtype=object)[readout[s][1]] for s in MOMENTS],
    )
    record = SourceWriter(names)
    record_out = [
        record.expression(v)
        for j in range(len(delays.widths))
        for v in np.asarray(outputs[f"delay_signal_{j}"], dtype=object)
    ]
    update = SourceWriter(names)
    update_out = [update.expression(e) for e in updated]
    initialize = SourceWriter(names)
    initialize_out = [initialize.expression(e) for e in init]
    continuous = _owner_slices(diagram)
    gust_index = continuous[loop.blocks["gust"].get_name()].start
    guard = SourceWriter(names)
    guard_out = guard.expression(gust_end_guard(loop.scenario.gust, Expression(z[gust_index])))
    sizes = dict(
        N_STATE=N,
        N_SIGNALS=count,
        N_INTEGRANDS=len(integrands[1]),
        DISCRETE_START=nc,
        N_DISCRETE=nd,
        NOISE_START=nc + nd,
        N_NOISE=nn,
        DELAY_START=nc + nd + nn,
        DELAY_WIDTHS=tuple(delays.widths),
    )
    text = module_text(
        sizes,
        (rhs, rhs_out),
        (signal_writer, signal_out),
        (guard, guard_out),
        (update, update_out, nc),
        (initialize, initialize_out),
        integrands,
        (record, record_out),
    )
    entry_names = _continuous_names(diagram, loop)
    discrete_owners = [
        s for s in diagram.GetSystems() if s.CreateDefaultContext().num_discrete_state_groups()
    ]
    for system, size in zip(discrete_owners, groups):
        entry_names += [f"{system.get_name()}.discrete[{i}]" for i in range(size)]
    entry_names += [f"sensor_noise[{i}]" for i in range(nn)]
    for label, width in zip(delays.labels, delays.widths):
        entry_names += [f"{label}.delayed[{i}]" for i in range(width)]
    state_slices = {
        "plant": continuous[loop.blocks["plant"].get_name()],
        "reference_model": continuous[loop.blocks["reference_model"].get_name()],
        "controller": continuous[loop.blocks["controller"].get_name()],
        "gust": continuous[loop.blocks["gust"].get_name()],
    }
    return LoopSource(
        text=text,
        digest=hashlib.sha256(text.encode()).hexdigest(),
        z0=z0,
        state_slices=state_slices,
        signal_slices=signal_slices,
        entry_names=tuple(entry_names),
        has_gust_guard=bool(loop.scenario.gust.enabled),
        m=scenario.model.m,
        n_continuous=nc,
        noise_slice=slice(nc + nd, nc + nd + nn) if nn else None,
        sample_period=period,
        noise_period=(1.0 / scenario.imperfections.noise_rate) if nn else None,
        imperfect=True,
        parameter_groups=parameter_groups,
        p0=_parameter_values(default, parameter_groups),  # this Diagram's own values
        delay_widths=tuple(delays.widths),
    )
