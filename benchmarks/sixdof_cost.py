"""The cost of a 6-DOF run next to the linearized one.

``python -m benchmarks.sixdof_cost`` runs the shipped ``aerosonde_6dof`` scenario (20 s,
RK3 at accuracy 1e-5) on the linearized Aerosonde (``plant.kind: linear``, the fused loop)
and on the nonlinear 6-DOF Aerosonde (Python LeafSystems on Drake, and the same Diagram on
the compiled engine, after one warm-up run that compiles or loads its code) in still air and
in moderate Dryden turbulence, ``--repeats`` times each, alternating, and prints per case the
median wall time, the integrator's steps and derivative evaluations, and the wall time per
evaluation; then the cost of one derivative evaluation of the 6-DOF block alone.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from drake_osprey.loop.sixdof import SHIPPED_SCENARIO
from drake_osprey.scenario import load_scenario
from drake_osprey.simulation import simulate

#: case -> (scenario overrides, engine)
CASES = {
    "linearized (fused loop)": (("plant.kind=linear",), "drake"),
    "6-DOF, still air": ((), "drake"),
    "6-DOF, moderate Dryden": (("plant.turbulence=moderate",), "drake"),
    "6-DOF, still air, compiled": ((), "compiled"),
    "6-DOF, moderate, compiled": (("plant.turbulence=moderate",), "compiled"),
}


def block_evaluation_us(count: int = 2000) -> float:
    """Microseconds per CalcTimeDerivatives of FixedWingAircraft at trim."""
    from drake_osprey.aircraft.parameters import aerosonde
    from drake_osprey.aircraft.trim import trim_level_flight
    from drake_osprey.systems.aircraft6dof import FixedWingAircraft

    P = aerosonde()
    trim = trim_level_flight(P, 25.0)
    plant = FixedWingAircraft(P, trim.x)
    context = plant.CreateDefaultContext()
    plant.get_control_input_port().FixValue(context, trim.inputs)
    plant.get_wind_input_port().FixValue(context, np.zeros(6))
    derivatives = plant.AllocateTimeDerivatives()
    start = time.perf_counter()
    for _ in range(count):
        plant.CalcTimeDerivatives(context, derivatives)
    return (time.perf_counter() - start) / count * 1e6


def main(argv=None) -> int:
    """Prints the table (module docstring); returns 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    scenarios = {
        name: load_scenario(SHIPPED_SCENARIO, overrides=o) for name, (o, _) in CASES.items()
    }
    walls = {name: [] for name in CASES}
    last = {}
    for name, (_, engine) in CASES.items():
        if engine == "compiled":
            simulate(scenarios[name], engine=engine)  # compiles or loads the code
    for _ in range(args.repeats):
        for name, scenario in scenarios.items():
            start = time.perf_counter()
            last[name] = simulate(scenario, engine=CASES[name][1])
            walls[name].append(time.perf_counter() - start)
    print(f"{'case':30s} {'wall s':>8s} {'steps':>7s} {'evals':>7s} {'us/eval':>8s}")
    for name in CASES:
        wall = statistics.median(walls[name])
        r = last[name]
        per = wall / r.derivative_evaluations * 1e6
        print(f"{name:30s} {wall:8.3f} {r.steps:7d} {r.derivative_evaluations:7d} {per:8.1f}")
    print(f"FixedWingAircraft alone: {block_evaluation_us():.1f} us per derivative evaluation")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
