"""The boundary search finds a known boundary on a toy criterion."""

from __future__ import annotations

import math

import pytest

from drake_osprey.studies.robustness.search import Sweep, find_boundaries


def test_bisection_brackets_known_boundaries():
    # pass when value <= 3.7 (log sweep) and when value >= 0.25 (linear sweep, good end high)
    sweeps = [Sweep(("a",), 0.01, 100.0, log=True), Sweep(("b",), 1.0, 0.0, log=False)]
    batches = []

    def evaluate(points):
        batches.append(len(points))
        return [v <= 3.7 if s.key == ("a",) else v >= 0.25 for s, v in points]

    a, b = find_boundaries(sweeps, evaluate, iterations=30)
    assert a.passing <= 3.7 < a.failing and math.log(a.failing / a.passing) < 1e-6
    assert b.failing < 0.25 <= b.passing and b.passing - b.failing < 1e-6
    assert a.boundary == pytest.approx(3.7, rel=1e-6) and b.boundary == pytest.approx(
        0.25, abs=1e-6
    )
    assert batches[0] == 4 and all(n == 2 for n in batches[1:])  # one batch per level


def test_unbracketed_sweeps():
    sweeps = [Sweep(("x",), 1.0, 10.0), Sweep(("y",), 1.0, 10.0)]
    x, y = find_boundaries(sweeps, lambda pts: [s.key == ("y",) for s, _ in pts], 5)
    assert x.status == "fails everywhere" and x.boundary is None
    assert y.status == "holds everywhere" and y.passing == 10.0
