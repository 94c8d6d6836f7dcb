"""The browser view: offline HTML content, the live server's lifecycle, the missing extra."""

import base64
import os
import re
import signal
import subprocess
import sys
import textwrap
import threading
import time
import types
from pathlib import Path

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.views import meshcat as viz

pytest.importorskip("meshcat")
umsgpack = pytest.importorskip("umsgpack")

#: Seconds a step may take on a loaded machine: a deadline to wait within, never a duration.
GONE_TIMEOUT = 300.0


def synthetic_result(robot: A.Robot, duration: float = 1.0, dt: float = 0.01) -> A.TrackingResult:
    """A run without simulation: q_d a sine per joint, q lagging behind it."""
    t = np.arange(0.0, duration + dt / 2, dt)
    n = robot.n
    phase = np.arange(n) * 0.5
    q_d = 0.4 * np.sin(2 * np.pi * 0.5 * t[:, None] + phase)
    q = 0.4 * np.sin(2 * np.pi * 0.5 * (t[:, None] - 0.1) + phase)
    zeros = np.zeros_like(q)
    return A.TrackingResult(
        t=t, q=q, dq=zeros, q_d=q_d, dq_d=zeros, tau=zeros, theta_norm=np.zeros(t.size),
        info={"robot": robot.name, "controller": "synthetic"},
    )  # fmt: skip


def page_commands(html: Path) -> list[dict]:
    text = html.read_text(encoding="utf-8")
    block = text.split("var commands = [", 1)[1].split("];", 1)[0]
    return [
        umsgpack.unpackb(base64.b64decode(b)) for b in re.findall(r'"([A-Za-z0-9+/=]+)"', block)
    ]


def animation_of(commands: list[dict]) -> dict:
    (anim,) = [c for c in commands if c["type"] == "set_animation"]
    return anim


def process_gone(pid: int, timeout: float = GONE_TIMEOUT) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            with open(f"/proc/{pid}/stat") as f:
                if f.read().split(")")[-1].split()[0] == "Z":
                    return True  # exited, waiting to be reaped by its (dead) parent's reaper
        except FileNotFoundError:
            return True
        time.sleep(0.05)
    return False


def listening_addresses(pid: int) -> list[str]:
    """IPv4/IPv6 addresses the process listens on (Linux /proc)."""
    inodes = set()
    for fd in os.listdir(f"/proc/{pid}/fd"):
        with_link = (
            os.readlink(f"/proc/{pid}/fd/{fd}") if os.path.exists(f"/proc/{pid}/fd/{fd}") else ""
        )
        m = re.match(r"socket:\[(\d+)\]", with_link)
        if m:
            inodes.add(m.group(1))
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with open(table) as f:
            for line in f.readlines()[1:]:
                fields = line.split()
                local, state, inode = fields[1], fields[3], fields[9]
                if state == "0A" and inode in inodes:  # 0A = LISTEN
                    found.append(local)
    return found


# --- offline HTML -----------------------------------------------------------------------------
def test_two_link_html_is_one_self_contained_file(two_link, tmp_path):
    result = synthetic_result(two_link, duration=2.0)
    path = viz.animate(result, two_link, html=tmp_path / "sub" / "two_link.html")
    assert path == tmp_path / "sub" / "two_link.html" and path.is_file()
    text = path.read_text(encoding="utf-8")
    assert path.stat().st_size < 3_000_000
    assert "MeshCat.Viewer" in text and len(text) > 500_000  # the viewer's JavaScript is inlined
    assert not re.search(r"<(script|link|img|iframe)[^>]+(src|href)\s*=", text, re.I)
    commands = page_commands(path)
    paths = {c["path"] for c in commands}
    assert any(p.startswith("/meshcat/robot/visuals/") for p in paths)
    assert any(p.startswith("/meshcat/reference/visuals/") for p in paths)
    assert {"/meshcat/paths/actual", "/meshcat/paths/reference"} <= paths


