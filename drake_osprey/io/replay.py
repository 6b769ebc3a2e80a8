"""A 3D replay of a run as one self-contained HTML page (Drake's Meshcat recording).

A simple aircraft built from Drake shapes (ellipsoid fuselage, box wings, tailplane and
fin) hovers above the origin of Meshcat's z-up world; its attitude follows the run: pitch
theta (state ``pitch_angle``), bank phi (``bank_angle``) and heading psi = int r dt, the
time integral of the yaw rate state (a simplification for the replay; the exact Euler
kinematics psi_dot = (q sin phi + r cos phi) / cos theta are not used). The states are
perturbations about trim, so the aircraft rotates in place; the grid shows the heading
change.

The attitude is the aerospace Z-Y-X sequence (yaw, pitch, roll) written in Drake's
x-forward, y-left, z-up frame: R = Rz(-psi) Ry(-theta) Rx(phi). Positive theta lifts the
nose, positive phi lowers the right wing, positive psi turns the nose right.

The integrator's non-uniform samples are resampled (linear interpolation) to
``frames_per_second`` for the animation. :func:`write_replay_html` records the frames
with ``Meshcat.StartRecording``/``SetTransform(..., time_in_recording=t)``, publishes
the recording and saves ``Meshcat.StaticHtml()``: the page replays the flight with the
Meshcat "Animations" controls (play, pause, time slider, time scale) and needs no server.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.geometry import Box, Ellipsoid, Meshcat, Rgba
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

__all__ = [
    "AircraftShape",
    "ReplayParameters",
    "aircraft_rotation",
    "attitude_frames",
    "replay_html",
    "write_replay_html",
]

#: Meshcat path of the aircraft; its children are the shapes.
AIRCRAFT_PATH = "/drake_osprey/aircraft"


@dataclass(frozen=True)
class AircraftShape:
    """Sizes (m) and colours (r, g, b, a in [0, 1]) of the replay's aircraft shape."""

    fuselage_length: float = 2.0
    fuselage_diameter: float = 0.24
    wingspan: float = 2.6
    wing_chord: float = 0.38
    wing_thickness: float = 0.04
    wing_position: float = 0.15  # wing centre ahead of the origin
    tail_arm: float = 0.85  # tail centre behind the origin
    tailplane_span: float = 0.9
    tail_chord: float = 0.26
    fin_height: float = 0.38
    body_color: tuple[float, float, float, float] = (0.85, 0.85, 0.88, 1.0)
    wing_color: tuple[float, float, float, float] = (0.15, 0.35, 0.75, 1.0)
    tail_color: tuple[float, float, float, float] = (0.8, 0.25, 0.2, 1.0)

    def validate(self, path: str = "shape") -> None:
        """Raises ValueError naming the field (``shape.wingspan``) unless every size is positive
        and finite, the positions are finite and every colour is 4 numbers in [0, 1].
        """
        for name in (
            "fuselage_length",
            "fuselage_diameter",
            "wingspan",
            "wing_chord",
            "wing_thickness",
            "tailplane_span",
            "tail_chord",
            "fin_height",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{path}.{name}: must be positive and finite, got {value}")
        for name in ("wing_position", "tail_arm"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{path}.{name}: must be finite")
        for name in ("body_color", "wing_color", "tail_color"):
            rgba = getattr(self, name)
            if len(rgba) != 4 or not all(0.0 <= c <= 1.0 for c in rgba):
                raise ValueError(f"{path}.{name}: must be 4 numbers in [0, 1], got {rgba}")


@dataclass(frozen=True)
class ReplayParameters:
    """Choices of the replay: frame rate, which plant states give the attitude, camera."""

    frames_per_second: float = 30.0
    pitch_index: int = 3  # theta, rad (state pitch_angle)
    bank_index: int = 7  # phi, rad (state bank_angle)
    yaw_rate_index: int = 6  # r, rad/s (state yaw_rate); heading psi = int r dt
    altitude: float = 1.0  # m, height of the aircraft above Meshcat's ground grid
    camera_position: tuple[float, float, float] = (-2.6, -3.0, 2.2)  # m, world frame
    camera_target: tuple[float, float, float] = (0.0, 0.0, 1.0)  # m, world frame
    shape: AircraftShape = AircraftShape()

    def validate(self, n: int, path: str = "replay") -> None:
        """Raises ValueError naming the field unless the frame rate is positive, the state indices
        are in [0, n), the altitude is finite and the camera is a 3-vector away from its target;
        then checks the shape.
        """
        fps = self.frames_per_second
        if not (math.isfinite(fps) and fps > 0):
            raise ValueError(f"{path}.frames_per_second: must be positive, got {fps}")
        for name in ("pitch_index", "bank_index", "yaw_rate_index"):
            index = getattr(self, name)
            if not 0 <= index < n:
                raise ValueError(f"{path}.{name}: must be in [0, {n}), got {index}")
        if not math.isfinite(self.altitude):
            raise ValueError(f"{path}.altitude: must be finite, got {self.altitude}")
        camera = np.asarray(self.camera_position, float)
        target = np.asarray(self.camera_target, float)
        if camera.shape != (3,) or target.shape != (3,) or np.allclose(camera, target):
            raise ValueError(
                f"{path}.camera_position: must be a 3-vector distinct from camera_target"
            )
        self.shape.validate(f"{path}.shape")


def aircraft_rotation(theta: float, phi: float, psi: float) -> RotationMatrix:
    """Attitude in Drake's z-up frame: R = Rz(-psi) Ry(-theta) Rx(phi) (module docstring)."""
    return RotationMatrix(RollPitchYaw(phi, -theta, -psi))


def attitude_frames(t, x, parameters: ReplayParameters | None = None):
    """Resamples a run to the replay's frame rate.

    ``t`` (N,) are the run's sample times [s], ``x`` (N, n) the plant states [state units].
    Returns (frame_times, theta, phi, psi), each of shape (F,), frame_times in s and the angles
    in rad, with frame_times = t[0] + k / fps up to t[-1]; psi = int r dt by the trapezoidal
    rule on the original samples.
    """
    parameters = ReplayParameters() if parameters is None else parameters
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t: needs at least 2 samples, got shape {t.shape}")
    if x.ndim != 2 or x.shape[0] != t.size:
        raise ValueError(f"x: must have shape ({t.size}, n), got {x.shape}")
    if np.any(np.diff(t) < 0):
        raise ValueError("t: must be non-decreasing")
    parameters.validate(x.shape[1])
    r = x[:, parameters.yaw_rate_index]
    psi_samples = np.concatenate([[0.0], np.cumsum(0.5 * (r[1:] + r[:-1]) * np.diff(t))])
    count = int(math.floor((t[-1] - t[0]) * parameters.frames_per_second + 1e-9)) + 1
    frame_times = t[0] + np.arange(count) / parameters.frames_per_second
    theta = np.interp(frame_times, t, x[:, parameters.pitch_index])
    phi = np.interp(frame_times, t, x[:, parameters.bank_index])
    psi = np.interp(frame_times, t, psi_samples)
    return frame_times, theta, phi, psi


def _rgba(values) -> Rgba:
    return Rgba(*values)


def _add_aircraft(meshcat: Meshcat, shape: AircraftShape) -> None:
    """Fuselage, wings, tailplane and fin as children of :data:`AIRCRAFT_PATH`."""
    s = shape
    parts = {
        "fuselage": (
            Ellipsoid(s.fuselage_length / 2, s.fuselage_diameter / 2, s.fuselage_diameter / 2),
            (0.0, 0.0, 0.0),
            s.body_color,
        ),
        "wings": (
            Box(s.wing_chord, s.wingspan, s.wing_thickness),
            (s.wing_position, 0.0, 0.0),
            s.wing_color,
        ),
        "tailplane": (
            Box(s.tail_chord, s.tailplane_span, s.wing_thickness),
            (-s.tail_arm, 0.0, 0.0),
            s.tail_color,
        ),
        "fin": (
            Box(s.tail_chord, s.wing_thickness, s.fin_height),
            (-s.tail_arm, 0.0, s.fin_height / 2),
            s.tail_color,
        ),
    }
    for name, (geometry, position, color) in parts.items():
        path = f"{AIRCRAFT_PATH}/{name}"
        meshcat.SetObject(path, geometry, _rgba(color))
        meshcat.SetTransform(path, RigidTransform(np.array(position, dtype=float)))


def replay_html(t, x, parameters: ReplayParameters | None = None) -> str:
    """The self-contained replay page for sample times ``t`` (N,) [s] and plant states ``x`` (N, n)
    [state units]; see the module docstring.
    """
    parameters = ReplayParameters() if parameters is None else parameters
    frame_times, theta, phi, psi = attitude_frames(t, x, parameters)
    meshcat = Meshcat()
    try:
        _add_aircraft(meshcat, parameters.shape)
        meshcat.SetCameraPose(
            np.asarray(parameters.camera_position, float),
            np.asarray(parameters.camera_target, float),
        )
        meshcat.StartRecording(
            frames_per_second=parameters.frames_per_second,
            set_visualizations_while_recording=False,
        )
        position = np.array([0.0, 0.0, parameters.altitude])
        start = frame_times[0]
        for time, th, ph, ps in zip(frame_times, theta, phi, psi):
            pose = RigidTransform(aircraft_rotation(th, ph, ps), position)
            meshcat.SetTransform(AIRCRAFT_PATH, pose, time_in_recording=float(time - start))
        meshcat.StopRecording()
        # The scene before the animation plays shows the first frame's attitude.
        first = RigidTransform(aircraft_rotation(theta[0], phi[0], psi[0]), position)
        meshcat.SetTransform(AIRCRAFT_PATH, first)
        meshcat.PublishRecording()
        html = meshcat.StaticHtml()
    finally:
        del meshcat  # stops Meshcat's local server thread
    return html


def write_replay_html(result, path, parameters: ReplayParameters | None = None) -> Path:
    """Writes the replay of a :class:`~drake_osprey.result.SimulationResult` to
    ``path`` (atomically) and returns the path."""
    from drake_osprey.io.atomic import write_text

    html = replay_html(result.t, result.x, parameters)
    path = Path(path)
    write_text(path, html)
    return path
