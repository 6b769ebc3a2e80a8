"""The README's "Speed" table: simulation wall time, steps and RHS evaluations of the paper
run per backend, integrator and sign mode (best of two for fused, one run for python).

Run: ``python -m benchmarks.speed_table`` (prints a Markdown table).
"""

from __future__ import annotations

import dataclasses

from drake_osprey import BACKENDS, paper_scenario, simulate

CASES = (("boundary_layer", 1e-5, "boundary layer, acc 1e-5"), ("exact", 1e-4, "exact, acc 1e-4"))
SCHEMES = ("runge_kutta3", "runge_kutta5")


def main() -> int:
    paper = paper_scenario()
    print("| scenario | backend | integrator | sim wall (s) | steps | RHS evals | us/eval |")
    print("|---|---|---|---|---|---|---|")
    for sign, accuracy, label in CASES:
        for backend in reversed(BACKENDS):  # python first
            for scheme in SCHEMES:
                scenario = paper.replace(
                    controller=dataclasses.replace(paper.controller, sign=sign)
                ).with_simulator(accuracy=accuracy, integration_scheme=scheme)
                runs = [simulate(scenario, backend=backend)]
                if backend == "fused":
                    runs.append(simulate(scenario, backend=backend))
                wall = min(r.wall_time_s for r in runs)
                r = runs[-1]
                default = " (default)" if scheme == paper.simulator.integration_scheme else ""
                print(
                    f"| {label} | {backend} | {scheme}{default} | {wall:.2f} | {r.steps} | "
                    f"{r.derivative_evaluations} | {1e6 * wall / r.derivative_evaluations:.1f} |",
                    flush=True,
                )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
