"""A task-space path as a joint reference: IK at every sample, a spline, the limits checked.

:func:`task_reference` solves the inverse kinematics of a :class:`TaskPath` at samples
``dt`` apart (:mod:`.inverse_kinematics`), fits a C² cubic spline through the joint
solutions and checks, before any run, that the arm can follow it: every pose within reach,
no singularity, every joint inside its position limits and its URDF velocity limit (and an
acceleration limit if given). The :class:`TaskReference` it returns is a
:class:`~afbdsc_nlink.sim.reference.Reference` like any other: ``q̇_d`` and ``q̈_d`` are the
spline's exact derivatives (no finite difference of IK samples, whose noise the DSC filter
and every baseline would pass to the torque), it pickles, and it enters ``track``, ``sweep``
and ``tune`` as ``q_d``. It also gives the frame's desired pose (:meth:`TaskReference.target`)
for the task-space metrics (:mod:`afbdsc_nlink.results.task_metrics`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validate import number, vector
from ..control import ReferenceSample
from ..errors import InvalidInputError, PathInfeasibleError
from ..model import Robot
from .inverse_kinematics import solve_path
from .reference import Reference
from .reference_input import default_reference
from .task_path import TaskPath

__all__ = [
    "REACH_TOLERANCE",
    "SINGULAR_VALUE",
    "TaskReference",
    "fitting_speed",
    "task_reference",
]

#: A pose is out of reach when the IK leaves the frame farther than this from it [m] (or
#: the same number in rad from its orientation): a converged solve is at ~1e-12.
REACH_TOLERANCE = 1e-6

#: Near a singularity: the frame Jacobian's smallest singular value below this [m/rad for
#: the translation rows]. At 1e-2, a 0.1 m/s path asks up to ~10 rad/s of some joint, beyond
#: every arm's velocity limits in the library; the velocity check catches milder cases.
SINGULAR_VALUE = 1e-2


class TaskReference(Reference):
    """The joint reference of a task-space path: a cubic spline through its IK solutions.

    Build one with :func:`task_reference`. Before ``t = 0`` and after the path ends it holds
    still (zero velocity and acceleration).

    Attributes
    ----------
    path : TaskPath
        The path in task space.
    frame : str
        The robot's frame that follows it.
    orientation : bool
        Whether the orientation is followed (6 task rows) or only the position (3).
    knots : (K,)
        The IK sample times [s].
    q_knots : (K, n)
        The IK solutions there [rad or m].
    """

    def __init__(
        self,
        path: TaskPath,
        frame: str,
        knots: np.ndarray,
        q_knots: np.ndarray,
        held_rotation: np.ndarray | None,
        orientation: bool,
        bc_type: Any,
    ) -> None:
        from scipy.interpolate import CubicSpline

        self.path, self.frame, self.orientation = path, frame, bool(orientation)
        self.knots, self.q_knots = knots, q_knots
        for arr in (self.knots, self.q_knots):
            arr.setflags(write=False)
        self.n = int(q_knots.shape[1])
        self.t1 = float(knots[-1])
        self._held = held_rotation
        self._spline = CubicSpline(knots, q_knots, axis=0, bc_type=bc_type)
        self._d1 = self._spline.derivative(1)
        self._d2 = self._spline.derivative(2)

    def __call__(self, t: float) -> ReferenceSample:
        """Return the reference at time ``t`` [s]: the row of :meth:`samples` at ``[t]``."""
        q, dq, ddq = self.samples(np.array([float(t)]))
        return ReferenceSample(q[0], dq[0], ddq[0])

    def samples(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(q_d, q̇_d, q̈_d)`` at ``times`` ``(K,)`` [s], each ``(K, n)``; held outside the path."""
        t = np.asarray(times, dtype=float)
        tc = np.clip(t, 0.0, self.t1)
        inside = ((t >= 0.0) & (t <= self.t1))[:, None]
        return (
            self._spline(tc),
            np.where(inside, self._d1(tc), 0.0),
            np.where(inside, self._d2(tc), 0.0),
        )

    def jerk(self, times: np.ndarray) -> np.ndarray:
        """The spline's third derivative ``(K, n)`` at ``times`` [rad/s³] (0 outside the path)."""
        t = np.asarray(times, dtype=float)
        inside = ((t >= 0.0) & (t <= self.t1))[:, None]
        return np.where(inside, self._spline(np.clip(t, 0.0, self.t1), 3), 0.0)

    def target(self, times: ArrayLike) -> tuple[np.ndarray, np.ndarray | None]:
        """The frame's desired position ``(K, 3)`` [m] and rotation ``(K, 3, 3)`` at ``times``.

        The rotation is None when only the position is followed; a path without orientations
        holds the frame's orientation at ``q_d(0)``.
        """
        t = np.atleast_1d(np.asarray(times, dtype=float))
        p, _ = self.path.position(t)
        if not self.orientation:
            return p, None
        R = self.path.rotation(t)
        held = self._held if self._held is not None else np.eye(3)  # held: set when R is None
        return p, (R if R is not None else np.broadcast_to(held, (t.size, 3, 3)).copy())

    def describe(self) -> dict[str, Any]:
        """``{"kind": "task_path", "n", "frame", "orientation", "knots", "path": {...}}``."""
        return {"kind": "task_path", "n": self.n, "frame": self.frame,
                "orientation": self.orientation, "knots": int(self.knots.size),
                "path": self.path.describe()}  # fmt: skip

    def __repr__(self) -> str:
        return f"TaskReference({self.path!r}, frame={self.frame!r}, n={self.n})"


