"""The 6-DOF replay's frames: NED position and Euler angles to Meshcat's z-up world."""

from __future__ import annotations

import numpy as np
import pytest

from drake_osprey.io.replay_6dof import sixdof_frames


def test_frames_map_ned_to_z_up_and_keep_the_euler_angles():
    t = np.linspace(0.0, 2.0, 21)
    x = np.zeros((t.size, 12))
    x[:, 0] = 25.0 * t  # north
    x[:, 1] = 3.0 * t  # east
    x[:, 2] = -100.0 - 2.0 * t  # down: climbing at 2 m/s
    x[:, 6], x[:, 7], x[:, 8] = 0.1, 0.05 * t, 0.2 * t
    times, positions, phi, theta, psi = sixdof_frames(t, x, 10.0, distance_scale=0.1, height=2.0)
    assert times.size == 21 and times[-1] == pytest.approx(2.0)
    np.testing.assert_allclose(positions[:, 0], 2.5 * times)  # forward
    np.testing.assert_allclose(positions[:, 1], -0.3 * times)  # east is -y
    np.testing.assert_allclose(positions[:, 2], 2.0 + 0.2 * times)  # up
    np.testing.assert_allclose(phi, 0.1)
    np.testing.assert_allclose(theta, 0.05 * times)
    np.testing.assert_allclose(psi, 0.2 * times)
    with pytest.raises(ValueError, match="x: must have shape"):
        sixdof_frames(t, x[:, :8])
