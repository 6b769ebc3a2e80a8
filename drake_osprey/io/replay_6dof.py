"""The 3D replay of a 6-DOF run: the aircraft flies its path (position and attitude from
the 6-DOF state), as one self-contained HTML page (Drake's Meshcat recording).

The 6-DOF state's NED position (p_n, p_e, p_d) maps to Meshcat's z-up world as
(x, y, z) = distance_scale (p_n, -p_e, -p_d - altitude0) + (0, 0, height): north forward,
east to the right, up as up, the start at ``height`` above the grid; the scale shrinks the
flown distance (25 m/s for 20 s is 500 m) to the scene. The attitude is the state's Euler
angles (phi, theta, psi) through :func:`drake_osprey.io.replay.aircraft_rotation`. Frames
are the run resampled (linear interpolation) to ``frames_per_second``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = ["sixdof_frames", "sixdof_replay_html", "write_sixdof_replay_html"]


def sixdof_frames(t, x, frames_per_second: float = 30.0, distance_scale: float = 0.02, height=2.0):
    """(frame_times (F,), positions (F, 3) in Meshcat's world (m), phi, theta, psi (F,) rad)
    from the sample times ``t`` (N,) s and 6-DOF states ``x`` (N, 12)."""
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    if t.ndim != 1 or t.size < 2 or x.shape != (t.size, 12):
        raise ValueError(
            f"x: must have shape ({t.size}, 12) with at least 2 samples, got {x.shape}"
        )
    if not (math.isfinite(frames_per_second) and frames_per_second > 0):
        raise ValueError(f"frames_per_second: must be positive, got {frames_per_second}")
    if not (math.isfinite(distance_scale) and distance_scale > 0):
        raise ValueError(f"distance_scale: must be positive, got {distance_scale}")
    count = int(math.floor((t[-1] - t[0]) * frames_per_second + 1e-9)) + 1
    times = t[0] + np.arange(count) / frames_per_second
    state = np.array([np.interp(times, t, x[:, i]) for i in range(12)]).T
    world = np.column_stack([state[:, 0], -state[:, 1], -(state[:, 2] - x[0, 2])])
    positions = distance_scale * world + np.array([0.0, 0.0, height])
    return times, positions, state[:, 6], state[:, 7], state[:, 8]


def sixdof_replay_html(t, x, frames_per_second: float = 30.0, distance_scale: float = 0.02) -> str:
    """The self-contained replay page of a 6-DOF run: sample times ``t`` (s), 6-DOF states
    ``x`` (N, 12; state units m, m/s, rad, rad/s), frames per s (module docstring)."""
    from pydrake.geometry import Meshcat
    from pydrake.math import RigidTransform

    from drake_osprey.io.replay import (
        AIRCRAFT_PATH,
        AircraftShape,
        _add_aircraft,
        aircraft_rotation,
    )

    times, positions, phi, theta, psi = sixdof_frames(t, x, frames_per_second, distance_scale)
    meshcat = Meshcat()
    try:
        _add_aircraft(meshcat, AircraftShape())
        middle = positions[len(positions) // 2]
        meshcat.SetCameraPose(middle + np.array([-4.0, -8.0, 4.0]), middle)
        meshcat.StartRecording(
            frames_per_second=frames_per_second, set_visualizations_while_recording=False
        )
        for time, p, ph, th, ps in zip(times, positions, phi, theta, psi):
            pose = RigidTransform(aircraft_rotation(th, ph, ps), p)
            meshcat.SetTransform(AIRCRAFT_PATH, pose, time_in_recording=float(time - times[0]))
        meshcat.StopRecording()
        meshcat.SetTransform(
            AIRCRAFT_PATH,
            RigidTransform(aircraft_rotation(theta[0], phi[0], psi[0]), positions[0]),
        )
        meshcat.PublishRecording()
        html = meshcat.StaticHtml()
    finally:
        del meshcat
    return html


def write_sixdof_replay_html(result, path) -> Path:
    """Writes the replay of a 6-DOF :class:`~drake_osprey.result.SimulationResult` (its
    ``extras["aircraft_state"]``) to ``path`` atomically; returns the path."""
    from drake_osprey.io.atomic import write_text

    html = sixdof_replay_html(result.t, result.extras["aircraft_state"])
    path = Path(path)
    write_text(path, html)
    return path
