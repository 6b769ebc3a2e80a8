"""The generated source of the 6-DOF loop: :func:`sixdof_loop_source`.

The Diagram of :func:`~drake_osprey.loop.sixdof.add_sixdof_loop` (aircraft, actuators,
Dryden filters, controller, reference model) in symbolic form, with the two sources that
have no symbolic form replaced by input ports: the 1-cos gust's ``TrajectorySource`` by
eq. (51) in closed form on symbolic t (:func:`gust_expression`; its onset and end are stop
times of the run, :func:`gust_stop_times`), and the Dryden ``RandomSource`` by its held
sample, an entry of z set from a table at every ``turbulence_sample_period``
(:func:`~drake_osprey.engine.events.noise_table`, seeded as the Drake path seeds it). Every
numeric parameter but the controller's (its gains K, beta, Lambda, the boundary-layer width,
R^-1 and a sampled controller's h: inputs p of the code, :func:`controller_parameters`) stays
a constant of the code, so a 6-DOF structure is its whole scenario but its run settings and
those gains. A ``TransportDelay`` (abstract state) and sensor noise together with
the turbulence are not translated: those runs stay on Drake.
"""

from __future__ import annotations

import hashlib
import math

import numpy as np
from pydrake.symbolic import (
    Expression,
    MakeVectorVariable,
    Variable,
    cos,
    if_then_else,
    logical_and,
)
from pydrake.systems.framework import DiagramBuilder

from drake_osprey.engine.code import MOMENTS, LoopSource, module_text
from drake_osprey.engine.code import integrands as integrand_source
from drake_osprey.engine.imperfect_source import parameter_owners, state_layout
from drake_osprey.loop.sixdof import add_sixdof_loop, trim_of
from drake_osprey.symbolic.codegen import SourceWriter, Untranslatable
from drake_osprey.symbolic.extract import symbolic_form

__all__ = [
    "controller_parameters",
    "gust_expression",
    "gust_stop_times",
    "sixdof_diagram",
    "sixdof_loop_source",
]

#: the systems of the 6-DOF loop that become input ports of the converted Diagram
_REPLACED = {"gust_1_cos": "gust", "turbulence_noise": "noise"}


def gust_on(scenario) -> bool:
    """True when the 6-DOF loop flies the 1-cos gust (``gust.enabled``, gust factor > 0)."""
    return bool(scenario.gust.enabled and scenario.imperfections.gust_factor > 0)


def gust_stop_times(scenario) -> tuple[float, float]:
    """(onset, end) of the 1-cos gust in s: t1 and t1 + 2 H / V at the trim airspeed V."""
    t1 = float(scenario.gust.onset_time)
    return t1, t1 + 2.0 * scenario.gust.gust_length / trim_of(scenario).airspeed


def gust_expression(scenario, t) -> list:
    """The body-axis gust velocity (3, m/s) of eq. (51) at time ``t`` (a Variable, s):
    direction * U_ds k / 2 (1 - cos(pi V (t - t1) / H)) for t in [t1, t1 + 2H/V], else 0
    (k the gust factor, V the trim airspeed)."""
    gust = scenario.gust
    U = gust.design_gust_velocity * scenario.imperfections.gust_factor
    V, H = trim_of(scenario).airspeed, gust.gust_length
    t1, t2 = gust_stop_times(scenario)
    inside = logical_and(Expression(t) >= t1, Expression(t) <= t2)
    profile = if_then_else(inside, 0.5 * U * (1.0 - cos(math.pi * V * (t - t1) / H)), 0.0)
    return [float(d) * profile for d in scenario.plant.gust_direction]


def sixdof_diagram(scenario):
    """The 6-DOF loop with the gust and turbulence sources replaced by input ports ``gust``
    and ``noise`` (:data:`_REPLACED`) and every logged signal exported. Returns (diagram,
    loop, {signal: output port name}, {replaced system name: its output size})."""
    builder = DiagramBuilder()
    loop = add_sixdof_loop(builder, scenario)
    if loop.noise_source is not None and loop.turbulence_source is not None:
        raise Untranslatable("sensor noise together with the Dryden turbulence")
    replaced = {}
    connections = builder.connection_map()
    for system in list(builder.GetSystems()):
        port_name = _REPLACED.get(system.get_name())
        if system is loop.noise_source:
            port_name = "noise"
        if port_name is None:
            continue
        targets = [
            (sink, index) for (sink, index), (src, _) in connections.items() if src is system
        ]
        replaced[system.get_name()] = system.get_output_port(0).size()
        builder.RemoveSystem(system)
        for k, (sink, index) in enumerate(targets):
            port = sink.get_input_port(index)
            if k == 0:
                builder.ExportInput(port, port_name)
            else:
                builder.ConnectInput(port_name, port)
    names = {}
    for signal, port in loop.signals.items():
        names[signal] = f"log_{len(names)}"
        builder.ExportOutput(port, names[signal])
    return builder.Build(), loop, names, replaced


def _controller_groups(diagram, loop) -> tuple:
    return tuple(
        g for g, owner in enumerate(parameter_owners(diagram)) if owner is loop.controller
    )


def _values(context, groups) -> np.ndarray:
    if not groups:
        return np.zeros(1)
    return np.concatenate([context.get_numeric_parameter(g).CopyToVector() for g in groups])