def test_animation_plays_at_real_speed_by_default(two_link, tmp_path):
    result = synthetic_result(two_link, duration=2.0)
    for speed in (1.0, 2.0):
        path = viz.animate(result, two_link, html=tmp_path / f"s{speed}.html", speed=speed, fps=25)
        anim = animation_of(page_commands(path))
        clip = anim["animations"][0]["clip"]
        last_key = max(k["time"] for track in clip["tracks"] for k in track["keys"])
        np.testing.assert_allclose(last_key / clip["fps"], 2.0 / speed, rtol=0, atol=1e-9)
        assert clip["fps"] == 25


def test_ghost_follows_the_reference_and_robot_the_measurement(two_link, tmp_path):
    result = synthetic_result(two_link, duration=1.0)
    anim = animation_of(page_commands(viz.animate(result, two_link, html=tmp_path / "a.html")))
    tips = {a["path"]: a["clip"] for a in anim["animations"] if a["path"].endswith("link2_1")}
    frame = 15  # 0.5 s at 30 frames/s
    for root, q in (("robot", result.q), ("reference", result.q_d)):
        (track,) = [
            t
            for t in tips[f"/meshcat/{root}/visuals/link2_1"]["tracks"]
            if t["name"] == ".position"
        ]
        k = int(np.argmin(np.abs(result.t - 0.5)))
        q1, q2 = q[k]
        # Joint axes are -y: q lifts towards +z (the URDF's comment).
        expected = [np.cos(q1) + 0.5 * np.cos(q1 + q2), 0.0, np.sin(q1) + 0.5 * np.sin(q1 + q2)]
        np.testing.assert_allclose(track["keys"][frame]["value"], expected, atol=1e-5)


def test_result_animate_loads_the_robot_from_info(two_link, tmp_path):
    result = synthetic_result(two_link, duration=0.5)
    path = result.animate(html=tmp_path / "m.html", ghost=False, paths=False)
    paths = {c["path"] for c in page_commands(path)}
    assert not any("reference" in p or "paths" in p for p in paths)


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_mesh_robots_write_html_with_their_meshes(name, request, tmp_path):
    robot = request.getfixturevalue(name)
    result = synthetic_result(robot, duration=0.3, dt=0.05)
    path = viz.animate(result, robot, html=tmp_path / f"{name}.html", fps=10)
    commands = page_commands(path)
    meshes = [
        c
        for c in commands
        if c["type"] == "set_object" and c["object"]["object"].get("format") == "dae"
    ]
    assert len(meshes) == len(robot.load_visual_model().geometryObjects)
    ghosts = [
        c
        for c in commands
        if c["type"] == "set_object" and c["path"].startswith("/meshcat/reference/")
    ]
    assert ghosts and all(c["object"]["materials"][0]["opacity"] < 1 for c in ghosts)


def test_track_command_writes_html(tmp_path):
    from afbdsc_nlink.cli import main

    out = tmp_path / "out"
    html = tmp_path / "anim.html"
    rc = main(["track", "--robot", "two_link", "--duration", "1.1", "--controller", "afbdsc",
               "--out", str(out), "--html", str(html)])  # fmt: skip
    assert rc == 0 and html.is_file() and animation_of(page_commands(html))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({}, "exactly one of html=FILE or live=True"),
        ({"html": "x.html", "live": True}, "exactly one"),
        ({"html": "x.html", "speed": 0.0}, "speed must be a finite number > 0, got 0.0"),
        ({"html": "x.html", "fps": 500}, r"fps must be .* \[1, 120\], got 500"),
        ({"html": "x.html", "repetitions": 0}, "repetitions must be an integer >= 1, got 0"),
    ],
)
def test_bad_arguments_are_refused(two_link, kwargs, match):
    with pytest.raises(A.InvalidInputError, match=match):
        viz.animate(synthetic_result(two_link, 0.2), two_link, **kwargs)


def test_result_of_another_robot_is_refused(two_link, ur5, tmp_path):
    with pytest.raises(
        A.InvalidInputError, match=r"result.q must have shape \(\d+, 6\).*got \(\d+, 2\)"
    ):
        viz.animate(synthetic_result(two_link, 0.2), ur5, html=tmp_path / "x.html")


