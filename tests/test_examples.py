"""The worked examples of drake_osprey.examples, and their results."""

import subprocess
import sys

import numpy as np
import pytest

from drake_osprey.examples import longitudinal, sensor_noise_saturation
from drake_osprey.lemma1 import sdu_factorize
from drake_osprey.scenario import paper_scenario

PAPER = paper_scenario()


# ------------------------------------------------------------------ noise and saturation


@pytest.fixture(scope="module")
def noise_runs():
    parameters = sensor_noise_saturation.NoiseSaturationParameters()
    noisy = sensor_noise_saturation.run(parameters)
    clean = sensor_noise_saturation.run(parameters, noise=False)
    return parameters, noisy, clean


def test_noise_leaves_a_bounded_tracking_error(noise_runs):
    parameters, noisy, clean = noise_runs
    std = np.array(parameters.noise_std)
    assert np.all(np.isfinite(noisy.e))
    # Bounded: the true error stays within a few noise standard deviations in steady
    # state; after the first second the worst error is the elevator-saturation transient
    # at the pitch step, well below 0.3 rad/s.
    assert np.all(noisy.max_steady_state_error < 5 * std)
    assert np.max(np.abs(noisy.e[noisy.t > 1.0])) < 0.3
    # ... and bigger than without noise (same saturation), by orders of magnitude.
    assert np.all(noisy.max_steady_state_error > 100 * clean.max_steady_state_error)


def test_saturation_is_active_and_respected(noise_runs):
    parameters, noisy, clean = noise_runs
    limits = np.array(parameters.control_limits)
    assert np.all(np.abs(noisy.u) <= limits + 1e-12)
    # The elevator sits on its limit for seconds in both runs (noise-free peak is ~2.1).
    assert clean.time_saturated()[0] > 1.0 and noisy.time_saturated()[0] > 1.0
    # Without noise the saturated loop still recovers the tracking of the paper run.
    assert np.all(clean.max_steady_state_error < 1e-4)


def test_noise_parameters_are_validated():
    bad = sensor_noise_saturation.NoiseSaturationParameters(noise_std=(0.1, 0.1))
    with pytest.raises(ValueError, match="example.noise_std: must have 4 entries"):
        sensor_noise_saturation.run(bad)


@pytest.mark.slow
def test_noise_example_runs_as_a_module():
    run = subprocess.run(
        [sys.executable, "-m", "drake_osprey.examples.sensor_noise_saturation"],
        capture_output=True,
        text=True,
        check=True,
        timeout=300,
    )
    assert "max |e| over the last 5 s" in run.stdout and "elevator" in run.stdout


# ------------------------------------------------------------------ longitudinal subsystem


def test_longitudinal_matrices_are_the_paper_blocks():
    """Independent slicing of the paper's matrices (eq. 48-52)."""
    lon = longitudinal.longitudinal_scenario()
    A, B, C = PAPER.model.A_matrix, PAPER.model.B_matrix, PAPER.model.C_matrix
    np.testing.assert_array_equal(lon.model.A_matrix, A[:4, :4])
    np.testing.assert_array_equal(lon.model.B_matrix, B[:4, :2])
    np.testing.assert_array_equal(lon.model.C_matrix, C[:2, :4])
    np.testing.assert_array_equal(
        lon.reference_model.A_m_matrix, PAPER.reference_model.A_m_matrix[:4, :4]
    )
    np.testing.assert_array_equal(
        lon.reference_model.B_m_matrix, PAPER.reference_model.B_m_matrix[:4, :2]
    )
    assert lon.model.n == 4 and lon.model.m == 2
    # f_lon: only the gravity term on the velocity row
    assert [(t.row, t.state_index) for t in lon.model.disturbance_terms] == [(0, 3)]
    np.testing.assert_array_equal(lon.gust.direction_vector, PAPER.gust.direction_vector[:4])


def test_longitudinal_has_its_own_factorisation():
    lon = longitudinal.longitudinal_scenario()
    CB = lon.model.C_matrix @ lon.model.B_matrix
    S, D, U = sdu_factorize(CB)
    assert S.shape == (2, 2)
    np.testing.assert_allclose(S @ D @ U, CB, atol=1e-15)
    assert np.all(np.linalg.eigvalsh(S) > 0)


def test_longitudinal_tracks_its_reference():
    result = longitudinal.run()
    errors = result.max_steady_state_error()  # last 5 s
    assert errors["pitch_rate"] < 1e-4  # rad/s
    assert errors["velocity"] < 1e-4  # m/s
    assert result.y.shape[1] == 2 and result.x.shape[1] == 4


def test_subsystem_cut_refuses_a_coupling():
    """Keeping the longitudinal states but the lateral outputs drops coupled columns."""
    bad = longitudinal.Subsystem(states=(0, 1, 2, 3), inputs=(0, 1), outputs=(2, 3))
    with pytest.raises(ValueError, match="model.C"):
        longitudinal.subsystem_scenario(PAPER, bad)


def test_longitudinal_example_runs_as_a_module():
    run = subprocess.run(
        [sys.executable, "-m", "drake_osprey.examples.longitudinal"],
        capture_output=True,
        text=True,
        check=True,
        timeout=300,
    )
    assert "n = 4, m = 2" in run.stdout and "max |e| over the last 5 s" in run.stdout
