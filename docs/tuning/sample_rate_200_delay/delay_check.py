"""The gains tuned with one sample of input delay, run at 0, 1 and 2 samples of delay.

Loads docs/tuning/sample_rate_200_delay/tuned_scenario.yaml (200 Hz, input_delay 5 ms,
the tuned gains) and runs the paper scenario (20 s, paper x(0)) with input_delay 0,
0.005 and 0.01 s, printing int e^T Q e dt and the max |e_i| over the last 5 s (units of
e). Its output, delay_check.txt, is quoted in the tuning documentation. Run from the
repository root:

    PYTHONPATH=$PWD python docs/tuning/sample_rate_200_delay/delay_check.py
"""

import dataclasses
from pathlib import Path

import numpy as np

from drake_osprey.scenario import load_scenario
from drake_osprey.simulation import SimulationError, simulate
from drake_osprey.studies.tuning.runs import run_metrics


def main() -> None:
    """Prints one line per input delay (s)."""
    s = load_scenario(str(Path(__file__).with_name("tuned_scenario.yaml")))
    for delay in (0.0, 0.005, 0.01):
        scenario = s.replace(imperfections=dataclasses.replace(s.imperfections, input_delay=delay))
        try:
            m = run_metrics(simulate(scenario))
        except SimulationError as err:
            print(f"input delay {delay:g} s: FAILED {str(err).split(' (|.|')[0]}")
            continue
        steady = np.round(m["max_steady_state_error"], 4).tolist()
        print(f"input delay {delay:g} s: ise {m['ise']:.4g}, max |e_i| over the last 5 s {steady}")


if __name__ == "__main__":
    main()
