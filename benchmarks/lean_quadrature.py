"""What the lean paper loop pays for integrating its metrics.

The default Drake path of the paper scenario (the lean fused loop: no imperfection, no
signal ports) carries M = int s s^T dt, s = [e; u], as states of its own C++ core. Old: the
same loop without them, whose RMS errors, MSE and J are trapezoids over the integrator's
steps. ``python -m benchmarks.lean_quadrature [--repeats N]`` runs both on the same
scenario, alternating, and prints side by side: the median wall time of a run
(``SimulationResult.wall_time_s``, the ``AdvanceTo`` part; the whole ``simulate`` call in
its own column), the steps taken (the quadrature must not change them), and each RMS
error's relative gap to the compiled engine at accuracy 1e-12.
"""

from __future__ import annotations

import argparse
import statistics
import time

from pydrake.systems.framework import DiagramBuilder

from drake_osprey import paper_scenario, simulate
from drake_osprey.loop.fused import add_fused_loop
from drake_osprey.loop.ports import connection_flags
from drake_osprey.loop.run import simulate_diagram


def run(scenario, moments: bool):
    """(result, wall time of build + run [s]) of the lean loop with or without its
    quadrature states."""
    start = time.perf_counter()
    builder = DiagramBuilder()
    loop = add_fused_loop(
        builder, scenario, connection_flags(None), None, lean=True, lean_moments=moments
    )
    loop.add_loggers(builder)
    diagram = builder.Build()
    result = simulate_diagram(diagram, loop)
    return result, time.perf_counter() - start


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args(argv)
    scenario = paper_scenario()
    truth = simulate(scenario.with_simulator(accuracy=1e-12), engine="compiled").rms_error()
    rows = {False: [], True: []}
    for _ in range(args.repeats):
        for moments in (False, True):
            rows[moments].append(run(scenario, moments))
    print(f"paper scenario, {scenario.final_time:g} s, median of {args.repeats} runs each")
    print()
    print("| lean loop | metrics | run s | build + run s | steps | RMS gap to engine 1e-12 |")
    print("|---|---|---|---|---|---|")
    for moments, label in ((False, "old: no quadrature"), (True, "new: quadrature states")):
        results = rows[moments]
        result = results[0][0]
        wall = statistics.median(r.wall_time_s for r, _ in results)
        total = statistics.median(w for _, w in results)
        rms = result.rms_error()
        gaps = ", ".join(f"{k} {rms[k] / truth[k] - 1:+.1e}" for k in truth)
        kind = "integrals" if result.moments is not None else "trapezoid"
        print(f"| {label} | {kind} | {wall:.3f} | {total:.3f} | {result.steps} | {gaps} |")


if __name__ == "__main__":
    main()
