"""Real-browser check: headless Chromium renders our offline HTML animation.

Chromium (Debian's ``chromium``, installed by ``.ci/run``) opens the file with DNS blocked,
so the page must render from what it inlines. A missing browser fails the test in CI (env
``CI`` set) and skips it elsewhere.
"""

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.views import meshcat as viz

pytest.importorskip("meshcat")
mpimg = pytest.importorskip("matplotlib.image")

#: Pixels of a colour class needed to say "the robot is there" in an 800×600 screenshot.
MIN_LINK_PIXELS = 500
MIN_TIP_PIXELS = 150
MIN_ROBOT_PIXELS = 2000
#: Fraction of pixels that must change between two animation times.
MIN_CHANGED_FRACTION = 0.002


@pytest.fixture(scope="module")
def chromium() -> str:
    path = shutil.which("chromium") or (
        "/usr/bin/chromium" if os.path.exists("/usr/bin/chromium") else None
    )
    if path is None:
        if os.environ.get("CI"):
            pytest.fail(
                "chromium is not installed: the browser test needs it in CI (.ci/run installs it)"
            )
        pytest.skip("chromium is not installed (apt-get install -y chromium)")
    return path


def screenshot(chromium: str, url: str, tmp_path: Path, name: str) -> np.ndarray:
    png = tmp_path / f"{name}.png"
    profile = tmp_path / f"profile-{name}"
    cmd = [
        chromium, "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--no-first-run", "--host-resolver-rules=MAP * ~NOTFOUND", f"--user-data-dir={profile}",
        f"--screenshot={png}", "--window-size=800,600", "--virtual-time-budget=5000", url,
    ]  # fmt: skip
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert png.is_file(), (
        f"chromium wrote no screenshot (status {out.returncode}): {out.stderr[-2000:]}"
    )
    keep = os.environ.get("AFBDSC_KEEP_SCREENSHOTS")
    if keep:
        Path(keep).mkdir(parents=True, exist_ok=True)
        shutil.copy(png, Path(keep) / png.name)
    return mpimg.imread(png)[..., :3]


def link_pixels(img: np.ndarray) -> np.ndarray:
    """The two-link URDF's ``link_blue`` (0.20, 0.45, 0.80), shaded."""
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return (b - r > 0.25) & (b - g > 0.1)


def tip_pixels(img: np.ndarray) -> np.ndarray:
    """The two-link URDF's ``tip_orange`` (0.95, 0.55, 0.15), shaded."""
    r, b = img[..., 0], img[..., 2]
    return (r - b > 0.3) & (r > 0.6)


def coloured_pixels(img: np.ndarray) -> np.ndarray:
    """Anything not grey: our background and grid are grey, robots and ghost are not."""
    return img.max(axis=-1) - img.min(axis=-1) > 0.15


def test_two_link_animation_renders_and_moves(chromium, two_link, tmp_path):
    result = A.track(two_link, A.default_reference(two_link), 2.0)
    html = viz.animate(result, two_link, html=tmp_path / "two_link.html")
    early = screenshot(chromium, f"{html.resolve().as_uri()}#t=0.2", tmp_path, "two_link_t0.2")
    late = screenshot(chromium, f"{html.resolve().as_uri()}#t=1.5", tmp_path, "two_link_t1.5")
    for img in (early, late):
        assert link_pixels(img).sum() > MIN_LINK_PIXELS
        assert tip_pixels(img).sum() > MIN_TIP_PIXELS
    changed = np.abs(early - late).max(axis=-1) > 0.1
    assert changed.mean() > MIN_CHANGED_FRACTION
    # The links themselves moved: their pixel centroids differ.
    centroids = [np.argwhere(link_pixels(img)).mean(axis=0) for img in (early, late)]
    assert np.linalg.norm(centroids[0] - centroids[1]) > 2.0


def test_ur5_meshes_render(chromium, ur5, tmp_path):
    t = np.linspace(0.0, 0.5, 11)
    q = np.tile([0.0, -1.2, 1.2, -1.5, -1.5, 0.0], (t.size, 1)) + 0.3 * t[:, None]
    zeros = np.zeros_like(q)
    result = A.TrackingResult(t, q, zeros, q - 0.05, zeros, zeros, np.zeros(t.size))
    html = viz.animate(result, ur5, html=tmp_path / "ur5.html", fps=20)
    img = screenshot(chromium, f"{html.resolve().as_uri()}#t=0.25", tmp_path, "ur5")
    assert coloured_pixels(img).sum() > MIN_ROBOT_PIXELS