def task_reference(
    robot: Robot,
    path: TaskPath,
    *,
    q_start: ArrayLike | None = None,
    orientation: bool = True,
    dt: float = 0.01,
    acceleration_limit: ArrayLike | None = None,
    jerk_limit: ArrayLike | None = None,
    singular_value: float = SINGULAR_VALUE,
) -> TaskReference:
    """The joint reference that moves a frame of ``robot`` along ``path``, or a clear refusal.

    Parameters
    ----------
    robot : Robot
        The arm (its nominal kinematics).
    path : TaskPath
        Where the frame should be; its ``frame`` (None: the tool frame).
    q_start : (n,), optional
        Where the IK of the first pose starts [rad or m] (it chooses the arm's branch).
        Default: the robot's home pose, else the middle of its joint limits.
    orientation : bool
        Follow the orientation too (6 task rows; the path's, or the frame's at the start
        held), or the position only (3 rows: an arm of fewer than 6 joints reaches few
        orientations; a planar arm, the positions in its plane).
    dt : float
        Spacing of the IK samples [s], > 0; the spline's knots.
    acceleration_limit : float or (n,), optional
        Joint acceleration limits [rad/s² or m/s²] to check (a URDF has none); None: none.
    jerk_limit : float or (n,), optional
        Joint jerk limits [rad/s³ or m/s³] to check on the spline's third derivative (constant
        on each piece between knots); None: none.
    singular_value : float
        Refuse a sample where the frame Jacobian's smallest singular value is below this.

    Returns
    -------
    TaskReference

    Raises
    ------
    PathInfeasibleError
        The path cannot be followed; the message names the cause, the path time [s] and
        the joint or distance: a pose out of reach (how far the frame stays from it), a
        singularity, a joint position limit, a velocity limit (and the speed that fits), an
        acceleration or a jerk limit.
    InvalidInputError
        A bad argument (unknown frame, wrong shape).
    """
    if not isinstance(robot, Robot):
        raise InvalidInputError(
            f"task_reference needs a Robot (load_robot), got {type(robot).__name__}"
        )
    if not isinstance(path, TaskPath):
        raise InvalidInputError(f"path must be a TaskPath, got {type(path).__name__}")
    dt = number("dt", dt, minimum=0.0, unit="s")
    singular_value = number("singular_value", singular_value, minimum=0.0, strict=False)
    frame = path.frame if path.frame is not None else robot.end_effector_frame()
    frame_id = robot.frame_id(frame)
    if q_start is None:
        q0 = np.array(default_reference(robot).offset, dtype=float)
    else:
        q0 = vector("q_start", q_start, robot.n, broadcast=False)
    accel = _limit("acceleration_limit", acceleration_limit, robot.n)
    jerk = _limit("jerk_limit", jerk_limit, robot.n)

    count = max(4, math.ceil(path.duration / dt - 1e-9) + 1)
    knots = np.linspace(0.0, path.duration, count)
    positions, _ = path.position(knots)
    held = None
    rotations = path.rotation(knots) if orientation else None
    if orientation and rotations is None:
        data = robot.model.createData()
        pin.forwardKinematics(robot.model, data, robot.configuration(q0))
        start = pin.updateFramePlacement(robot.model, data, frame_id)
        held = np.array(start.rotation)
        rotations = np.broadcast_to(held, (count, 3, 3)).copy()
    ik = solve_path(robot, frame_id, positions, rotations, q0)
    bc = "clamped" if path.at_rest else "not-a-knot"  # rest to rest: q̇ = 0 at both ends
    ref = TaskReference(path, frame, knots, ik.q, held, orientation, bc)
    failures = [
        _reach(ik, knots, positions, frame),
        _singularity(ik, knots, frame, singular_value),
        *_limits(robot, ref, path, accel, jerk),
    ]
    found = [f for f in failures if f is not None]
    if found:  # the first in path time; at one time, in the order above
        raise min(enumerate(found), key=lambda item: (item[1].time, item[0]))[1]
    return ref


