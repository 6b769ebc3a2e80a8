"""The measurement behind the default integrator (scheme, accuracy, maximum step).

``python -m benchmarks.integrator_choice`` runs the paper scenario on the Drake path
with each candidate setting and prints a Markdown table: derivative evaluations, steps,
rejected steps, the simulation's wall time (best of ``--repeats``) and the largest
relative RMS-error difference over the outputs against a reference run at accuracy 1e-8
(RK5, maximum step 0.01 s). The criterion: RMS errors unchanged within 0.01%
of the reference; among the settings that meet it, the fewest evaluations (the wall
time is noisy on a shared machine, the evaluation count is not).
"""

from __future__ import annotations

import argparse
import os

from drake_osprey import paper_scenario
from drake_osprey.simulation import SimulationError, simulate

#: (scheme, accuracy, max step) candidates
CANDIDATES = [
    ("runge_kutta2", 1e-5, 0.05),
    ("runge_kutta3", 1e-4, 0.05),
    ("runge_kutta3", 1e-5, 0.1),
    ("runge_kutta3", 1e-5, 0.05),
    ("runge_kutta3", 1e-5, 0.02),
    ("runge_kutta3", 1e-6, 0.05),
    ("bogacki_shampine3", 1e-5, 0.05),
    ("runge_kutta5", 1e-4, 0.05),
    ("runge_kutta5", 1e-5, 0.1),
    ("runge_kutta5", 1e-5, 0.05),
    ("radau3", 1e-5, 0.05),
    ("radau3", 1e-6, 0.05),
]
#: the criterion: largest relative RMS difference against the reference
RMS_TOLERANCE = 1e-4


def measure(repeats: int = 2) -> tuple[dict, list[dict]]:
    """(reference RMS errors, one row per candidate)."""
    base = paper_scenario()
    reference = simulate(
        base.with_simulator(integration_scheme="runge_kutta5", accuracy=1e-8, max_step_size=0.01)
    ).rms_error()
    rows = []
    for scheme, accuracy, max_step in CANDIDATES:
        scenario = base.with_simulator(
            integration_scheme=scheme, accuracy=accuracy, max_step_size=max_step
        )
        row = {"scheme": scheme, "accuracy": accuracy, "max_step": max_step}
        try:
            runs = [simulate(scenario) for _ in range(repeats)]
        except SimulationError as err:
            row["failure"] = " ".join(str(err).split())[:80].replace("|", "\\|")
            rows.append(row)
            continue
        result = runs[0]
        rms = result.rms_error()
        row.update(
            evaluations=result.derivative_evaluations,
            steps=result.steps,
            rejected=result.rejected_steps,
            wall_s=min(r.wall_time_s for r in runs),
            rms_difference=max(abs(rms[k] - v) / abs(v) for k, v in reference.items()),
        )
        rows.append(row)
    return reference, rows


def format_table(reference: dict, rows: list[dict]) -> str:
    """The Markdown table (and the reference's RMS errors)."""
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    lines = [
        "Paper run, Drake path (fused), against RK5 at accuracy 1e-8, max step 0.01 s "
        f"(RMS {', '.join(f'{k} {v:.7g}' for k, v in reference.items())}); "
        f"load average {load}:",
        "",
        "| scheme | accuracy | max step (s) | RHS evals | steps | rejected | sim wall (s) "
        "| max RMS diff | within 0.01% |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        head = f"| {r['scheme']} | {r['accuracy']:g} | {r['max_step']:g} |"
        if "failure" in r:
            lines.append(f"{head} - | - | - | - | failed: {r['failure']} | no |")
            continue
        ok = "yes" if r["rms_difference"] <= RMS_TOLERANCE else "no"
        lines.append(
            f"{head} {r['evaluations']} | {r['steps']} | {r['rejected']} | {r['wall_s']:.3f} "
            f"| {100 * r['rms_difference']:.4f}% | {ok} |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    """Prints the table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=2, help="runs per setting (best wall)")
    args = parser.parse_args(argv)
    print(format_table(*measure(args.repeats)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