def test_missing_meshcat_names_the_viz_extra(two_link, monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "meshcat", None)  # makes `import meshcat` fail
    with pytest.raises(A.MissingExtraError, match=re.escape('pip install "afbdsc-nlink[viz]"')):
        viz.animate(synthetic_result(two_link, 0.2), two_link, html=tmp_path / "x.html")
    with pytest.raises(ImportError, match="viz extra"):
        viz.ViewerServer()


def test_importing_the_package_does_not_import_meshcat():
    code = (
        "import sys, afbdsc_nlink; print(afbdsc_nlink.animate.__name__, 'meshcat' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["animate", "False"]


# --- live server ------------------------------------------------------------------------------
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_server_listens_on_loopback_only_and_is_gone_after_close():
    with viz.ViewerServer() as first, viz.ViewerServer() as second:
        assert first.url != second.url  # the port moves on when taken
        for srv in (first, second):
            assert srv.url.startswith("http://127.0.0.1:")
            addresses = listening_addresses(srv.pid)
            assert len(addresses) == 2  # ZeroMQ and HTTP
            assert all(a.startswith("0100007F:") for a in addresses), addresses  # 127.0.0.1
        pids = [first.pid, second.pid]
    assert all(process_gone(pid) for pid in pids)
    assert not first.alive and not second.alive


def test_the_live_page_shows_the_animation_time():
    import urllib.request

    with viz.ViewerServer() as srv:
        with urllib.request.urlopen(srv.url, timeout=GONE_TIMEOUT) as response:
            page = response.read().decode("utf-8")
        script = srv.url.rstrip("/") + "/main.min.js"
        with urllib.request.urlopen(script, timeout=GONE_TIMEOUT) as js:
            assert len(js.read()) > 100_000  # the rest is served as it was
    assert 'id="afbdsc-clock"' in page and "v.animator.time" in page
    assert page.index("afbdsc-clock") > page.index("new MeshCat.Viewer")  # after the viewer


def websocket_client(
    url: str, received: list[int], got_scene: threading.Event | None = None
) -> None:
    """Connect like a browser and count the scene messages until the server closes.

    ``got_scene`` is set once more than 10 messages (the scene and its animation) came.
    """
    import asyncio

    import tornado.websocket

    async def run() -> None:
        ws = await tornado.websocket.websocket_connect(
            url.replace("http://", "ws://").replace("/static/", "/")
        )
        count = 0
        while await ws.read_message() is not None:
            count += 1
            if count > 10 and got_scene is not None:
                got_scene.set()
        ws.close()
        received.append(count)

    asyncio.run(run())


def test_live_view_prints_url_serves_until_played_then_stops(two_link, monkeypatch, capsys):
    monkeypatch.setattr(viz, "_LIVE_MARGIN", 0.2)
    started: list[viz.ViewerServer] = []

    class Recording(viz.ViewerServer):
        def __init__(self) -> None:
            super().__init__()
            started.append(self)

    monkeypatch.setattr(viz, "ViewerServer", Recording)
    scene_sent, got_scene = threading.Event(), threading.Event()
    real_build_scene = viz.build_scene

    def build_scene(*args, **kwargs):
        real_build_scene(*args, **kwargs)
        scene_sent.set()

    monkeypatch.setattr(viz, "build_scene", build_scene)
    asked: list[float] = []

    def play(seconds: float) -> None:  # the animation "plays" until the browser has it
        asked.append(seconds)
        got_scene.wait(GONE_TIMEOUT)

    monkeypatch.setattr(viz, "time", types.SimpleNamespace(sleep=play))
    received: list[int] = []

    def browser() -> None:
        if scene_sent.wait(GONE_TIMEOUT):
            websocket_client(started[0].url, received, got_scene)

    thread = threading.Thread(target=browser, daemon=True)
    thread.start()
    url = viz.animate(synthetic_result(two_link, 0.5), two_link, live=True)
    thread.join(GONE_TIMEOUT)  # the client ends when the server closes its socket
    assert url == started[0].url and url in capsys.readouterr().err
    assert received and received[0] > 10  # the scene and the animation reached the "browser"
    assert asked == [pytest.approx(0.5 + 0.2)]  # served the animation's length after connecting
    assert process_gone(started[0].pid)


LIVE_SCRIPT = textwrap.dedent(
    """
    import signal, sys, numpy as np
    # Ctrl-C as a terminal gives it: a job started in the background inherits SIGINT ignored
    signal.signal(signal.SIGINT, signal.default_int_handler)
    import afbdsc_nlink as A
    from afbdsc_nlink.views import meshcat as viz
    robot = A.load_robot("two_link")
    t = np.linspace(0, 1, 11); q = np.zeros((11, 2))
    res = A.TrackingResult(t, q, q, q, q, q, np.zeros(11), info={"robot": "two_link"})
    if sys.argv[1] == "block":
        viz.animate(res, robot, live=True)
    else:
        server = viz.ViewerServer()
        print(server.pid, flush=True)
        import threading; threading.Event().wait()
    """
)


def start_script(mode: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-c", LIVE_SCRIPT, mode],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


def children(pid: int) -> list[int]:
    with open(f"/proc/{pid}/task/{pid}/children") as f:
        return [int(p) for p in f.read().split()]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_ctrl_c_and_sigterm_stop_the_server(sig):
    proc = start_script("block")
    try:
        line = ""
        while "http://127.0.0.1:" not in line:
            line = proc.stderr.readline()
            assert line or proc.poll() is None, proc.stderr.read()
        (server_pid,) = children(proc.pid)
        proc.send_signal(sig)
        proc.wait(timeout=GONE_TIMEOUT)
        assert process_gone(server_pid)
    finally:
        proc.kill()
        proc.communicate()  # reaps it and closes the pipes


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_server_exits_when_its_parent_is_killed():
    proc = start_script("hold")
    try:
        server_pid = int(proc.stdout.readline())
        assert not process_gone(server_pid, timeout=0.3)
        proc.kill()  # SIGKILL: no atexit, no handler runs
        proc.wait(timeout=GONE_TIMEOUT)
        assert process_gone(server_pid)
    finally:
        proc.kill()
        proc.communicate()  # reaps it and closes the pipes


@pytest.mark.parametrize("name", ["two_link", "ur5"])
def test_page_has_a_clock_and_a_wireframe_ghost(name, request, tmp_path):
    pytest.importorskip("meshcat")
    robot = request.getfixturevalue(name)
    t = np.linspace(0.5, 1.5, 11)
    q = np.tile(0.1 * np.arange(robot.n), (t.size, 1)) + 0.3 * t[:, None]
    zeros = np.zeros_like(q)
    result = A.TrackingResult(t, q, zeros, q + 0.01, zeros, zeros, np.zeros(t.size))
    html = result.animate(robot=robot, html=tmp_path / "page.html", speed=2.0, fps=10)
    text = html.read_text(encoding="utf-8")
    assert '<div id="clock"' in text and "viewer.animator.time" in text
    assert "var start = 0.5, speed = 2.0, end = 1.5;" in text
    objects = [c for c in page_commands(html) if c["type"] == "set_object"]
    ghost = [c for c in objects if c["path"].startswith("/meshcat/reference/")]
    robot_parts = [c for c in objects if c["path"].startswith("/meshcat/robot/")]
    assert ghost and robot_parts
    assert all(c["object"]["materials"][0]["wireframe"] for c in ghost)
    for c in robot_parts:  # the robot itself stays solid
        assert not any(m.get("wireframe") for m in c["object"].get("materials", []))


def test_animate_without_robot_on_a_run_of_another_n_asks_for_robot(tmp_path):
    pytest.importorskip("meshcat")
    t = np.linspace(0.0, 0.1, 11)
    q = np.zeros((t.size, 5))
    result = types.SimpleNamespace(t=t, q=q, q_d=q, info={"robot": "ur5"})
    with pytest.raises(
        A.InvalidInputError, match=r"result.q has 5 joints but load_robot\('ur5'\).*has 6.*robot="
    ):
        A.animate(result, html=tmp_path / "x.html")
    result.info = {"robot": "talos"}  # floating-base by name: refused, pass robot=
    with pytest.raises(A.InvalidInputError, match=r"could not load robot 'talos'.*pass robot="):
        A.animate(result, html=tmp_path / "x.html")
