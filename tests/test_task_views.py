"""Task-space views: the figure of the frame's paths, and the browser view's path and trail."""

import base64
import re
import warnings

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.views.task_path import _magnification, plot_task_path


@pytest.fixture(scope="module")
def circle_run(two_link):
    # The planar arm's tool on a 5 cm circle in its x-z plane (position only: 2 joints).
    q0 = np.array([0.3, 1.2])
    centre = A.frame_position(two_link, q0) - [0.05, 0.0, 0.0]
    path = A.TaskPath.circle(centre, 0.05, 0.1, normal=(0.0, 1.0, 0.0), start_angle=0.0)
    ref = A.task_reference(two_link, path, q_start=q0, orientation=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", A.TorqueLimitWarning)
        result = A.track(two_link, ref, 1.0)
    return ref, result


def test_the_figure_is_written_with_the_runs_conditions_in_its_title(
    two_link, circle_run, tmp_path
):
    from PIL import Image

    ref, result = circle_run
    out = plot_task_path(result, ref, tmp_path / "task.png", two_link)
    with Image.open(out) as image:
        title, size = image.info.get("Title", ""), image.size
    assert "Task-space path of 'tool'" in title and "two_link" in title and "torque" in title
    assert size[0] >= 1000 and size[1] >= 600


@pytest.mark.parametrize(
    "deviation, extent, factor",
    [(1e-3, 0.2, 10.0), (2e-4, 0.2, 50.0), (0.05, 0.2, 1.0), (0.0, 0.2, 1.0), (1e-3, 0.0, 1.0)],
)
def test_a_small_deviation_is_magnified_by_a_round_factor_to_be_seen(deviation, extent, factor):
    assert _magnification(deviation, extent) == factor


def test_the_browser_view_draws_the_desired_path_and_a_growing_trail(
    two_link, circle_run, tmp_path
):
    umsgpack = pytest.importorskip("umsgpack")
    pytest.importorskip("meshcat")
    ref, result = circle_run
    html = result.animate(two_link, html=tmp_path / "task.html", task=ref)
    text = html.read_text(encoding="utf-8")
    block = text.split("var commands = [", 1)[1].split("];", 1)[0]
    commands = [umsgpack.unpackb(base64.b64decode(b)) for b in re.findall(r'"([\w+/=]+)"', block)]
    paths = {c["path"] for c in commands}
    assert "/meshcat/paths/task_desired" in paths
    assert "/meshcat/paths/actual" not in paths  # the trail replaces the end-effector lines
    (anim,) = [c for c in commands if c["type"] == "set_animation"]
    shown = {}
    for clip in anim["animations"]:
        if "/paths/task_reached/" in clip["path"]:
            (track,) = clip["clip"]["tracks"]
            assert track["name"] == ".visible" and track["keys"][0] == {"time": 0, "value": False}
            shown[int(clip["path"].rsplit("/", 1)[1])] = track["keys"][1]["time"]
    pieces = sorted(shown)
    assert pieces == list(range(len(pieces))) and len(pieces) > 10
    times = [shown[j] for j in pieces]
    assert times == sorted(times) and times[0] > 0  # each piece appears once it is reached
    assert "green line the desired path, orange trail the reached one" in text


def test_the_example_writes_into_its_own_folder_and_the_docs_only_when_asked(monkeypatch):
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    monkeypatch.syspath_prepend(str(root / "examples"))
    import task_space

    args = task_space.parse_args([])
    assert args.out == Path("afbdsc-out") / "examples" / "task_space" and not args.refresh_docs
    assert task_space.parse_args(["--refresh-docs", "--no-pages"]).no_pages


def _trail_pixels(img):
    """The trail's flat orange (0xE8590C = 0.91, 0.35, 0.05), unlit, within antialiasing."""
    target = np.array([0xE8, 0x59, 0x0C]) / 255.0
    return np.all(np.abs(img - target) < 0.08, axis=-1)


def test_the_trail_grows_in_a_real_browser(two_link, tmp_path):
    from test_browser import screenshot  # the browser test's headless Chromium call

    browser = _chromium_path()
    # A 30 cm circle, big enough in the view: its centre 0.3 m from the tool toward the base.
    q0 = np.array([0.3, 1.2])
    p0 = A.frame_position(two_link, q0)
    path = A.TaskPath.circle(p0 * (1 - 0.3 / np.linalg.norm(p0)), 0.3, 0.6, normal=(0, 1, 0),
                             start_angle=-0.7, acceleration=3.0)  # fmt: skip
    ref = A.task_reference(two_link, path, q_start=q0, orientation=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", A.TorqueLimitWarning)
        result = A.track(two_link, ref, 2.0)
    html = result.animate(two_link, html=tmp_path / "trail.html", task=ref)
    early = screenshot(browser, f"{html.resolve().as_uri()}#t=0.3", tmp_path, "trail_early")
    late = screenshot(browser, f"{html.resolve().as_uri()}#t=1.9", tmp_path, "trail_late")
    grown, started = _trail_pixels(late).sum(), _trail_pixels(early).sum()
    assert grown > 3 * max(started, 10), (started, grown)


def _chromium_path():
    import os
    import shutil

    path = shutil.which("chromium") or (
        "/usr/bin/chromium" if os.path.exists("/usr/bin/chromium") else None
    )
    if path is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed: the browser test needs it in CI")
        pytest.skip("chromium is not installed (apt-get install -y chromium)")
    return path
