"""The replay: attitude math, resampling, and the HTML page (without a browser)."""

import base64
import math
import re

import numpy as np
import pytest

from drake_osprey import cli
from drake_osprey.io.replay import (
    ReplayParameters,
    aircraft_rotation,
    attitude_frames,
    replay_html,
)

NOSE = np.array([1.0, 0.0, 0.0])  # body x forward
RIGHT_WING = np.array([0.0, -1.0, 0.0])  # body y points left in Drake's frame


@pytest.mark.parametrize(
    "theta, phi, psi", [(0.3, 0.0, 0.0), (0.0, 0.4, 0.0), (0.44, 0.2, 0.1), (-0.2, -0.5, 2.0)]
)
def test_attitude_convention(theta, phi, psi):
    """Nose elevation is theta, the right wing drops by phi, positive psi turns right."""
    R = aircraft_rotation(theta, phi, psi).matrix()
    nose = R @ NOSE
    wing = R @ RIGHT_WING
    assert math.asin(nose[2]) == pytest.approx(theta, abs=1e-12)
    # heading: nose direction in the ground plane, clockwise seen from above
    assert math.atan2(-nose[1], nose[0]) == pytest.approx(psi, abs=1e-12)
    # Z-Y-X Euler: the right wing's height is -sin(phi) cos(theta)
    assert wing[2] == pytest.approx(-math.sin(phi) * math.cos(theta), abs=1e-12)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)


def test_resampling_and_heading_integral():
    """Non-uniform samples of known signals, resampled to 30 fps; psi = int r dt."""
    rng = np.random.default_rng(3)
    t = np.sort(np.concatenate([[0.0, 2.0], rng.uniform(0, 2.0, 3000)]))
    x = np.zeros((t.size, 8))
    x[:, 3] = 0.1 * t  # theta, linear: interpolation is exact
    x[:, 7] = -0.2 * t  # phi
    x[:, 6] = np.cos(t)  # r: psi = sin(t)
    frame_times, theta, phi, psi = attitude_frames(t, x, ReplayParameters(frames_per_second=30))
    assert frame_times.size == 61
    np.testing.assert_allclose(np.diff(frame_times), 1 / 30, atol=1e-12)
    np.testing.assert_allclose(theta, 0.1 * frame_times, atol=1e-12)
    np.testing.assert_allclose(phi, -0.2 * frame_times, atol=1e-12)
    np.testing.assert_allclose(psi, np.sin(frame_times), atol=1e-5)


@pytest.mark.parametrize(
    "parameters, message",
    [
        (ReplayParameters(frames_per_second=0.0), "replay.frames_per_second"),
        (ReplayParameters(pitch_index=8), "replay.pitch_index"),
        (ReplayParameters(camera_position=(0.0, 0.0, 1.0)), "replay.camera_position"),
    ],
)
def test_bad_parameters_name_the_field(parameters, message):
    t = np.linspace(0, 1, 5)
    with pytest.raises(ValueError, match=message):
        attitude_frames(t, np.zeros((5, 8)), parameters)


def test_too_few_samples():
    with pytest.raises(ValueError, match="t: needs at least 2 samples"):
        attitude_frames([0.0], np.zeros((1, 8)))


def test_html_is_self_contained():
    t = np.linspace(0.0, 1.0, 11)
    x = np.zeros((11, 8))
    x[:, 3] = 0.3 * t
    html = replay_html(t, x)
    assert html.lstrip().lower().startswith("<!doctype html>")
    assert "<script src=" not in html  # three.js and meshcat are inline
    # The scene is a list of inline msgpack commands (base64 data URIs).
    commands = [
        base64.b64decode(blob)
        for blob in re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    ]
    for part in ("fuselage", "wings", "tailplane", "fin"):
        path = f"/drake_osprey/aircraft/{part}".encode()
        assert any(b"set_object" in c and path in c for c in commands), part
    animations = [c for c in commands if b"set_animation" in c]
    assert len(animations) == 1
    assert b"/drake_osprey/aircraft" in animations[0] and b"quaternion" in animations[0]


def test_cli_simulate_html(tmp_path):
    out = tmp_path / "out"
    html = tmp_path / "replay.html"
    code = cli.main(
        ["simulate", "--out", str(out), "--no-figures", "--final-time", "6", "--html", str(html)]
    )
    assert code == 0
    text = html.read_text(encoding="utf-8")
    assert "embedded-json" in text and len(text) > 100_000
