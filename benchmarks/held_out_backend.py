"""The `tune --help` 200 Hz example with its held-out check on either Drake backend.

``python -m benchmarks.held_out_backend [--workers N] [--backends python,fused]`` runs the
example (``tune --set controller.sample_rate=200 --set tuning.max_steady_state=0.005
--set tuning.max_rms=0.2``, the default budget) once per held-out backend, each into a
fresh temporary folder, and prints side by side: the wall time of the whole ``tune`` call,
the tuned gains, and for the tuned and eq. (54)'s gains on each held-out draw whether it
meets the constraints and its objective (int e^T Q e dt), with the mean objective. The
held-out runs use the same draws and the same criteria on both; only the backend of the
Drake loop differs (``python``: the LeafSystems; ``fused``: their symbolic form as one C++
system, the search's backend).
"""

from __future__ import annotations

import argparse
import tempfile
import time

from drake_osprey.scenario import load_scenario
from drake_osprey.scenario.tuning import TuningParameters
from drake_osprey.studies.tuning.gain_search import tune
from drake_osprey.studies.tuning.scoring import score


def run(backend: str, workers):
    """(TuneResult, wall time [s]) of the example with held-out runs on ``backend``."""
    scenario = load_scenario(overrides=[("controller.sample_rate", 200.0)])
    params = TuningParameters(max_steady_state=0.005, max_rms=0.2)
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        result = tune(
            scenario, params, out, validation_backend=backend, max_workers=workers, progress=None
        )
        return result, time.perf_counter() - start


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--backends", default="python,fused")
    args = parser.parse_args(argv)
    rows = {}
    for backend in args.backends.split(","):
        rows[backend] = run(backend, args.workers)
    print("| held-out backend | tune wall s | tuned K, beta, Lambda, eps | engines |")
    print("|---|---|---|---|")
    for backend, (result, wall) in rows.items():
        c = result.best.controller
        gains = f"{c.K[0][0]:.4g}, {c.beta[0][0]:.4g}, {c.Lambda[0][0]:.4g}, "
        gains += f"{c.boundary_layer_width:.4g}"
        print(f"| {backend} | {wall:.1f} | {gains} | {result.engines} |")
    print()
    print("| held-out backend | gains | draw | meets constraints | objective |")
    print("|---|---|---|---|---|")
    for backend, (result, _) in rows.items():
        final_time = result.base.final_time
        for label, records in result.validation_records.items():
            for k, record in enumerate(records):
                one = score([record], result.params, final_time)
                objective = "-" if one.objective is None else f"{one.objective:.7g}"
                print(f"| {backend} | {label} | {k} | {one.feasible} | {objective} |")
            total = result.validation_tuned if label == "tuned" else result.validation_base
            mean = "-" if total.objective is None else f"{total.objective:.7g}"
            print(f"| {backend} | {label} | all | {total.feasible} | {mean} |")


if __name__ == "__main__":
    main()
