"""The scene of a tracked run: the robot at ``q(t)``, a ghost at ``q_d(t)``, paths, camera.

Notes on meshcat 0.3.2: ``setCamera*`` of Pinocchio's visualiser fail, hence the camera is
placed through ``/Cameras/default``; its orbit controls always look at the world origin, so
the scene is moved to put the motion's centre there.
"""

from __future__ import annotations

import copy
import math
import warnings
from typing import TYPE_CHECKING, Any

import numpy as np

from ...errors import InvalidInputError
from ._imports import ZMQ_WARNING, import_meshcat

if TYPE_CHECKING:
    from ...model import Robot

__all__ = ["build_scene", "check_result", "frames", "legend"]

#: RGBA of the ghost robot at q_d (drawn as a wireframe), and RGB of the end-effector paths.
GHOST_COLOR = (0.10, 0.65, 0.30, 0.15)
ACTUAL_PATH_COLOR = 0xE8590C
REFERENCE_PATH_COLOR = 0x2B9348

#: A task path's reached trail is cut into at most this many pieces, each shown from the
#: frame its last point is reached at (meshcat animates properties, not a line's length).
TRAIL_PIECES = 120

#: Background gradient (top, bottom), RGB in [0, 1]: light, so the arm stands out.
_BACKGROUND = ((0.96, 0.96, 0.97), (0.78, 0.80, 0.84))

#: Vertical field of view of meshcat's default camera [deg].
_CAMERA_FOV_DEG = 75.0


def check_result(result: Any, robot: Robot) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(t, q, q_d)`` of a result that can be animated on ``robot``, or a clear error."""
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


def frames(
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


class _WireframeWindow:
    """A meshcat window proxy that draws every mesh it sends as a wireframe.

    The ghost at ``q_d`` goes through it: a solid translucent copy z-fights with the robot
    at ``q`` wherever the tracking is good, while a wireframe stays readable on top of it.
    Pinocchio's ``loadViewerModel`` only takes a colour, hence the material is changed here,
    on the way out, before the command is sent (live) or recorded (offline page).
    """

    def __init__(self, window: Any) -> None:
        self._window = window

    def send(self, command: Any) -> None:
        """Send ``command`` with a wireframe copy of its mesh's material, if it has one."""
        for holder in (getattr(command, "object", None), command):
            material = getattr(holder, "material", None)
            if holder is not None and material is not None and hasattr(material, "wireframe"):
                material = copy.copy(material)  # meshcat shares a default material object
                material.wireframe = True
                holder.material = material
                break
        self._window.send(command)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._window, name)


def _wireframe_view(meshcat: Any, vis: Any) -> Any:
    """A visualiser on the same window and path as ``vis`` whose meshes are wireframes."""
    view = meshcat.Visualizer(window=_WireframeWindow(vis.window))
    view.path = vis.path
    return view


def build_scene(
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
    task_desired: np.ndarray | None = None,
    task_reached: np.ndarray | None = None,
) -> None:
    """Send the robot, the ghost, the paths, the camera and the animation to ``vis``.

    With a task path, ``task_desired`` and ``task_reached`` ``(F, 3)`` [m] (its frame's
    desired and reached positions at the animation's frames): the desired path is drawn as
    a line and the reached one as a trail that grows as the frame moves, instead of the
    end-effector paths of ``q`` and ``q_d``.
    """
    meshcat, MeshcatVisualizer = import_meshcat()
    qs, qds = robot.configuration(qs), robot.configuration(qds)  # angles -> Pinocchio's q
    g = meshcat.geometry
    vis["/Background"].set_property("top_color", list(_BACKGROUND[0]))
    vis["/Background"].set_property("bottom_color", list(_BACKGROUND[1]))
    vis["/Axes"].set_property("visible", False)

    views = []
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=ZMQ_WARNING, category=DeprecationWarning)
        actual = MeshcatVisualizer(robot.model, None, robot.load_visual_model())
        actual.initViewer(viewer=vis)
        actual.loadViewerModel(rootNodeName="robot")
        views.append((actual, qs))
        if ghost:
            shadow = MeshcatVisualizer(robot.model, None, _ghost_geometry(robot))
            shadow.initViewer(viewer=_wireframe_view(meshcat, vis))
            shadow.loadViewerModel(rootNodeName="reference", visual_color=list(GHOST_COLOR))
            views.append((shadow, qds))

    frame_id = robot.frame_id(robot.end_effector_frame())
    ee, points = _kinematics(robot, qs, frame_id)
    ee_d, points_d = _kinematics(robot, qds, frame_id)
    task = task_desired is not None and task_reached is not None
    if paths and len(times) > 1 and task:
        vis["paths/task_desired"].set_object(
            g.Line(
                g.PointsGeometry(np.asarray(task_desired).T.astype(np.float32)),
                g.LineBasicMaterial(color=REFERENCE_PATH_COLOR, linewidth=2),
            )
        )
    elif paths and len(times) > 1:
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
    if paths and len(times) > 1 and task:
        _trail(vis, anim, np.asarray(task_reached), ACTUAL_PATH_COLOR)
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


def _trail(vis: Any, anim: Any, xyz: np.ndarray, color: int) -> None:
    """The reached path ``(F, 3)`` as pieces ``paths/task_reached/<j>``, each shown once reached.

    Piece ``j`` joins frames ``[a_j, b_j]`` (consecutive pieces share their end point); it is
    hidden at frame 0 and shown from frame ``b_j`` on, so the trail grows with the motion
    and starts again with each repetition. It is drawn last and over everything (no depth
    test): within a millimetre of the desired line, a depth-tested trail would z-fight with
    it and show as a few orange dots.
    """
    g = import_meshcat()[0].geometry
    count = xyz.shape[0]
    edges = np.unique(np.linspace(0, count - 1, min(TRAIL_PIECES, count - 1) + 1).astype(int))
    for j, (a, b) in enumerate(zip(edges[:-1], edges[1:], strict=True)):
        node = f"paths/task_reached/{j}"
        vis[node].set_object(
            g.Line(
                g.PointsGeometry(xyz[a : b + 1].T.astype(np.float32)),
                g.LineBasicMaterial(color=color, linewidth=3, transparent=True, depthTest=False),
            )
        )
        vis[node].set_property("visible", False)
        with anim.at_frame(vis, 0) as frame:
            frame[node].set_property("visible", "boolean", False)
        with anim.at_frame(vis, int(b)) as frame:
            frame[node].set_property("visible", "boolean", True)


def _translation(p: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def legend(
    robot: Robot, result: Any, duration: float, speed: float, ghost: bool, task: str | None = None
) -> str:
    """The one-line legend under the view (the clock ``t = ... s`` is drawn beside it).

    ``task``: the frame of a task path, whose desired path and reached trail are drawn.
    """
    ctrl = getattr(result, "info", {}).get("controller", "")
    parts = [f"afbdsc-nlink: {robot.name}" + (f", {ctrl}" if ctrl else "")]
    parts.append(f"{duration:.2f} s at {speed:g}x")
    parts.append("solid: measured q")
    if ghost:
        parts.append("green wireframe: reference q_d")
    if task is not None:
        parts.append(f"frame {task!r}: green line the desired path, orange trail the reached one")
    else:
        parts.append("lines: end-effector path (orange measured, green reference)")
    return " | ".join(parts)