def controller_parameters(scenario) -> np.ndarray:
    """p of a run: the controller's numeric parameter groups of ``scenario``'s own 6-DOF
    Diagram, stacked (at least one entry)."""
    diagram, loop, _, _ = sixdof_diagram(scenario)
    groups = _controller_groups(diagram, loop)
    return _values(diagram.CreateDefaultContext(), groups).astype(float)


def _continuous_slices(diagram) -> dict:
    slices, start = {}, 0
    for system in diagram.GetSystems():
        size = system.num_continuous_states()
        if size:
            slices[system.get_name()] = slice(start, start + size)
            start += size
    return slices


def sixdof_loop_source(scenario) -> LoopSource:
    """The generated source of ``scenario``'s 6-DOF loop (module docstring): derivatives,
    the periodic discrete update (a sampled controller, sampled delays), the
    initialization events (e(0)) and every logged signal. z = [continuous, discrete,
    held noise]."""
    diagram, loop, readout, replaced = sixdof_diagram(scenario)
    default = diagram.CreateDefaultContext()
    if default.num_abstract_states():
        raise Untranslatable("the 6-DOF loop has abstract state (a transport delay)")
    nn = replaced.get("turbulence_noise", 0) or (
        replaced.get(loop.noise_source.get_name(), 0) if loop.noise_source else 0
    )
    nc, groups, period, z0 = state_layout(diagram, default, nn)
    nd = sum(groups)
    N = nc + nd + nn
    z = MakeVectorVariable(N, "z")
    t = Variable("t")
    discrete, start = [], nc
    for size in groups:
        discrete.append(z[start : start + size])
        start += size
    parameter_groups = _controller_groups(diagram, loop)
    parameters, q = {}, []
    for g in parameter_groups:
        parameters[g] = MakeVectorVariable(default.get_numeric_parameter(g).size(), f"q{g}_")
        q += list(parameters[g])
    inputs = {}
    if nn:
        inputs["noise"] = z[nc + nd :]
    if "gust_1_cos" in replaced:
        inputs["gust"] = gust_expression(scenario, t)
    try:
        form = symbolic_form(
            diagram,
            t,
            z[:nc],
            discrete_state=discrete,
            inputs=inputs,
            parameters=parameters,
            outputs=tuple(readout.values()),
            update=bool(nd),
            initialization=True,
        )
    except (RuntimeError, TypeError, AttributeError) as err:
        raise Untranslatable(" ".join(str(err).split())[:160]) from None
    names = {v.get_id(): f"z[{i}]" for i, v in enumerate(z)}
    names.update({v.get_id(): f"p[{j}]" for j, v in enumerate(q)})
    names[t.get_id()] = "t"
    rhs = SourceWriter(names)
    rhs_out = [rhs.expression(d) for d in form.derivatives] + ["0.0"] * (nd + nn)
    signal_writer = SourceWriter(names)
    signal_out, signal_slices, count = [], {}, 0
    for signal, name in readout.items():
        values = list(form.outputs[name])
        signal_out += [signal_writer.expression(v) for v in values]
        signal_slices[signal] = slice(count, count + len(values))
        count += len(values)
    integrands = integrand_source(names, [form.outputs[readout[s]] for s in MOMENTS])
    update = SourceWriter(names)
    update_out = [update.expression(e) for e in (form.update or [])]
    initialize = SourceWriter(names)
    initialize_out = [initialize.expression(e) for e in list(form.initial) + list(z[nc + nd :])]
    sizes = dict(
        N_STATE=N,
        N_SIGNALS=count,
        N_INTEGRANDS=len(integrands[1]),
        DISCRETE_START=nc,
        N_DISCRETE=nd,
        NOISE_START=nc + nd,
        N_NOISE=nn,
    )
    guard = SourceWriter(names)
    text = module_text(
        sizes,
        (rhs, rhs_out),
        (signal_writer, signal_out),
        (guard, guard.expression(Expression(-1.0))),
        (update, update_out, nc),
        (initialize, initialize_out),
        integrands,
    )
    continuous = _continuous_slices(diagram)
    entry_names = []
    for name, cut in continuous.items():
        entry_names += [f"{name}[{i}]" for i in range(cut.stop - cut.start)]
    discrete_owners = [
        s for s in diagram.GetSystems() if s.CreateDefaultContext().num_discrete_state_groups()
    ]
    for system, size in zip(discrete_owners, groups):
        entry_names += [f"{system.get_name()}.discrete[{i}]" for i in range(size)]
    entry_names += [f"noise[{i}]" for i in range(nn)]
    if nn and "turbulence_noise" in replaced:
        noise_period = float(scenario.plant.turbulence_sample_period)
    elif nn:
        noise_period = 1.0 / scenario.imperfections.noise_rate
    else:
        noise_period = None
    return LoopSource(
        text=text,
        digest=hashlib.sha256(text.encode()).hexdigest(),
        z0=z0,
        state_slices=continuous,
        signal_slices=signal_slices,
        entry_names=tuple(entry_names),
        has_gust_guard=False,
        m=scenario.model.m,
        n_continuous=nc,
        noise_slice=slice(nc + nd, N) if nn else None,
        sample_period=period,
        noise_period=noise_period,
        imperfect=True,
        parameter_groups=parameter_groups,
        p0=_values(default, parameter_groups),
    )
