"""The envelope rows' bisection on the 6-DOF plant: the bracket it ends in against a
known boundary, and the turbulence-intensity row's bracket against the tail error computed
here from the runs' own signals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from drake_osprey.studies.aircraft.envelope import geometric_bisection


@pytest.mark.parametrize("good, bad", [(0.01, 4.0), (1000.0, 5.0)])
def test_geometric_bisection_brackets_a_known_boundary(good, bad):
    boundary = 0.3 if good < bad else 23.0
    calls = []

    def ok(x):
        calls.append(x)
        return x <= boundary if good < bad else x >= boundary

    low, high = geometric_bisection(ok, good, bad, 6)
    assert len(calls) == 6
    assert ok(low) and not ok(high)
    # the boundary is inside the final bracket, whose log width is 1/64 of the first
    assert min(low, high) <= boundary <= max(low, high)
    assert math.log(high / low) == pytest.approx(math.log(bad / good) / 64, rel=1e-12)


@pytest.mark.slow
def test_turbulence_intensity_row_bracket_against_the_tail_error(tmp_path):
    from drake_osprey.loop.sixdof import SHIPPED_SCENARIO
    from drake_osprey.scenario import load_scenario
    from drake_osprey.simulation import SimulationError, simulate
    from drake_osprey.studies.aircraft.envelope import TAIL_TOLERANCE, turbulence_intensity_row

    base = tmp_path / "short.yaml"
    short = load_scenario(SHIPPED_SCENARIO).shortened(8.0, steady_state_window=2.0)
    base.write_text(short.to_yaml(), encoding="utf-8")
    row = turbulence_intensity_row(
        str(base), "robust_optimal", low=0.01, high=4.0, iterations=2, progress=lambda _: None
    )
    assert row.passing is not None and row.failing is not None and row.runs == 4
    assert row.passing < row.failing

    def tail_ratio(intensity):
        """max over outputs of (max |y - y_m| over the steady-state window) / its tolerance
        (a run that stops: inf)."""
        scenario = load_scenario(
            str(base),
            overrides=("plant.turbulence=moderate", f"plant.turbulence_intensity={intensity}"),
        )
        try:
            result = simulate(scenario)
        except SimulationError:
            return math.inf
        tail = result.t >= result.t[-1] - scenario.steady_state_window
        error = np.abs(result.y[tail] - result.y_m[tail]).max(axis=0)
        return float(np.max(error / np.array(TAIL_TOLERANCE)))

    assert tail_ratio(row.passing) <= 1.0 < tail_ratio(row.failing)
