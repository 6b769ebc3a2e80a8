"""How close the tuned 200 Hz gains are to the roll channel's stability limit.

Runs the paper scenario for 3 s with the discrete-time controller at 200 Hz and shared
diagonal gains (K, beta, Lambda, eps), printing whether each run tracks (max |e_i| over
the last 0.5 s) or where it diverges; then the same with one sample (5 ms) of input
delay (imperfections.input_delay). Its output, stability_edge.txt, is quoted in the
tuning documentation. Run from the repository root:

    PYTHONPATH=$PWD python docs/tuning/sample_rate_200/stability_edge.py
"""

import dataclasses

import numpy as np

from drake_osprey.scenario import paper_scenario
from drake_osprey.simulation import SimulationError, simulate
from drake_osprey.studies.tuning.common import fixed_gain_scenario

TUNED = (280.5, 109.4, 9.4, 5.09e-4)  # docs/tuning/sample_rate_200/tuned_gains.yaml, rounded
EQ54_OTHERS = (78.4, 2.0, 1e-3)  # beta (geometric mean of eq. 54's), Lambda, eps


def main() -> None:
    """Prints one line per gain set (K, beta, Lambda in their units, eps in units of e)."""
    p = paper_scenario()
    s = p.replace(
        final_time=3.0,
        metrics=dataclasses.replace(p.metrics, steady_state_window=1.0),
        controller=dataclasses.replace(p.controller, sample_rate=200.0),
    )
    cases = [(0.0, k, *TUNED[1:]) for k in (TUNED[0], 290.0, 300.0)]
    cases += [(0.0, k, *EQ54_OTHERS) for k in (280.5, 270.0, 250.0)]
    delayed = [TUNED, (150.0, 50.0, 2.0, 1e-3), (100.0, 30.0, 2.0, 1e-3), (60.0, 30.0, 1.0, 1e-3)]
    cases += [(0.005, *gains) for gains in delayed]
    for delay, K, beta, Lambda, eps in cases:
        imperfections = dataclasses.replace(s.imperfections, input_delay=delay)
        scenario = fixed_gain_scenario(
            s.replace(imperfections=imperfections), [K] * 4 + [beta] * 4 + [Lambda] * 4, eps
        )
        head = f"input delay {delay:g} s, K {K:g}, beta {beta:g}, Lambda {Lambda:g}, eps {eps:g}:"
        try:
            r = simulate(scenario)
        except SimulationError as err:
            print(head, "FAILED", str(err).split(" (|.|")[0])
            continue
        tail = np.max(np.abs(r.e[r.t > 2.5]), axis=0)
        print(head, "tracks, max |e_i| over the last 0.5 s", np.round(tail, 4).tolist())


if __name__ == "__main__":
    main()
