"""How the compiled engine's transport delay converges, and what a delay run costs.

``python -m benchmarks.engine_transport_delay`` runs the paper's loop with a 2.4 ms input
delay (continuous controller, the delay_model default ``transport``) for 1.5 s and prints,
against the Drake path at accuracy 1e-10 (the reference here; the tests compare both paths
with an independent method-of-steps integration), the largest difference of e at the
multiples of T for the engine with 1, 4, 8 and 16 history points per step
(``EngineParameters.delay_nodes``) and for the Drake path, at accuracies 1e-7 and 1e-9,
with their steps and wall times. Then the cost of one 20 s run (the robustness study's
horizon) on each path, side by side.
"""

from __future__ import annotations

import time

import numpy as np

from drake_osprey.engine.run import EngineParameters, simulate_compiled
from drake_osprey.scenario import load_scenario
from drake_osprey.simulation import simulate

DELAY = 0.0024


def _scenario(accuracy: float, final_time: float = 1.5):
    return load_scenario(
        overrides=[
            ("imperfections.input_delay", DELAY),
            ("final_time", final_time),
            ("metrics.steady_state_window", 1.0),
            ("simulator.accuracy", accuracy),
        ]
    )


def _timed(run, *args):
    start = time.perf_counter()
    result = run(*args)
    return result, time.perf_counter() - start


def main() -> None:
    multiples = np.arange(1, int(1.5 / DELAY + 1e-9) + 1) * DELAY

    def at(result):
        return result.e[np.searchsorted(result.t, multiples - 1e-12)]

    reference, wall = _timed(simulate, _scenario(1e-10))
    print(f"reference: Drake path, accuracy 1e-10: {reference.steps} steps, {wall:.1f} s")
    simulate_compiled(_scenario(1e-7))  # compiles (or loads) the structure once
    print(f"{'path':<22} {'accuracy':>8} {'steps':>7} {'wall s':>7} {'max |e - ref|':>14}")
    for accuracy in (1e-7, 1e-9):
        scenario = _scenario(accuracy)
        for nodes in (1, 4, 8, 16):
            parameters = EngineParameters(delay_nodes=nodes)
            result, wall = _timed(simulate_compiled, scenario, parameters)
            error = np.max(np.abs(at(result) - at(reference)))
            name = f"engine, {nodes} per step"
            print(f"{name:<22} {accuracy:>8.0e} {result.steps:>7} {wall:>7.3f} {error:>14.3g}")
        result, wall = _timed(simulate, scenario)
        error = np.max(np.abs(at(result) - at(reference)))
        print(f"{'drake':<22} {accuracy:>8.0e} {result.steps:>7} {wall:>7.3f} {error:>14.3g}")
    long = _scenario(1e-5, final_time=20.0)  # the robustness study's run: 20 s, CLI accuracy
    engine, engine_wall = _timed(simulate_compiled, long)
    drake, drake_wall = _timed(simulate, long)
    print(
        f"one 20 s run at accuracy 1e-5: engine {engine_wall:.3f} s ({engine.steps} steps), "
        f"Drake {drake_wall:.2f} s ({drake.steps} steps): {drake_wall / engine_wall:.0f}x"
    )


if __name__ == "__main__":
    main()
