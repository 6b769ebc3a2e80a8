"""The cost of nesting the Drake path's core in Diagrams, and of its expression form.

``python -m benchmarks.diagram_depth`` integrates the paper loop's bare C++ core (the
lean loop's ``SymbolicVectorSystem`` with e(0) held constant and a state logger; no
monitor, witnesses or latch) with RK3 at accuracy 1e-5, maximum step 0.05 s, over the
scenario's final time, with the core in the root Diagram (depth 1), one Diagram down
(depth 2, the lean loop inside a Diagram of its own) and two down, each
with the dynamics as ``ToSymbolic()`` composed them (nested) and regrouped by
``symbolic.affine.flatten_affine`` (flat). It prints the median ``AdvanceTo`` wall time of
``--repeats`` runs per case, alternating the cases.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from pydrake.symbolic import MakeVectorVariable, Variable
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, SymbolicVectorSystem, VectorLogSink

from drake_osprey import paper_scenario
from drake_osprey.loop.python import python_diagram
from drake_osprey.symbolic.affine import flatten_affine
from drake_osprey.symbolic.extract import symbolic_form


def core_expressions(scenario):
    """(t, z', e0, dynamics as composed) of the lean loop's core: the Python blocks'
    Diagram in symbolic form on the deviation state z' = z - z(0), as the fused backend
    builds it."""
    diagram, _ = python_diagram(scenario)
    z0 = diagram.CreateDefaultContext().get_continuous_state_vector().CopyToVector()
    z = MakeVectorVariable(len(z0), "z")
    e0 = MakeVectorVariable(scenario.model.m, "e0")
    t = Variable("t")
    with np.errstate(invalid="ignore"):  # flags left by Drake's C++ (NaN placeholders)
        state = z + z0
    form = symbolic_form(diagram, t, state, inputs={"initial_error": e0})
    return {"t": t, "z": z, "e0": e0, "dynamics": form.derivatives}


def _diagram(core_args, e0_value, depth: int):
    builder = DiagramBuilder()
    core = builder.AddSystem(SymbolicVectorSystem(**core_args))
    source = builder.AddSystem(ConstantVectorSource(e0_value))
    builder.Connect(source.get_output_port(), core.get_input_port())
    logger = builder.AddSystem(VectorLogSink(core.get_output_port().size()))
    builder.Connect(core.get_output_port(), logger.get_input_port())
    diagram = builder.Build()
    for _ in range(depth - 1):
        outer = DiagramBuilder()
        outer.AddSystem(diagram)
        diagram = outer.Build()
    return diagram


def advance_time(diagram, final_time: float) -> float:
    """Wall time (s) of ``AdvanceTo(final_time)`` with RK3, accuracy 1e-5, max step 0.05 s."""
    simulator = Simulator(diagram)
    ResetIntegratorFromFlags(simulator, "runge_kutta3", 0.05)
    simulator.get_mutable_integrator().set_target_accuracy(1e-5)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(final_time)
    return time.perf_counter() - start


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="runs per case (7)")
    args = parser.parse_args(argv)
    if args.repeats < 1:
        raise SystemExit(f"error: --repeats: must be >= 1, got {args.repeats}")
    scenario = paper_scenario()
    captured = core_expressions(scenario)
    z, e0 = captured["z"], captured["e0"]
    forms = {
        "nested": captured["dynamics"],
        "flat": flatten_affine(captured["dynamics"], list(z) + list(e0)),
    }
    e0_value = np.asarray(scenario.model.C_matrix @ scenario.initial_state_vector)
    cases = [(form, depth) for form in forms for depth in (1, 2, 3)]
    times: dict = {case: [] for case in cases}
    for _ in range(args.repeats):
        for form, depth in cases:
            core_args = dict(time=captured["t"], state=z, input=e0, dynamics=forms[form], output=z)
            diagram = _diagram(core_args, e0_value, depth)
            times[(form, depth)].append(advance_time(diagram, scenario.final_time))
    print("| dynamics | depth | AdvanceTo median (ms) |")
    print("|---|---|---|")
    for form, depth in cases:
        print(f"| {form} | {depth} | {1e3 * statistics.median(times[(form, depth)]):.1f} |")


if __name__ == "__main__":
    main()
