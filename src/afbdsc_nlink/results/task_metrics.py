"""Task-space metrics: how far a frame strays from its path [mm] and turns from it [deg].

From logged joint positions (one run's ``(K, n)`` or a batch's ``(K, B, n)``), forward
kinematics on the nominal model gives the frame's pose; against the desired pose of a task
reference (anything with ``frame``, ``orientation`` and ``target(times)``, such as
:class:`~afbdsc_nlink.sim.task_reference.TaskReference`), the position error is the distance
``‖p(q) − p_d‖`` [mm] and the orientation error the angle ``‖log₃(R(q)ᵀ R_d)‖`` [deg]. The
metrics are their RMSE and maximum over the samples with ``t >= t_settle``, the same window
as the joint metrics (``docs/protocol.md``).
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np
import pinocchio as pin

from ..errors import InvalidInputError
from ..model import Robot

__all__ = [
    "TASK_METRICS",
    "TaskTarget",
    "frame_errors",
    "frame_path",
    "task_metrics",
    "task_metrics_of_log",
]

#: The keys of :func:`task_metrics`, with their units.
TASK_METRICS = {
    "position_rmse_mm": "mm",
    "position_max_mm": "mm",
    "orientation_rmse_deg": "deg",
    "orientation_max_deg": "deg",
}


class TaskTarget(Protocol):
    """What a task-space metric needs of a reference: its frame and desired poses."""

    frame: str
    orientation: bool

    def target(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """Desired positions ``(K, 3)`` [m] and rotations ``(K, 3, 3)`` or None at ``times``."""
        ...  # pragma: no cover - protocol


def frame_path(robot: Robot, q: np.ndarray, frame: str) -> np.ndarray:
    """Positions ``(K, 3)`` [m] of ``frame`` in the world along joint positions ``q`` ``(K, n)``.

    NaN rows where ``q`` is not finite.
    """
    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[1] != robot.n:
        raise InvalidInputError(f"q must have shape (K, n={robot.n}), got {q.shape}")
    frame_id = robot.frame_id(frame)
    model, data = robot.model, robot.model.createData()
    out = np.full((q.shape[0], 3), np.nan)
    for k, qk in enumerate(q):
        if np.all(np.isfinite(qk)):
            pin.forwardKinematics(model, data, robot.configuration(qk))
            out[k] = pin.updateFramePlacement(model, data, frame_id).translation
    return out


def frame_errors(
    robot: Robot, times: np.ndarray, q: np.ndarray, target: TaskTarget
) -> tuple[np.ndarray, np.ndarray]:
    """Position error [m] and orientation error [rad] of ``target.frame`` at each sample.

    Parameters
    ----------
    robot : Robot
        The nominal model (its kinematics; a payload or inertia error does not move a frame).
    times : (K,)
        Sample times [s].
    q : (K, n) or (K, B, n)
        Joint positions [rad or m] logged at ``times``.
    target : TaskTarget
        The desired pose of the frame.

    Returns
    -------
    position, orientation : (K,) or (K, B)
        ``‖p(q) − p_d(t)‖`` [m]; ``‖log₃(R(q)ᵀ R_d(t))‖`` [rad], zero where the target has no
        orientation. NaN where ``q`` is not finite (a run that diverged).
    """
    times = np.asarray(times, dtype=float)
    q = np.asarray(q, dtype=float)
    if q.ndim not in (2, 3) or q.shape[0] != times.size or q.shape[-1] != robot.n:
        raise InvalidInputError(
            f"q must have shape ({times.size}, n={robot.n}) or ({times.size}, B, {robot.n}), "
            f"got {q.shape}"
        )
    frame_id = robot.frame_id(target.frame)
    p_d, R_d = target.target(times)
    flat = q.reshape(times.size, -1, robot.n)
    pos = np.full(flat.shape[:2], np.nan)
    ang = np.full(flat.shape[:2], np.nan)
    model, data = robot.model, robot.model.createData()
    for k in range(times.size):
        for b in range(flat.shape[1]):
            qk = flat[k, b]
            if not np.all(np.isfinite(qk)):
                continue
            pin.forwardKinematics(model, data, robot.configuration(qk))
            placement = pin.updateFramePlacement(model, data, frame_id)
            pos[k, b] = np.linalg.norm(placement.translation - p_d[k])
            ang[k, b] = (
                np.linalg.norm(pin.log3(placement.rotation.T @ R_d[k])) if R_d is not None else 0.0
            )
    shape = q.shape[:-1]
    return pos.reshape(shape), ang.reshape(shape)


def _window(
    times: np.ndarray, position: np.ndarray, orientation: np.ndarray, t_settle: float
) -> dict[str, Any]:
    if not (isinstance(t_settle, int | float) and math.isfinite(t_settle) and t_settle >= 0):
        raise InvalidInputError(f"t_settle must be a finite number >= 0 s, got {t_settle!r}")
    inside = times >= t_settle
    if not inside.any():
        nan = np.full(position.shape[1:], np.nan)
        return dict.fromkeys(TASK_METRICS, nan)
    out = {key: np.empty(position.shape[1]) for key in TASK_METRICS}
    # One contiguous column per run, so that a row of a batch sums in the order a run alone
    # does (numpy's pairwise sum over a strided axis rounds differently): the same bits.
    for b in range(position.shape[1]):
        pos_mm = 1e3 * np.ascontiguousarray(position[inside, b])
        ang_deg = np.degrees(np.ascontiguousarray(orientation[inside, b]))
        out["position_rmse_mm"][b] = np.sqrt(np.mean(pos_mm**2))
        out["position_max_mm"][b] = np.max(pos_mm)
        out["orientation_rmse_deg"][b] = np.sqrt(np.mean(ang_deg**2))
        out["orientation_max_deg"][b] = np.max(ang_deg)
    return out


def task_metrics_of_log(
    robot: Robot, times: np.ndarray, q: np.ndarray, target: TaskTarget, t_settle: float = 1.0
) -> dict[str, np.ndarray]:
    """The task-space metrics of every run of a batch from its log.

    Parameters
    ----------
    robot : Robot
        The nominal model.
    times : (K,)
        Logged times [s].
    q : (K, B, n)
        Logged joint positions of the ``B`` runs [rad or m].
    target : TaskTarget
        The task reference the batch tracked.
    t_settle : float
        Start of the window [s].

    Returns
    -------
    dict
        :data:`TASK_METRICS` keys, each ``(B,)`` (NaN for a run that diverged in the window
        or a window without samples).
    """
    q = np.asarray(q, dtype=float)
    if q.ndim != 3:
        raise InvalidInputError(f"q must be a batch log of shape (K, B, n), got {q.shape}")
    times = np.asarray(times, dtype=float)
    position, orientation = frame_errors(robot, times, q, target)
    return _window(times, position, orientation, t_settle)


def task_metrics(
    result: Any, target: TaskTarget, robot: Robot | None = None, t_settle: float | None = None
) -> dict[str, float]:
    """The task-space metrics of one run: position [mm] and orientation [deg] errors.

    Parameters
    ----------
    result : TrackingResult
        The run (``result.t`` ``(K,)``, ``result.q`` ``(K, n)``).
    target : TaskTarget
        The task reference it tracked (the run's ``q_d``).
    robot : Robot, optional
        The robot it ran on; default: loaded again from the result's info.
    t_settle : float, optional
        Start of the window [s]; default the run's own ``t_settle``.

    Returns
    -------
    dict of float
        ``position_rmse_mm``, ``position_max_mm``, ``orientation_rmse_deg``,
        ``orientation_max_deg`` over ``t >= t_settle``.
    """
    if robot is None:
        robot = result.load_robot()
    window = result.t_settle if t_settle is None else t_settle
    times = np.asarray(result.t, dtype=float)
    position, orientation = frame_errors(robot, times, np.asarray(result.q), target)
    values = _window(times, position[:, None], orientation[:, None], window)
    return {key: float(value[0]) for key, value in values.items()}
