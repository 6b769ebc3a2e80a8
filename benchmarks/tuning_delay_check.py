"""The gains tuned with one sample of input delay, run at 0, 1 and 2 samples of delay.

``python -m benchmarks.tuning_delay_check [--study FOLDER]`` loads a ``drake-osprey tune``
study's ``tuned_scenario.yaml`` (``--study``: default the committed
``docs/tuning/sample_rate_200_delay``: 200 Hz, input_delay 5 ms, the tuned gains), runs it
(20 s, the paper's x(0)) with input_delay 0, 0.005 and 0.01 s, and prints one line per
delay: int e^T Q e dt and the max |e_i| over the last 5 s (units of e), or where the run
diverges.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from drake_osprey.scenario import load_scenario
from drake_osprey.simulation import SimulationError, simulate
from drake_osprey.studies.tuning.runs import run_metrics

STUDY = Path(__file__).resolve().parent.parent / "docs" / "tuning" / "sample_rate_200_delay"

#: the input delays run (s): none, one and two samples of the 200 Hz controller
DELAYS = (0.0, 0.005, 0.01)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", type=Path, default=STUDY, help="a tune study's --out")
    study = parser.parse_args(argv).study
    s = load_scenario(str(study / "tuned_scenario.yaml"))
    for delay in DELAYS:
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
