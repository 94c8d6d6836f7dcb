"""Browser view: a tracked trajectory animated in meshcat, live or as one offline HTML file.

:func:`animate` shows the robot following the measured ``q(t)`` of a :class:`TrackingResult`
at real speed, a translucent *ghost* of the robot at the reference ``q_d(t)`` beside it and
the end-effector paths of both (orange: actual, green: reference), with the camera framing
the whole motion. It either

- writes **one self-contained HTML file** (``html=path``): the meshcat viewer's JavaScript,
  the meshes and the animation are inlined, nothing is fetched from the network, and no
  server process is started (the scene is recorded in memory); or
- serves the scene **live** (``live=True``) from a meshcat server bound to 127.0.0.1, whose
  URL (the port moves on when 7000 is taken) is printed. :class:`ViewerServer` owns that
  process and stops it on :meth:`~ViewerServer.close`, at interpreter exit, on Ctrl-C and on
  SIGTERM; the server also exits by itself within half a second if its parent dies.

The offline page plays the animation once on load. A URL fragment ``#t=2.5`` instead shows
the animation paused at 2.5 s of animation time (at ``speed=1`` that is simulated time):
``file:///.../run.html#t=2.5``.

meshcat is an optional dependency (``pip install "afbdsc-nlink[viz]"``); it is imported
only when a function here is called, so ``import afbdsc_nlink`` never needs it.

Notes on meshcat 0.3.2 (SPEC section 4): its stock server listens on every interface for
HTTP (only ZeroMQ is bound to 127.0.0.1), hence our own launcher; ``Visualizer.wait()``
blocks every later command, hence :meth:`ViewerServer.wait_for_browser` on a socket of its
own; ``setCamera*`` of Pinocchio's visualiser fail, hence the camera is placed through
``/Cameras/default``.
"""

from __future__ import annotations

import atexit
import base64
import contextlib
import math
import os
import selectors
import signal
import subprocess
import sys
import tempfile
import threading
import time
import warnings
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np

from .errors import AfbdscError, InvalidInputError, MissingExtraError

if TYPE_CHECKING:
    from .result import TrackingResult
    from .robot import Robot

__all__ = ["ViewerServerError", "ViewerServer", "animate"]

#: The one warning we silence: pyzmq's, raised when meshcat imports ``zmq.eventloop.ioloop``.
_ZMQ_WARNING = "zmq.eventloop.ioloop is deprecated"

#: RGBA of the ghost robot at q_d, and RGB of the end-effector paths.
GHOST_COLOR = (0.15, 0.75, 0.35, 0.3)
ACTUAL_PATH_COLOR = 0xE8590C
REFERENCE_PATH_COLOR = 0x2B9348

#: Background gradient (top, bottom), RGB in [0, 1]: light, so the arm stands out.
_BACKGROUND = ((0.96, 0.96, 0.97), (0.78, 0.80, 0.84))

#: Vertical field of view of meshcat's default camera [deg].
_CAMERA_FOV_DEG = 75.0

#: Seconds to wait for the server to print its URLs.
_SERVER_START_TIMEOUT = 30.0

#: Seconds a live view keeps serving after the animation has played in the browser.
_LIVE_MARGIN = 3.0


class ViewerServerError(AfbdscError, RuntimeError):
    """The meshcat server could not be started or stopped responding."""


# --- lazy imports -----------------------------------------------------------------------------
def _import_meshcat() -> tuple[ModuleType, Any]:
    """Return ``(meshcat, pinocchio.visualize.MeshcatVisualizer)`` or raise MissingExtraError."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=_ZMQ_WARNING, category=DeprecationWarning)
        try:
            import meshcat
            import meshcat.animation
            import meshcat.geometry
        except ImportError as exc:
            raise MissingExtraError(
                "The browser view needs meshcat, which is not installed (import failed: "
                f'{exc}); install the viz extra: pip install "afbdsc-nlink[viz]"'
            ) from exc
        from pinocchio.visualize import MeshcatVisualizer
    return meshcat, MeshcatVisualizer


# --- live server ------------------------------------------------------------------------------
#: Run as ``python -c`` with the parent's pid: meshcat's server with HTTP bound to 127.0.0.1
#: and a watchdog that ends it when its parent is gone (even after SIGKILL of the parent).
_SERVER_CODE = """
import os, sys, threading, time, warnings
warnings.filterwarnings("ignore", message="zmq.eventloop.ioloop is deprecated")
parent = int(sys.argv[1])
def _watchdog():
    while os.getppid() == parent:
        time.sleep(0.5)
    os._exit(0)
