"""The committed robustness envelope's input-delay bracket, checked against an independent
simulation: the method-of-steps reference of ``test_transport_delay`` (the paper's loop in
numpy with the continuous robust optimal controller of eq. 23-24, fixed-step RK4 on a grid
of T / 4, the delayed u read from the recorded history), run on the study's 20 s horizon
from its draw-0 x(0) at both ends of the bracket that ``docs/robustness/envelope.csv``
states. The specification the bracket rests on is the tail max |e_i| <= 1e-3 over the last
5 s (the records say it is the binding one: every run finishes, the RMS stays near nominal).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from test_transport_delay import method_of_steps

from drake_osprey.scenario import load_scenario
from drake_osprey.studies.robustness.parameters import FULL
from drake_osprey.studies.robustness.study import _base, _initial_states

ROBUSTNESS = Path(__file__).resolve().parent.parent / "docs" / "robustness"
#: the reference's tail against the committed record's: within this fraction
TAIL_RTOL = 0.05


def _bracket(controller: str, imperfection: str) -> tuple[float, float]:
    with open(ROBUSTNESS / "envelope.csv", newline="") as f:
        for row in csv.DictReader(f):
            if row["controller"] == controller and row["imperfection"] == imperfection:
                assert row["status"] == "bracketed"
                return float(row["passing"]), float(row["failing"])
    raise AssertionError(f"no {controller} {imperfection} row in envelope.csv")


def _recorded_tail(controller: str, delay: float) -> np.ndarray:
    """max |e_i| over the tail of draw 0's committed record at the sweep point nearest
    ``delay`` (envelope.csv rounds the bracket to 4 digits)."""
    records = sorted(ROBUSTNESS.glob(f"runs/{controller}__input_delay__*__d0.json"))
    values = [float(p.name.split("__")[2]) for p in records]
    nearest = records[int(np.argmin(np.abs(np.array(values) - delay)))]
    record = json.loads(nearest.read_text())
    assert record["status"] == "ok"
    return np.array(record["metrics"]["max_tail"])


@pytest.mark.parametrize("end", ["passing", "failing"])
@pytest.mark.slow
def test_the_input_delay_bracket_holds_in_an_independent_method_of_steps_run(end):
    passing, failing = _bracket("robust_optimal", "input_delay")
    delay = passing if end == "passing" else failing
    base = _base(FULL)
    x0 = _initial_states(base, FULL)[0]
    scenario = load_scenario(
        overrides=[
            ("initial_state", list(x0)),
            ("final_time", FULL.final_time),
            ("imperfections.input_delay", delay),
        ]
    )
    times, errors = method_of_steps(scenario, delay, FULL.final_time)
    window = FULL.specification.window
    tail = np.max(np.abs(errors[times >= FULL.final_time - window]), axis=0)
    spec = FULL.specification.max_error
    assert (np.max(tail) <= spec) == (end == "passing")
    recorded = _recorded_tail("robust_optimal", delay)
    np.testing.assert_allclose(np.max(tail), np.max(recorded), rtol=TAIL_RTOL)
