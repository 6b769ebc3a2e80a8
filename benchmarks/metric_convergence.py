"""How the RMS errors of each path converge with the integrator's accuracy.

Case: the 200 Hz high-gain candidate of a tuning search (K = 237 I, beta = 275 I,
Lambda = 5.64 I, boundary-layer width 3.5e-4), its first 2 s, the paper's x(0). Columns, per
accuracy: the Drake path's pitch-rate RMS from its quadrature states (the integrals of e e^T
its error-controlled integrator carries), the trapezoid over the same run's steps (what the
Drake path reported before), the compiled engine's RMS, and each one's relative gap to the
engine at 1e-12. Also the delays: the 500 Hz loop with a one-sample input delay (its tail),
and the continuous loop with a 2.4 ms input delay as a transport delay and as a Pade
approximation (roll-rate tail max |e|, the spec being 1e-3).

Run: ``python -m benchmarks.metric_convergence`` (prints Markdown tables).
"""

from __future__ import annotations

import time

from drake_osprey import simulate
from drake_osprey.metrics import rms_error
from drake_osprey.scenario import load_scenario


def _diagonal(value):
    return [[value if i == j else 0.0 for j in range(4)] for i in range(4)]


CANDIDATE = [
    ("controller.sample_rate", 200.0),
    ("controller.K", _diagonal(237.0)),
    ("controller.beta", _diagonal(275.0)),
    ("controller.Lambda", _diagonal(5.64)),
    ("controller.boundary_layer_width", 3.5e-4),
    ("final_time", 2.0),
    ("metrics.steady_state_window", 1.0),
]


def convergence_table() -> str:
    scenario = load_scenario(overrides=CANDIDATE)
    exact = simulate(scenario.with_simulator(accuracy=1e-12), engine="compiled")
    truth = exact.rms_error()["pitch_rate"]
    lines = [
        f"pitch-rate RMS, first 2 s; reference: compiled engine at 1e-12 = {truth:.10g}",
        "",
        "| accuracy | Drake quadrature | gap | Drake trapezoid | gap | compiled | gap |"
        " Drake steps | Drake s |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for accuracy in (1e-5, 1e-7, 1e-9):
        run = scenario.with_simulator(accuracy=accuracy)
        start = time.perf_counter()
        drake = simulate(run)
        wall = time.perf_counter() - start
        compiled = simulate(run, engine="compiled").rms_error()["pitch_rate"]
        quadrature = drake.rms_error()["pitch_rate"]
        trapezoid = float(rms_error(drake.t, drake.e)[0])
        cells = [f"{accuracy:g}"]
        for value in (quadrature, trapezoid, compiled):
            cells += [f"{value:.10g}", f"{100 * (value / truth - 1):+.2g}%"]
        cells += [str(drake.steps), f"{wall:.2f}"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def delay_table() -> str:
    lines = ["| case | tail max abs(e), roll rate | worst output tail | steps | s |",
             "|---|---|---|---|---|"]  # fmt: skip
    cases = [
        ("500 Hz, input delay 1 sample (2 ms)",
         [("controller.sample_rate", 500.0), ("imperfections.input_delay", 0.002)]),
        ("continuous, 2.4 ms transport delay", [("imperfections.input_delay", 0.0024)]),
        ("continuous, 2.4 ms Pade approximation",
         [("imperfections.input_delay", 0.0024), ("imperfections.delay_model", "pade")]),
    ]  # fmt: skip
    for label, overrides in cases:
        start = time.perf_counter()
        result = simulate(load_scenario(overrides=overrides))
        wall = time.perf_counter() - start
        tail = result.max_steady_state_error()
        lines.append(
            f"| {label} | {tail['roll_rate']:.4g} | {max(tail.values()):.4g} | "
            f"{result.steps} | {wall:.2f} |"
        )
    return "\n".join(lines)


def main() -> None:
    print(convergence_table())
    print()
    print(delay_table())


if __name__ == "__main__":
    main()