threading.Thread(target=_watchdog, daemon=True).start()
import tornado.web
_listen = tornado.web.Application.listen
def _listen_on_loopback(self, port, address="", **kwargs):
    return _listen(self, port, address="127.0.0.1", **kwargs)
tornado.web.Application.listen = _listen_on_loopback
from meshcat.servers import zmqserver
sys.argv = ["meshcat-server"]
zmqserver.main()
"""

#: Servers started by this process and not yet closed (for the SIGTERM handler).
_OPEN_SERVERS: set[ViewerServer] = set()
_PREVIOUS_HANDLERS: dict[int, Any] = {}


def _on_termination(signum: int, frame: Any) -> None:
    """Stop every server we started, then die of the same signal as we would have."""
    for server in list(_OPEN_SERVERS):
        server.close()
    signal.signal(signum, _PREVIOUS_HANDLERS.pop(signum, signal.SIG_DFL))
    os.kill(os.getpid(), signum)


def _install_termination_handlers() -> None:
    if threading.current_thread() is not threading.main_thread():
        return
    for name in ("SIGTERM", "SIGHUP"):
        signum = getattr(signal, name, None)
        if signum is None or signum in _PREVIOUS_HANDLERS:
            continue
        if signal.getsignal(signum) is signal.SIG_DFL:
            _PREVIOUS_HANDLERS[signum] = signal.signal(signum, _on_termination)


class ViewerServer:
    """A meshcat server on 127.0.0.1 owned by this process, as a context manager.

    The server is a subprocess (meshcat's ZeroMQ-to-WebSocket bridge). It starts on
    construction, listens on the first free ports from 6000 (ZeroMQ) and 7000 (HTTP), and
    is stopped by :meth:`close`, on leaving a ``with`` block, at interpreter exit, on
    SIGTERM/SIGHUP (if no other handler was installed) and, if this process dies without
    cleaning up, by its own watchdog within 0.5 s.

    Attributes
    ----------
    url : str
        Web address of the viewer (``http://127.0.0.1:<port>/static/``).
    zmq_url : str
        ZeroMQ address the scene commands go to.
    visualizer : meshcat.Visualizer
        A client connected to this server.
    pid : int
        Process id of the server.

    Raises
    ------
    MissingExtraError
        meshcat is not installed.
    ViewerServerError
        The server exited or printed no URL within 30 s.

    Examples
    --------
    >>> with ViewerServer() as server:                         # doctest: +SKIP
    ...     animate(result, robot, live=True, server=server, block=False)
    ...     input(f"open {server.url}, then press Enter")
    """

    def __init__(self) -> None:
        meshcat, _ = _import_meshcat()
        self._closed = False
        self._stderr = tempfile.TemporaryFile()
        env = dict(os.environ)
        meshcat_root = str(Path(str(meshcat.__file__)).resolve().parent.parent)
        env["PYTHONPATH"] = os.pathsep.join(
            p for p in (meshcat_root, env.get("PYTHONPATH", "")) if p
        )
        self._proc = subprocess.Popen(
            [sys.executable, "-u", "-c", _SERVER_CODE, str(os.getpid())],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=self._stderr,
            env=env,
            start_new_session=True,
        )
        _OPEN_SERVERS.add(self)
        atexit.register(self.close)
        _install_termination_handlers()
        try:
            self.zmq_url, self.url = self._read_urls()
            # meshcat's ViewerWindow(zmq_url) asks the server for the URL we already have,
            # prints it to stdout and leaks its first socket: set the window up directly.
            window = meshcat.visualizer.ViewerWindow.__new__(meshcat.visualizer.ViewerWindow)
            window.server_proc = None
            window.zmq_url = self.zmq_url
            window.web_url = self.url
            window.connect_zmq()
            self.visualizer = meshcat.Visualizer(window=window)
        except BaseException:
            self.close()
            raise

    @property
    def pid(self) -> int:
        """Process id of the server."""
        return int(self._proc.pid)

    @property
    def alive(self) -> bool:
        """Whether the server process is still running."""
        return self._proc.poll() is None

    def _read_urls(self) -> tuple[str, str]:
        stdout = self._proc.stdout
        if stdout is None:  # pragma: no cover - stdout is a pipe by construction
            raise ViewerServerError("The meshcat server has no stdout to read its URL from")
        urls: dict[str, str] = {}
        buffer = b""
        deadline = time.monotonic() + _SERVER_START_TIMEOUT
        with selectors.DefaultSelector() as sel:
            sel.register(stdout, selectors.EVENT_READ)
            while len(urls) < 2:
                left = deadline - time.monotonic()
                if left <= 0 or not sel.select(timeout=left):
                    raise ViewerServerError(
                        f"The meshcat server printed no URL within {_SERVER_START_TIMEOUT:.0f} s"
                    )
                chunk = os.read(stdout.fileno(), 4096)  # unbuffered: select sees all data
                if not chunk:
                    self._proc.wait(timeout=5)
                    self._stderr.seek(0)
                    err = self._stderr.read().decode("utf-8", "replace").strip()
                    raise ViewerServerError(
                        f"The meshcat server exited with status {self._proc.returncode} "
                        f"before printing its URL: {err[-2000:]}"
                    )
                buffer += chunk
                *lines, buffer = buffer.split(b"\n")
                for raw in lines:
                    key, sep, value = raw.decode("utf-8", "replace").strip().partition("=")
                    if sep and key in ("zmq_url", "web_url"):
                        urls[key] = value
        return urls["zmq_url"], urls["web_url"]

    def wait_for_browser(self, timeout: float | None = None) -> bool:
        """Block until a browser has opened :attr:`url` (``True``) or ``timeout`` [s] passed.

        Uses a ZeroMQ socket of its own, polled in 0.2 s steps so that Ctrl-C interrupts
        it. While it waits, the server answers no other command: call it after the scene
        has been sent.
        """
        import zmq

        if self._closed or not self.alive:
            raise ViewerServerError(f"The meshcat server (pid {self.pid}) is not running")
        ctx: Any = zmq.Context.instance()
        sock = ctx.socket(zmq.REQ)
        sock.setsockopt(zmq.LINGER, 0)
        try:
            sock.connect(self.zmq_url)
            sock.send(b"wait")
            deadline = None if timeout is None else time.monotonic() + timeout
            while True:
                if sock.poll(200):
                    sock.recv()
                    return True
                if not self.alive:
                    raise ViewerServerError(f"The meshcat server (pid {self.pid}) exited")
                if deadline is not None and time.monotonic() >= deadline:
                    return False
        finally:
            sock.close()

    def close(self) -> None:
        """Stop the server and wait for it to exit (idempotent)."""
        if self._closed:
            return
        self._closed = True
        _OPEN_SERVERS.discard(self)
        atexit.unregister(self.close)
        with contextlib.suppress(Exception):
            self.visualizer.window.zmq_socket.close(linger=0)
        if self._proc.poll() is None:
            self._proc.kill()
        with contextlib.suppress(Exception):
            self._proc.wait(timeout=10)
        for stream in (self._proc.stdout, self._stderr):
            with contextlib.suppress(Exception):
                stream.close()  # type: ignore[union-attr]

    def __enter__(self) -> ViewerServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "running" if self.alive and not self._closed else "stopped"
        return f"ViewerServer(url={self.url!r}, pid={self.pid}, {state})"


# --- offline scene ----------------------------------------------------------------------------
class _SceneRecorder:
    """Stands in for meshcat's ``ViewerWindow``: keeps the commands instead of sending them.

    Later ``set_transform``/``set_property`` commands on the same path (and property)
    replace earlier ones in place; everything else is kept in the order it was sent, which
    is the order the page replays it in.
    """

    def __init__(self) -> None:
        self._commands: list[bytes] = []
        self._slots: dict[tuple[str, str, str], int] = {}

    def send(self, command: Any) -> None:
        import umsgpack

        data = command.lower()
        packed = umsgpack.packb(data, force_float_precision="single")
        kind = str(data.get("type", ""))
        if kind in ("set_transform", "set_property"):
            key = (kind, str(data.get("path", "")), str(data.get("property", "")))
            if key in self._slots:
                self._commands[self._slots[key]] = packed
                return
            self._slots[key] = len(self._commands)
        self._commands.append(packed)

    def html(self, title: str, legend: str) -> str:
        """The page: meshcat's viewer, the recorded commands and the ``#t=`` seek."""
        import meshcat

        js_path = Path(str(meshcat.__file__)).resolve().parent / "viewer" / "dist" / "main.min.js"
        viewer_js = js_path.read_text(encoding="utf-8")
        commands = ",\n".join(f'"{base64.b64encode(c).decode("ascii")}"' for c in self._commands)
        return _PAGE.format(
            title=_html_escape(title),
            legend=_html_escape(legend),
            viewer_js=viewer_js,
            commands=commands,
        )


def _html_escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


_PAGE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
  body {{ margin: 0; }}
  #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
  #legend {{ position: absolute; left: 8px; bottom: 8px; padding: 4px 8px;
            font: 12px sans-serif; color: #222; background: rgba(255, 255, 255, 0.75); }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<div id="legend">{legend}</div>
<script>
{viewer_js}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  var commands = [
{commands}
  ];
  commands.forEach(function (b64, i) {{
    var raw = atob(b64);
    var bytes = new Uint8Array(raw.length);
    for (var k = 0; k < raw.length; k++) {{ bytes[k] = raw.charCodeAt(k); }}
    try {{ viewer.handle_command_bytearray(bytes); }}
    catch (err) {{ console.error("afbdsc-nlink: scene command " + i + " failed", err); }}
  }});
  // "#t=2.5": show the animation paused at 2.5 s instead of playing it.
  var match = /(?:^#|&)t=([-+0-9.eE]+)/.exec(window.location.hash);
  if (match && isFinite(parseFloat(match[1]))) {{
    var t = parseFloat(match[1]);
    viewer.animator.pause();
    viewer.animator.seek(t);
    viewer.animator.display_progress(t);
  }}
}})();
</script>
</body>
</html>
"""


# --- the scene --------------------------------------------------------------------------------
def _check_result(result: Any, robot: Robot) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.asarray(getattr(result, "t", None), dtype=float)
    q = np.asarray(getattr(result, "q", None), dtype=float)
    q_d = np.asarray(getattr(result, "q_d", None), dtype=float)
    if t.ndim != 1 or t.size < 1:
        raise InvalidInputError(f"result.t must have shape (K,) with K >= 1, got {t.shape}")
    for name, arr in (("q", q), ("q_d", q_d)):
        if arr.shape != (t.size, robot.n):
            raise InvalidInputError(
                f"result.{name} must have shape ({t.size}, {robot.n}) for robot "
                f"{robot.name!r} with {robot.n} joints, got {arr.shape}"
            )
        if not np.all(np.isfinite(arr)):
            raise InvalidInputError(f"result.{name} has non-finite values; cannot animate it")
    if t.size > 1 and not np.all(np.diff(t) > 0):
        raise InvalidInputError("result.t must be strictly increasing to be animated")
    return t, q, q_d


def _frames(
    t: np.ndarray, q: np.ndarray, q_d: np.ndarray, speed: float, fps: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Resample to the animation frame rate: frame ``k`` is shown at ``k / fps`` seconds.

    Returns the simulated times ``(F,)`` [s] and ``q``, ``q_d`` ``(F, n)`` [rad], linearly
    interpolated; the last sample is always the last frame.
    """
    span = float(t[-1] - t[0])
    count = max(1, math.floor(span / speed * fps + 1e-9)) + 1 if span > 0 else 1
    times = np.minimum(t[0] + np.arange(count) * speed / fps, t[-1])
    if times[-1] < t[-1]:
        times = np.append(times, t[-1])
    if t.size == 1:
        return times[:1], q[:1].copy(), q_d[:1].copy()
    qi = np.column_stack([np.interp(times, t, q[:, j]) for j in range(q.shape[1])])
    qdi = np.column_stack([np.interp(times, t, q_d[:, j]) for j in range(q.shape[1])])
    return times, qi, qdi


