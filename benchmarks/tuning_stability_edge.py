"""How close the tuned 200 Hz gains are to the roll channel's stability limit.

``python -m benchmarks.tuning_stability_edge [--study FOLDER]`` runs the paper scenario
for 3 s with the discrete-time controller at 200 Hz and shared diagonal gains (K, beta,
Lambda, eps) and prints one line per gain set: whether the run tracks (max |e_i| over the
last 0.5 s, units of e) or where it diverges. The gain sets: the tuned gains, the tuned
beta, Lambda, eps with larger K; beta = 78.4 (the geometric mean of eq. (54)'s), Lambda =
2, eps = 1e-3 with the tuned K and smaller ones; then the tuned gains and three milder
sets with one sample (5 ms) of input delay (``imperfections.input_delay``). The tuned
gains are read from a ``drake-osprey tune`` study's ``tuned_scenario.yaml`` (``--study``:
default the committed ``docs/tuning/sample_rate_200``, the ``tune --help`` example).
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from drake_osprey.scenario import load_scenario, paper_scenario
from drake_osprey.simulation import SimulationError, simulate
from drake_osprey.studies.tuning.common import fixed_gain_scenario

STUDY = Path(__file__).resolve().parent.parent / "docs" / "tuning" / "sample_rate_200"

#: beta (the geometric mean of eq. (54)'s), Lambda, eps
EQ54_OTHERS = (78.4, 2.0, 1e-3)
#: K probed with EQ54_OTHERS besides the tuned K (below it)
EQ54_K = (270.0, 250.0)
#: K probed with the tuned beta, Lambda, eps, above the tuned K
LARGER_K = (290.0, 300.0)
#: milder gain sets (K, beta, Lambda, eps) probed with one sample of input delay
DELAYED = ((150.0, 50.0, 2.0, 1e-3), (100.0, 30.0, 2.0, 1e-3), (60.0, 30.0, 1.0, 1e-3))
#: one sample of the 200 Hz controller (s)
DELAY = 0.005


def tuned_gains(study: Path) -> tuple:
    """(K, beta, Lambda, eps) of ``study``'s tuned_scenario.yaml; ValueError unless each of
    K, beta, Lambda is a multiple of the identity (the tune study's shared diagonals)."""
    c = load_scenario(str(study / "tuned_scenario.yaml")).controller
    shared = []
    for name in ("K", "beta", "Lambda"):
        matrix = np.asarray(getattr(c, name), dtype=float)
        if not np.array_equal(matrix, matrix[0, 0] * np.eye(len(matrix))):
            raise ValueError(f"--study {study}: controller.{name} is not a multiple of I")
        shared.append(float(matrix[0, 0]))
    return (*shared, float(c.boundary_layer_width))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", type=Path, default=STUDY, help="a tune study's --out")
    tuned = tuned_gains(parser.parse_args(argv).study)
    p = paper_scenario()
    s = p.replace(
        final_time=3.0,
        metrics=dataclasses.replace(p.metrics, steady_state_window=1.0),
        controller=dataclasses.replace(p.controller, sample_rate=200.0),
    )
    cases = [(0.0, k, *tuned[1:]) for k in (tuned[0], *LARGER_K)]
    cases += [(0.0, k, *EQ54_OTHERS) for k in (tuned[0], *EQ54_K)]
    cases += [(DELAY, *gains) for gains in (tuned, *DELAYED)]
    for delay, K, beta, Lambda, eps in cases:
        imperfections = dataclasses.replace(s.imperfections, input_delay=delay)
        scenario = fixed_gain_scenario(
            s.replace(imperfections=imperfections), [K] * 4 + [beta] * 4 + [Lambda] * 4, eps
        )
        head = (
            f"input delay {delay:g} s, K {K:.4g}, beta {beta:.4g}, Lambda {Lambda:.4g}, "
            f"eps {eps:.3g}:"
        )
        try:
            r = simulate(scenario)
        except SimulationError as err:
            print(head, "FAILED", str(err).split(" (|.|")[0])
            continue
        tail = np.max(np.abs(r.e[r.t > 2.5]), axis=0)
        print(head, "tracks, max |e_i| over the last 0.5 s", np.round(tail, 4).tolist())


if __name__ == "__main__":
    main()
