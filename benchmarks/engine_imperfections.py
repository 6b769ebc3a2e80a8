"""Per-run time of the compiled engine against the Drake path on imperfect scenarios.

Cases (the paper's 20 s run): the discrete-time controller at 200 Hz (it diverges on the
paper's gains, on both engines, near t = 0.45 s: the timing is of that failing run), at
1 kHz, and the continuous controller with held sensor noise (std 1e-4 at 1 kHz) and
saturation (the robustness study's base limits). Both engines run the same scenario one
after the other in this process; the compile (or numba cache load) happens before the
clock starts and is printed apart. Wall times are whole ``simulate`` calls (the engine's
include its noise table and result; Drake's its Diagram build).

A second table: the LQR baseline's RMS on a 4 s paper run at accuracy 1e-5 and 1e-9 on
both engines.

Run: ``python -m benchmarks.engine_imperfections`` (prints Markdown tables).
"""

from __future__ import annotations

import dataclasses
import time

from drake_osprey import paper_scenario, simulate
from drake_osprey.engine.run import simulate_compiled
from drake_osprey.engine.structure import compiled_loop
from drake_osprey.result import SimulationError
from drake_osprey.scenario.imperfections import Imperfections

#: the robustness study's base saturation (elevator, throttle, aileron, rudder)
SATURATION = (1.0, 100.0, 1.0, 14.0)


def cases():
    """(label, scenario) of the benchmark."""
    paper = paper_scenario()

    def sampled(rate):
        return paper.replace(controller=dataclasses.replace(paper.controller, sample_rate=rate))

    noisy = paper.replace(
        imperfections=Imperfections(noise_std=(1e-4,) * 4, noise_seed=3, saturation=SATURATION)
    )
    return [
        ("discrete controller 200 Hz", sampled(200.0)),
        ("discrete controller 1 kHz", sampled(1000.0)),
        ("noise 1e-4 at 1 kHz + saturation", noisy),
    ]


def _timed(scenario, engine):
    start = time.perf_counter()
    try:
        result, failure = simulate(scenario, engine=engine), ""
    except SimulationError as err:
        result, failure = err.result, f"fails at t = {err.time:.3g} s"
    return time.perf_counter() - start, result, failure


def main() -> int:
    print(
        "| scenario | Drake (s) | engine (s) | speed-up | steps D/E | max RMS rel. diff | "
        "engine compile (s) | outcome |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for label, scenario in cases():
        start = time.perf_counter()
        compiled_loop(scenario)
        compile_s = time.perf_counter() - start
        drake_s, drake, drake_failure = _timed(scenario, "drake")
        engine_s, engine, engine_failure = _timed(scenario, "compiled")
        assert engine.engine == "compiled", label
        a, b = drake.rms_error(), engine.rms_error()
        diff = max(abs(a[k] - b[k]) / abs(a[k]) for k in a if a[k])
        outcome = drake_failure or "ok"
        if engine_failure != drake_failure:
            outcome = f"drake: {drake_failure or 'ok'}, engine: {engine_failure or 'ok'}"
        print(
            f"| {label} | {drake_s:.3f} | {engine_s:.4f} | {drake_s / engine_s:.0f}x | "
            f"{drake.steps}/{engine.steps} | {diff:.1e} | {compile_s:.1f} | {outcome} |"
        )
    lqr_convergence()
    return 0


def lqr_convergence() -> None:
    """RMS per output of the LQR baseline (4 s) on both engines at two accuracies; the
    engine is called directly, past its accuracy refusal."""
    paper = paper_scenario()
    metrics = dataclasses.replace(paper.metrics, steady_state_window=4.0)
    lqr = paper.replace(
        controller=dataclasses.replace(paper.controller, kind="lqr"),
        final_time=4.0,
        metrics=metrics,
    )
    print()
    print("| LQR, 4 s | accuracy | " + " | ".join(paper.model.output_names) + " |")
    print("|---|---|" + "---|" * paper.model.m)
    for accuracy in (1e-5, 1e-9):
        scenario = lqr.with_simulator(accuracy=accuracy)
        runs = {"Drake": simulate(scenario, engine="drake"), "engine": simulate_compiled(scenario)}
        for label, result in runs.items():
            rms = result.rms_error()
            print(
                f"| {label} | {accuracy:g} | "
                + " | ".join(f"{v:.6g}" for v in rms.values())
                + " |"
            )


if __name__ == "__main__":
    raise SystemExit(main())