def _kinematics(robot: Robot, qs: np.ndarray, frame_id: int) -> tuple[np.ndarray, np.ndarray]:
    """End-effector positions ``(F, 3)`` and all joint and end-effector positions [m]."""
    import pinocchio as pin

    data = robot.model.createData()
    ee = np.empty((len(qs), 3))
    points: list[np.ndarray] = []
    for k, qk in enumerate(qs):
        pin.forwardKinematics(robot.model, data, qk)
        pin.updateFramePlacement(robot.model, data, frame_id)
        ee[k] = data.oMf[frame_id].translation
        points.extend(np.array(m.translation) for m in data.oMi)
    return ee, np.vstack([ee, np.array(points)])


def _camera(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Target ``(3,)`` and camera offset from it ``(3,)`` [m] that frame ``points`` ``(P, 3)``.

    The camera looks at the centre of the bounding box from far enough that the bounding
    sphere (plus a margin for link volumes) fills the vertical field of view. A planar
    motion is seen along the normal of its plane, slightly from above; anything else from
    a three-quarter view.
    """
    lo, hi = points.min(axis=0), points.max(axis=0)
    target = (lo + hi) / 2
    radius = max(0.3, 1.15 * float(np.linalg.norm(hi - lo)) / 2 + 0.1)
    direction = np.array([0.6, -1.0, 0.7])
    centred = points - points.mean(axis=0)
    _, sing, vt = np.linalg.svd(centred, full_matrices=False)
    if sing.size == 3 and sing[0] > 0 and sing[2] < 0.02 * sing[0]:
        normal = vt[2] if vt[2] @ direction >= 0 else -vt[2]
        up = np.array([0.0, 0.0, 1.0])
        lift = up - (up @ normal) * normal
        if np.linalg.norm(lift) > 1e-6:
            normal = normal + 0.25 * lift / np.linalg.norm(lift)
        direction = normal
    direction = direction / np.linalg.norm(direction)
    distance = radius / math.sin(math.radians(_CAMERA_FOV_DEG) / 2)
    return target, distance * direction


def _ghost_geometry(robot: Robot) -> Any:
    """A copy of the visual model whose meshes are sent as triangles, so colour applies.

    meshcat ignores the material sent with a Collada file, so the ghost's ``.dae`` meshes
    are replaced by Pinocchio's triangle soup of the same mesh (already scaled).
    """
    geom = robot.load_visual_model().copy()
    for obj in geom.geometryObjects:
        if obj.meshPath and type(obj.geometry).__name__.startswith("BVHModel"):
            obj.meshPath = ""
            obj.meshScale = np.ones(3)
    return geom


def _build_scene(
    vis: Any,
    robot: Robot,
    times: np.ndarray,
    qs: np.ndarray,
    qds: np.ndarray,
    *,
    fps: float,
    ghost: bool,
    paths: bool,
    repetitions: int,
) -> None:
    """Send the robot, the ghost, the paths, the camera and the animation to ``vis``."""
    meshcat, MeshcatVisualizer = _import_meshcat()
    g = meshcat.geometry
    vis["/Background"].set_property("top_color", list(_BACKGROUND[0]))
    vis["/Background"].set_property("bottom_color", list(_BACKGROUND[1]))
    vis["/Axes"].set_property("visible", False)

    views = []
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=_ZMQ_WARNING, category=DeprecationWarning)
        actual = MeshcatVisualizer(robot.model, None, robot.load_visual_model())
        actual.initViewer(viewer=vis)
        actual.loadViewerModel(rootNodeName="robot")
        views.append((actual, qs))
        if ghost:
            shadow = MeshcatVisualizer(robot.model, None, _ghost_geometry(robot))
            shadow.initViewer(viewer=vis)
            shadow.loadViewerModel(rootNodeName="reference", visual_color=list(GHOST_COLOR))
            views.append((shadow, qds))

    frame_id = robot.model.getFrameId(robot.end_effector_frame())
    ee, points = _kinematics(robot, qs, frame_id)
    ee_d, points_d = _kinematics(robot, qds, frame_id)
    if paths and len(times) > 1:
        for name, xyz, color in (
            ("actual", ee, ACTUAL_PATH_COLOR),
            ("reference", ee_d, REFERENCE_PATH_COLOR),
        ):
            vis[f"paths/{name}"].set_object(
                g.Line(
                    g.PointsGeometry(xyz.T.astype(np.float32)),
                    g.LineBasicMaterial(color=color, linewidth=2),
                )
            )

    # meshcat 0.3.2's orbit controls always look at the world origin: move the scene (our
    # root node and the grid) so that the centre of the motion is there instead.
    target, offset = _camera(np.vstack([points, points_d]))
    vis["/meshcat"].set_transform(_translation(-target))
    vis["/Grid"].set_transform(_translation(-target))
    # The camera lives in a frame rotated by +90° about x (three.js is y-up): (x, z, -y).
    vis["/Cameras/default/rotated/<object>"].set_property(
        "position", [float(offset[0]), float(offset[2]), float(-offset[1])]
    )

    anim = meshcat.animation.Animation(default_framerate=fps)
    for view, q_frames in views:
        viewer = view.viewer
        try:
            for k, qk in enumerate(q_frames):
                with anim.at_frame(viewer, k) as frame:
                    view.viewer = frame
                    view.display(qk)
        finally:
            view.viewer = viewer
        view.display(q_frames[0])
    if len(times) > 1:
        vis.set_animation(anim, play=True, repetitions=repetitions)


def _translation(p: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def _legend(robot: Robot, result: Any, duration: float, speed: float, ghost: bool) -> str:
    ctrl = getattr(result, "info", {}).get("controller", "")
    parts = [f"afbdsc-nlink: {robot.name}" + (f", {ctrl}" if ctrl else "")]
    parts.append(f"{duration:.2f} s at {speed:g}x")
    parts.append("solid: measured q")
    if ghost:
        parts.append("translucent green: reference q_d")
    parts.append("lines: end-effector path (orange measured, green reference)")
    return " | ".join(parts)


# --- public entry point -----------------------------------------------------------------------
def animate(
    result: TrackingResult,
    robot: Robot | None = None,
    *,
    html: str | os.PathLike[str] | None = None,
    live: bool = False,
    speed: float = 1.0,
    fps: float = 30.0,
    ghost: bool = True,
    paths: bool = True,
    repetitions: int = 1,
    server: ViewerServer | None = None,
    block: bool = True,
) -> Path | str:
    """Animate a tracked trajectory in meshcat: offline HTML file or live browser view.

    The robot follows the measured ``result.q`` at ``speed`` times real time; with
    ``ghost`` a translucent green copy follows the reference ``result.q_d``; with ``paths``
    the end-effector paths of both are drawn (orange measured, green reference). The camera
    frames everything the robot sweeps through.

    Parameters
    ----------
    result : TrackingResult
        The run: ``t`` ``(K,)`` [s], ``q`` and ``q_d`` ``(K, n)`` [rad or m].
    robot : Robot, optional
        The robot it was run on. Default: ``load_robot(result.info["robot"])``, which works
        for the built-in and example-robot-data robots loaded by name.
    html : path, optional
        Write one self-contained HTML file here (parent folders are created). It inlines
        the viewer and the meshes, fetches nothing and plays the animation on load; append
        ``#t=<seconds>`` to its URL to see it paused at that animation time.
    live : bool
        Serve the animation from a meshcat server on 127.0.0.1 and print its URL.
    speed : float
        Playback speed, > 0 (1 = real time).
    fps : float
        Animation frame rate [frames/s] in [1, 120]; the run is resampled (linear
        interpolation of q) to ``duration / speed * fps`` frames.
    ghost : bool
        Show the translucent robot at ``q_d``.
    paths : bool
        Draw the end-effector paths of ``q`` and ``q_d``.
    repetitions : int
        How many times the animation plays (>= 1).
    server : ViewerServer, optional
        With ``live``: the server to use (it is left running). Default: a new one.
    block : bool
        With ``live`` and a new server: wait until a browser has opened the URL and the
        animation has played (plus 3 s), or until Ctrl-C, then stop the server. With
        ``block=False`` the new server runs until the interpreter exits.

    Returns
    -------
    Path or str
        The HTML file written, or the URL of the live view.

    Raises
    ------
    InvalidInputError
        Neither or both of ``html`` and ``live``; a bad ``speed``, ``fps`` or
        ``repetitions``; ``result`` does not match ``robot``.
    MissingExtraError
        meshcat is not installed.
    ViewerServerError
        The live server could not be started.
    """
    if (html is None) == (not live):
        raise InvalidInputError(
            f"animate needs exactly one of html=FILE or live=True, got html={html!r}, live={live!r}"
        )
    if not (isinstance(speed, int | float) and math.isfinite(speed) and speed > 0):
        raise InvalidInputError(f"speed must be a finite number > 0, got {speed!r}")
    if not (isinstance(fps, int | float) and 1 <= fps <= 120):
        raise InvalidInputError(f"fps must be a number of frames/s in [1, 120], got {fps!r}")
    if isinstance(repetitions, bool) or not isinstance(repetitions, int) or repetitions < 1:
        raise InvalidInputError(f"repetitions must be an integer >= 1, got {repetitions!r}")
    if server is not None and not live:
        raise InvalidInputError("server= is only used with live=True")
    meshcat, _ = _import_meshcat()
    if robot is None:
        robot = _robot_of(result)
    t, q, q_d = _check_result(result, robot)
    times, qs, qds = _frames(t, q, q_d, float(speed), float(fps))
    options: dict[str, Any] = {
        "fps": float(fps),
        "ghost": ghost,
        "paths": paths,
        "repetitions": repetitions,
    }
    duration = float(t[-1] - t[0])

    if html is not None:
        recorder = _SceneRecorder()
        vis = meshcat.Visualizer(window=recorder)
        _build_scene(vis, robot, times, qs, qds, **options)
        path = Path(html)
        path.parent.mkdir(parents=True, exist_ok=True)
        title = f"afbdsc-nlink: {robot.name}"
        path.write_text(
            recorder.html(title, _legend(robot, result, duration, speed, ghost)),
            encoding="utf-8",
        )
        return path

    own = server is None
    srv = ViewerServer() if server is None else server
    try:
        _build_scene(srv.visualizer, robot, times, qs, qds, **options)
        print(
            f"meshcat: the animation ({duration:.2f} s at {speed:g}x) is at {srv.url}"
            + (
                " ; it stops after playing once in a browser, or on Ctrl-C" if own and block else ""
            ),
            file=sys.stderr,
        )
        if own and block:
            srv.wait_for_browser()
            time.sleep(repetitions * duration / speed + _LIVE_MARGIN)
    finally:
        if own and block:
            srv.close()
    return srv.url


def _robot_of(result: Any) -> Robot:
    from .robot import load_robot

    name = getattr(result, "info", {}).get("robot")
    if not isinstance(name, str) or not name:
        raise InvalidInputError(
            "animate needs robot=...: result.info has no 'robot' name to load it from"
        )
    try:
        return load_robot(name)
    except InvalidInputError as exc:
        raise InvalidInputError(
            f"animate could not load robot {name!r} named in result.info ({exc}); pass robot="
        ) from exc