def _limit(name: str, value: ArrayLike | None, n: int) -> np.ndarray | None:
    if value is None:
        return None
    out = vector(name, value, n)
    if np.any(out <= 0):
        raise InvalidInputError(f"{name} must be > 0 for every joint, got {out}")
    return out


def _reach(
    ik: Any, knots: np.ndarray, positions: np.ndarray, frame: str
) -> PathInfeasibleError | None:
    far = np.maximum(ik.position_error, ik.orientation_error)
    if np.all(far <= REACH_TOLERANCE):
        return None
    k = int(np.flatnonzero(far > REACH_TOLERANCE)[0])
    last = int(np.flatnonzero(far > REACH_TOLERANCE)[-1])
    worst = int(np.argmax(ik.position_error))
    return PathInfeasibleError(
        f"The path is out of reach from t = {knots[k]:.4g} s to {knots[last]:.4g} s: frame "
        f"{frame!r} stays up to {ik.position_error[worst]:.4g} m from it (at t = "
        f"{knots[worst]:.4g} s, the position {np.round(positions[worst], 4).tolist()} m) and "
        f"up to {math.degrees(float(ik.orientation_error.max())):.3g}° from its orientation; "
        "move the path closer to the robot's base or change its orientation",
        "reach",
        float(knots[k]),
    )


def _singularity(
    ik: Any, knots: np.ndarray, frame: str, threshold: float
) -> PathInfeasibleError | None:
    low = ik.sigma_min < threshold
    if not low.any():
        return None
    k = int(np.flatnonzero(low)[0])
    return PathInfeasibleError(
        f"The path passes near a singularity at t = {knots[k]:.4g} s: the smallest singular "
        f"value of frame {frame!r}'s Jacobian is {ik.sigma_min[k]:.3g} < {threshold:g} (the "
        "joints would need unbounded speeds there); move the path away from the arm's "
        "stretched-out or folded poses, or from aligned wrist axes",
        "singularity",
        float(knots[k]),
    )


