"""Step metrics against closed forms, python-control's step_info, and the paper run."""

from __future__ import annotations

import numpy as np
import pytest

import drake_osprey as osp
from drake_osprey.step_metrics import step_metrics, step_response, step_segments


def test_first_order_closed_form_on_non_uniform_samples():
    tau = 0.3
    rng = np.random.default_rng(1)
    t = np.sort(np.concatenate([[0.0, 5.0], rng.uniform(0, 5, 400)]))
    y = 2.0 + 3.0 * (1 - np.exp(-t / tau))  # from 2 to 5
    got = step_response(t, y, 2.0, 5.0)
    # interpolation error on ~0.0125 s spacing of a smooth curve
    assert got["rise_time"] == pytest.approx(tau * np.log(9.0), abs=2e-3)
    assert got["settling_time"] == pytest.approx(tau * np.log(50.0), abs=2e-3)
    assert got["overshoot"] == 0.0


def test_second_order_overshoot_closed_form_and_step_info():
    control = pytest.importorskip("control")
    zeta, wn = 0.3, 4.0
    system = control.tf([wn**2], [1, 2 * zeta * wn, wn**2])
    t = np.linspace(0, 8, 80001)
    _, y = control.step_response(system, t)
    got = step_response(t, y, 0.0, 1.0)
    expected = 100 * np.exp(-zeta * np.pi / np.sqrt(1 - zeta**2))
    assert got["overshoot"] == pytest.approx(expected, rel=1e-4)
    info = control.step_info(y, t, yfinal=1.0)
    assert got["rise_time"] == pytest.approx(info["RiseTime"], abs=2e-4)
    assert got["settling_time"] == pytest.approx(info["SettlingTime"], abs=2e-4)


def test_paper_run_segments():
    s = osp.paper_scenario()
    assert step_segments(s.reference_command) == [(0, 2.0, 4.0), (2, 4.0, 6.0)]
    result = osp.simulate(s)
    metrics = step_metrics(result)
    assert result.summary()["step_response"] == metrics
    from drake_osprey.io.files import format_summary

    assert "pitch_rate 2-4 s" in format_summary(result.summary())
    assert [m["output"] for m in metrics] == ["pitch_rate", "roll_rate"]
    for m in metrics:
        assert 0 < m["rise_time"] < 1.0 and m["overshoot"] >= 0 and 0 < m["settling_time"] < 2.0
