"""Metrics against closed forms."""

import numpy as np
import pytest

from drake_osprey.metrics import (
    max_steady_state_error,
    mean_squared_error,
    performance_index,
    rms_error,
)


def test_rms_of_exponential_on_nonuniform_grid():
    # e(t) = exp(-t) on [0, 5]: RMS^2 = (1 - exp(-10)) / (2 * 5).
    t = np.sort(np.concatenate([[0.0, 5.0], np.random.default_rng(1).uniform(0, 5, 4000)]))
    e = np.exp(-t)[:, None]
    assert rms_error(t, e)[0] == pytest.approx(np.sqrt((1 - np.exp(-10)) / 10), rel=1e-4)


def test_performance_index_closed_form():
    # e = exp(-t) (one output), v = -2 e, Q = 3, R = 0.5: L = (1.5 + 1) exp(-2t).
    t = np.linspace(0, 10, 20001)
    e = np.exp(-t)[:, None]
    J = performance_index(t, e, -2 * e, np.array([[3.0]]), np.array([[0.5]]))
    assert J == pytest.approx(2.5 * (1 - np.exp(-20)) / 2, rel=1e-6)


def test_max_steady_state_and_mse():
    t = np.linspace(0, 20, 2001)
    e = np.column_stack([np.exp(-t), 2 * np.exp(-t)])
    np.testing.assert_allclose(
        max_steady_state_error(t, e, 5.0), [np.exp(-15), 2 * np.exp(-15)], rtol=1e-12
    )
    expected = (1 + 4) / 2 * (1 - np.exp(-40)) / 2 / 20
    assert mean_squared_error(t, e) == pytest.approx(expected, rel=1e-4)
