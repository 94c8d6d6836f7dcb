"""The live view's server: meshcat's, with HTTP bound to 127.0.0.1, owned by this process.

meshcat 0.3.2's stock server listens on every interface for HTTP (only ZeroMQ is bound to
127.0.0.1), hence our own launcher; ``Visualizer.wait()`` blocks every later command, hence
:meth:`ViewerServer.wait_for_browser` on a socket of its own. :class:`ViewerServer` stops the
process on :meth:`~ViewerServer.close`, at interpreter exit, on Ctrl-C and on SIGTERM; the
server also exits by itself within half a second if its parent dies.
"""

from __future__ import annotations

import atexit
import contextlib
import os
import selectors
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

from ...errors import ViewerServerError
from ._imports import import_meshcat

__all__ = ["ViewerServer", "ViewerServerError"]

#: Seconds to wait for the server to print its URLs.
_SERVER_START_TIMEOUT = 30.0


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
# The page meshcat serves gets a clock (animation time, top left), as our offline page has.
_CLOCK = (
    b'<div id="afbdsc-clock" style="position:absolute;left:8px;top:8px;padding:4px 10px;'
    b'font:bold 16px monospace;color:#222;background:rgba(255,255,255,0.85);z-index:10" '
    b'title="animation time">t = 0.00 s</div><script>(function(){'
    b'var c=document.getElementById("afbdsc-clock"),s=null;function k(){'
    b'var v=window.viewer,a=(v&&v.animator&&isFinite(v.animator.time))?v.animator.time:0;'
    b'var x="t = "+a.toFixed(2)+" s";if(x!==s){c.textContent=x;s=x;}'
    b'window.requestAnimationFrame(k);}k();})();</script>'
)
_Handler = zmqserver.StaticFileHandlerNoCache
_base_content = tornado.web.StaticFileHandler.get_content.__func__
def _page(abspath):
    with open(abspath, "rb") as f:
        return f.read().replace(b"</body>", _CLOCK + b"</body>", 1)
def _get_content(cls, abspath, start=None, end=None):
    if abspath.endswith("index.html"):
        return [_page(abspath)[start:end]]
    return _base_content(cls, abspath, start, end)
def _get_content_size(self):
    if self.absolute_path.endswith("index.html"):
        return len(_page(self.absolute_path))
    return tornado.web.StaticFileHandler.get_content_size(self)
_Handler.get_content = classmethod(_get_content)
_Handler.get_content_size = _get_content_size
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
        meshcat, _ = import_meshcat()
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
