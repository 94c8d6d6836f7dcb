"""Browser view: a tracked trajectory animated in meshcat, live or as one offline HTML file.

:func:`animate` shows the robot following the measured ``q(t)`` of a
:class:`~afbdsc_nlink.results.TrackingResult` at real speed, a green wireframe *ghost* of
the robot at the reference ``q_d(t)`` over it (a wireframe, so that it does not z-fight with
the robot where the tracking is good) and the end-effector paths of both (orange:
actual, green: reference), with the camera framing the whole motion. It either

- writes **one self-contained HTML file** (``html=path``, :mod:`.html`): nothing is fetched
  from the network and no server process is started (the scene is recorded in memory); or
- serves the scene **live** (``live=True``, :mod:`.server`) from a meshcat server bound to
  127.0.0.1, whose URL (the port moves on when 7000 is taken) is printed.

meshcat is an optional dependency (``pip install "afbdsc-nlink[viz]"``); it is imported
only when a function here is called, so importing this package never needs it.
"""

from __future__ import annotations

import math
import os
import time
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..._log import announce, get_logger
from ...errors import InvalidInputError, MimicJointWarning, RobotLoadError
from ._imports import import_meshcat
from .html import SceneRecorder
from .scene import build_scene, check_result, frames, legend
from .server import ViewerServer, ViewerServerError

if TYPE_CHECKING:
    from ...model import Robot
    from ...results import TrackingResult
    from ...results.task_metrics import TaskTarget

__all__ = ["ViewerServer", "ViewerServerError", "animate"]

_log = get_logger(__name__)

#: Seconds a live view keeps serving after the animation has played in the browser.
_LIVE_MARGIN = 3.0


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
    task: TaskTarget | None = None,
) -> Path | str:
    """Animate a tracked trajectory in meshcat: offline HTML file or live browser view.

    The robot follows the measured ``result.q`` at ``speed`` times real time; with
    ``ghost`` a green wireframe copy follows the reference ``result.q_d``; with ``paths``
    the end-effector paths of both are drawn (orange measured, green reference). The camera
    frames everything the robot sweeps through.

    Parameters
    ----------
    result : TrackingResult
        The run: ``t`` ``(K,)`` [s], ``q`` and ``q_d`` ``(K, n)`` [rad or m].
    robot : Robot, optional
        The robot it was run on. Default: loaded again from ``result.info["robot_source"]``
        (its name or URDF path, chain, locked joints, package folders, gravity, flange), or
        for a result that records no source, ``load_robot(result.info["robot"])``.
    html : path, optional
        Write one self-contained HTML file here (parent folders are created). It inlines
        the viewer and the meshes, fetches nothing and plays the animation on load, with the
        simulated time shown in its top left corner; append ``#t=<seconds>`` to its URL to
        see it paused at that animation time.
    live : bool
        Serve the animation from a meshcat server on 127.0.0.1 and log its URL (INFO, on
        the ``afbdsc_nlink.views.meshcat`` logger; written on stderr too when no handler
        shows that record, so a blocking view is never left without its URL).
    speed : float
        Playback speed, > 0 (1 = real time).
    fps : float
        Animation frame rate [frames/s] in [1, 120]; the run is resampled (linear
        interpolation of q) to ``duration / speed * fps`` frames.
    ghost : bool
        Show the robot at ``q_d`` as a green wireframe.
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
    task : TaskReference, optional
        The task reference the run tracked: with ``paths``, its frame's desired path (the
        whole path) is drawn as a green line and the path it reached as an orange trail that
        grows as the robot moves, instead of the end-effector paths of ``q`` and ``q_d``.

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
    meshcat, _ = import_meshcat()
    if robot is None:
        robot = _robot_of(result)
    t, q, q_d = check_result(result, robot)
    times, qs, qds = frames(t, q, q_d, float(speed), float(fps))
    options: dict[str, Any] = {
        "fps": float(fps),
        "ghost": ghost,
        "paths": paths,
        "repetitions": repetitions,
    }
    if task is not None:
        from ...results.task_metrics import frame_path

        # The whole path, also where the run stops before its end.
        end = float(getattr(getattr(task, "path", None), "duration", times[-1]))
        options["task_desired"] = task.target(np.union1d(times, np.linspace(0.0, end, 401)))[0]
        options["task_reached"] = frame_path(robot, qs, task.frame)
    duration = float(t[-1] - t[0])

    if html is not None:
        recorder = SceneRecorder()
        vis = meshcat.Visualizer(window=recorder)
        build_scene(vis, robot, times, qs, qds, **options)
        path = Path(html)
        path.parent.mkdir(parents=True, exist_ok=True)
        title = f"afbdsc-nlink: {robot.name}"
        path.write_text(
            recorder.html(
                title,
                legend(robot, result, duration, speed, ghost, task.frame if task else None),
                start=float(t[0]),
                speed=float(speed),
                end=float(t[-1]),
            ),
            encoding="utf-8",
        )
        return path

    own = server is None
    srv = ViewerServer() if server is None else server
    try:
        build_scene(srv.visualizer, robot, times, qs, qds, **options)
        announce(
            _log,
            "meshcat: the animation (%.2f s at %gx) is at %s%s",
            duration,
            speed,
            srv.url,
            " ; it stops after playing once in a browser, or on Ctrl-C" if own and block else "",
        )
        if own and block:
            srv.wait_for_browser()
            time.sleep(repetitions * duration / speed + _LIVE_MARGIN)
    finally:
        if own and block:
            srv.close()
    return srv.url


def _robot_of(result: Any) -> Robot:
    from ...model import load_robot
    from ...model.reload import robot_from_info

    info = getattr(result, "info", {})
    name = info.get("robot")
    if info.get("robot_source") is not None:  # how the run's robot was loaded
        try:
            return robot_from_info(info)
        except (InvalidInputError, RobotLoadError) as exc:
            raise InvalidInputError(
                f"animate could not load robot {name!r} again from result.info['robot_source'] "
                f"({exc}); pass robot= (the Robot the run was on)"
            ) from exc
    if not isinstance(name, str) or not name:
        raise InvalidInputError(
            "animate needs robot=...: result.info has no 'robot' name to load it from"
        )
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", MimicJointWarning)  # said when the run loaded it
            robot = load_robot(name)
    except (InvalidInputError, RobotLoadError) as exc:
        raise InvalidInputError(
            f"animate could not load robot {name!r} named in result.info ({exc}); pass "
            "robot= (the Robot the run was on)"
        ) from exc
    q = np.asarray(getattr(result, "q", None), dtype=float)
    if q.ndim == 2 and q.shape[1] != robot.n:
        # A result of a release that recorded the name only, not the chain or locked joints.
        raise InvalidInputError(
            f"animate: result.q has {q.shape[1]} joints but load_robot({name!r}) (the name in "
            f"result.info) has {robot.n}; the run was on an arm cut out with chain= or with "
            "joints locked, which this result's info does not record: pass robot= (the Robot "
            "the run was on)"
        )
    return robot
