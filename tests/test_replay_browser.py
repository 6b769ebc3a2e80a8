"""The replay page in a real browser: headless Chromium shows the aircraft and it moves.

Skips (with the reason) only when no Chromium is installed; ``.ci/run`` installs Debian's
``chromium``. WebGL runs on Chromium's software renderer (--disable-gpu).
"""

import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread
from pydrake.geometry import Meshcat

from drake_osprey.io.replay import ReplayParameters, write_replay_html
from drake_osprey.simulation import simulate

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
WINDOW = (800, 600)


def _browser():
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    pytest.skip(
        "no Chromium browser found (tried " + ", ".join(BROWSERS) + "); "
        "install it with `apt-get install -y chromium` (.ci/run does)"
    )


def _screenshot(html: Path, png: Path, virtual_time_ms: int) -> np.ndarray:
    """Loads ``html`` headless for ``virtual_time_ms`` of page time; returns RGB in [0, 1]."""
    with tempfile.TemporaryDirectory(prefix="chromium-profile-") as profile:
        cmd = [
            _browser(),
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            f"--user-data-dir={profile}",
            f"--screenshot={png}",
            f"--window-size={WINDOW[0]},{WINDOW[1]}",
            f"--virtual-time-budget={virtual_time_ms}",
            html.resolve().as_uri(),
        ]
        run = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    assert png.exists(), f"no screenshot (exit {run.returncode}): {run.stderr[-2000:]}"
    return imread(str(png))[..., :3]


def _near(image: np.ndarray, rgba, tolerance: float = 0.25) -> np.ndarray:
    """Mask of the pixels within ``tolerance`` (max abs per channel) of a shape colour,
    allowing for shading: the colour is compared after scaling to the pixel's brightness."""
    color = np.asarray(rgba[:3], dtype=float)
    brightness = image.max(axis=-1, keepdims=True) / max(color.max(), 1e-9)
    return np.all(np.abs(image - brightness * color) < tolerance, axis=-1) & (
        image.max(axis=-1) - image.min(axis=-1) > 0.25
    )


def _colored(image: np.ndarray) -> np.ndarray:
    """Saturated pixels: Meshcat's background and grid are grey, the aircraft is not."""
    return image.max(axis=-1) - image.min(axis=-1) > 0.25


@pytest.fixture(scope="module")
def replay_page(tmp_path_factory):
    _browser()
    folder = tmp_path_factory.mktemp("replay")
    return write_replay_html(simulate(), folder / "replay.html")


def test_screenshot_shows_the_aircraft(replay_page, tmp_path):
    image = _screenshot(replay_page, tmp_path / "shot.png", 3000)
    assert image.shape[:2] == (WINDOW[1], WINDOW[0])
    shape = ReplayParameters().shape
    wing = _near(image, shape.wing_color).sum()
    tail = _near(image, shape.tail_color).sum()
    # The wings cover several thousand pixels at 800x600 from the default camera; the tail
    # over a thousand. A blank or grey canvas has almost none (see the empty-scene test).
    print(f"wing-coloured pixels: {wing}, tail-coloured pixels: {tail}")
    assert wing > 2000, f"wing-coloured pixels: {wing}"
    assert tail > 500, f"tail-coloured pixels: {tail}"


def test_the_aircraft_moves_during_playback(replay_page, tmp_path):
    """Early (level flight at t ~ 0) and late (theta ~ 0.44 rad) frames differ."""
    early = _colored(_screenshot(replay_page, tmp_path / "early.png", 200))
    late = _colored(_screenshot(replay_page, tmp_path / "late.png", 12000))
    changed = np.logical_xor(early, late).sum()
    assert changed > 1000, f"aircraft pixels that changed: {changed}"


def test_empty_scene_has_no_aircraft_pixels(tmp_path):
    """Negative control for the pixel count: Meshcat's own page without the aircraft."""
    meshcat = Meshcat()
    try:
        html = meshcat.StaticHtml()
    finally:
        del meshcat
    page = tmp_path / "empty.html"
    page.write_text(html, encoding="utf-8")
    image = _screenshot(page, tmp_path / "empty.png", 3000)
    shape = ReplayParameters().shape
    # Only Meshcat's thin axis triad is coloured here.
    assert _near(image, shape.wing_color).sum() < 200
    assert _near(image, shape.tail_color).sum() < 200