def _limits(
    robot: Robot,
    ref: TaskReference,
    path: TaskPath,
    accel: np.ndarray | None,
    jerk: np.ndarray | None,
) -> list[PathInfeasibleError | None]:
    """Position, velocity, acceleration limits on the knots and midpoints; jerk on midpoints."""
    knots = ref.knots
    grid = np.sort(np.concatenate([knots, 0.5 * (knots[1:] + knots[:-1])]))
    q, dq, ddq = ref.samples(grid)
    names = robot.joint_names
    units = ["m" if kind == "prismatic" else "rad" for kind in robot.joint_types]
    out: list[PathInfeasibleError | None] = []
    lower, upper = np.asarray(robot.lower, float), np.asarray(robot.upper, float)
    outside = (q < lower) | (q > upper)
    if outside.any():
        k, i = (int(v) for v in np.argwhere(outside)[0])
        out.append(PathInfeasibleError(
            f"The path takes joint {names[i]!r} to {q[k, i]:.4g} at t = {grid[k]:.4g} s, "
            f"outside its limits [{lower[i]:.4g}, {upper[i]:.4g}]; start the IK elsewhere "
            "(q_start) or move the path",
            "position_limit", float(grid[k]), names[i],
        ))  # fmt: skip
    vlim = np.asarray(robot.velocity_limit, float)
    has = np.isfinite(vlim) & (vlim > 0)
    ratio = np.where(has, np.abs(dq) / np.where(has, vlim, 1.0), 0.0)
    if ratio.max() > 1.0:
        k, i = (int(v) for v in np.argwhere(ratio > 1.0)[0])
        out.append(PathInfeasibleError(
            f"The path asks joint {names[i]!r} for {abs(dq[k, i]):.4g} {units[i]}/s at t = "
            f"{grid[k]:.4g} s, over its velocity limit {vlim[i]:.4g} {units[i]}/s; "
            + _what_fits(path, grid, dq, vlim, has),
            "velocity_limit", float(grid[k]), names[i],
        ))  # fmt: skip
    if accel is not None:
        over = np.abs(ddq) > accel
        if over.any():
            k, i = (int(v) for v in np.argwhere(over)[0])
            out.append(PathInfeasibleError(
                f"The path asks joint {names[i]!r} for {abs(ddq[k, i]):.4g} {units[i]}/s² at t "
                f"= {grid[k]:.4g} s, over its acceleration limit {accel[i]:.4g} {units[i]}/s²; "
                "lower the path's acceleration or speed",
                "acceleration_limit", float(grid[k]), names[i],
            ))  # fmt: skip
    if jerk is not None:
        middle = 0.5 * (knots[1:] + knots[:-1])  # the third derivative is constant on a piece
        dddq = ref.jerk(middle)
        over = np.abs(dddq) > jerk
        if over.any():
            k, i = (int(v) for v in np.argwhere(over)[0])
            out.append(PathInfeasibleError(
                f"The path asks joint {names[i]!r} for a jerk of {abs(dddq[k, i]):.4g} "
                f"{units[i]}/s³ between t = {knots[k]:.4g} and {knots[k + 1]:.4g} s, over its "
                f"limit {jerk[i]:.4g} {units[i]}/s³; lower the path's acceleration or speed",
                "jerk_limit", float(knots[k]), names[i],
            ))  # fmt: skip
    return out


def fitting_speed(
    path: TaskPath, times: np.ndarray, dq: np.ndarray, vlim: np.ndarray, has: np.ndarray
) -> float:
    """The cruise speed [m/s] at which no joint exceeds its velocity limit on this geometry.

    Along a path timed by a speed law, ``q̇ = q'(s) ṡ`` with ``ṡ ≤ v`` the cruise speed, so
    ``v ≤ min_i vlim_i / max_s |q_i'(s)|`` keeps every joint within its limit whatever the
    ramps. ``q'(s) = q̇ / ṡ`` is read where the path moves at ≥ 1 % of its peak speed (below
    that the quotient is noise).
    """
    _, dp = path.position(times)
    speed = np.linalg.norm(dp, axis=1)
    moving = speed >= 0.01 * speed.max()
    slope = np.abs(dq[moving]) / speed[moving, None]  # |q'(s)| per joint
    peak = slope.max(axis=0)
    fits = np.where(has & (peak > 0), vlim / np.where(peak > 0, peak, 1.0), np.inf)
    return float(fits.min())


def _what_fits(
    path: TaskPath, times: np.ndarray, dq: np.ndarray, vlim: np.ndarray, has: np.ndarray
) -> str:
    ratio = float(np.max(np.where(has, np.abs(dq) / np.where(has, vlim, 1.0), 0.0)))
    if path.speed is None:
        return f"slow the path down by a factor of at least {ratio:.3g} (multiply its times by it)"
    v = fitting_speed(path, times, dq, vlim, has)
    fit = math.floor(v * 0.99 * 1e3) / 1e3 if v >= 1e-3 else v * 0.99
    return f"at {path.speed:g} m/s it does not fit; it fits at a speed of {fit:.4g} m/s or less"
