"""The figure of a run in task space: the desired and reached paths of a frame, and its error.

:func:`task_path_figure` draws, for a run that tracked a task reference, the desired path
(the path itself, not the forward kinematics of ``q_d``) and the path the frame reached
(forward kinematics of the logged ``q``): in 3-D, projected on the three planes of the world
(xy seen from above, xz and yz from the side), and the frame's position error [mm] against
time on a log axis, with ``t_settle`` and the window's RMSE and maximum. Where the error is
far below the path's size, the reached path is drawn with its deviation from the desired
point magnified by a round factor, said in the legend, so that it can be seen at all.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ..errors import InvalidInputError
from ..results.task_metrics import TaskTarget, frame_errors, frame_path, task_metrics
from .conditions import run_conditions, wrapped
from .panels import fonts, legend_below
from .save import DEFAULT_DPI, save_figure

__all__ = ["MAGNIFIED_SHARE", "plot_task_path", "task_path_figure"]

DESIRED_COLOR = "#2b9348"
REACHED_COLOR = "#e8590c"
#: The reached path's largest deviation is magnified to at most this share of the path's
#: extent (by a factor 1, 2 or 5 times a power of ten), or left at 1 when already visible.
MAGNIFIED_SHARE = 0.08


def _magnification(deviation: float, extent: float) -> float:
    """A round factor ``{1, 2, 5}·10^k`` ≥ 1 bringing ``deviation`` to ≤ the share of ``extent``."""
    if not (deviation > 0 and extent > 0) or deviation >= MAGNIFIED_SHARE * extent:
        return 1.0
    raw = MAGNIFIED_SHARE * extent / deviation
    power = 10.0 ** math.floor(math.log10(raw))
    return float(max(f * power for f in (1.0, 2.0, 5.0) if f * power <= raw))


def task_path_figure(
    result: Any, reference: TaskTarget, robot: Any = None, title: str = ""
) -> Figure:
    """3-D desired vs reached path, its three projections and the position error (not written).

    Parameters
    ----------
    result : TrackingResult
        A run of ``reference`` (its ``t`` ``(K,)`` [s] and ``q`` ``(K, n)``).
    reference : TaskReference
        The task reference the run tracked: its frame and desired poses.
    robot : Robot, optional
        The robot it ran on (default: loaded again from the result's info).
    title : str
        First line of the title (default: what the figure shows); the run's conditions
        follow it.
    """
    if robot is None:
        robot = result.load_robot()
    t = np.asarray(result.t, dtype=float)
    q = np.asarray(result.q, dtype=float)
    if t.ndim != 1 or q.shape != (t.size, robot.n):
        raise InvalidInputError(
            f"result must have t (K,) and q (K, {robot.n}), got {t.shape} and {q.shape}"
        )
    desired, _ = reference.target(t)
    reached = frame_path(robot, q, reference.frame)
    position, _ = frame_errors(robot, t, q, reference)
    settle = float(result.t_settle)
    metrics = task_metrics(result, reference, robot)
    extent = float(np.max(np.ptp(desired, axis=0))) if t.size > 1 else 0.0
    late = t >= settle
    deviation = float(np.nanmax(position[late])) if late.any() else float(np.nanmax(position))
    gain = _magnification(deviation, extent)
    shown = desired + gain * (reached - desired)
    label = "reached" + (f" (deviation ×{gain:g})" if gain > 1 else "")
    with fonts():
        fig = Figure(figsize=(13.5, 8.0), layout="constrained")
        grid = fig.add_gridspec(2, 4)
        ax3 = fig.add_subplot(grid[:, :2], projection="3d")
        ax3.plot(*desired.T, color=DESIRED_COLOR, lw=2.0)
        ax3.plot(*shown.T, color=REACHED_COLOR, lw=1.0, ls="--")
        ax3.scatter(*desired[0], color=DESIRED_COLOR, s=25, marker="o")
        ax3.set_xlabel("x [m]")
        ax3.set_ylabel("y [m]")
        ax3.set_zlabel("z [m]")
        ax3.set_title(f"frame {reference.frame!r} in the world (start: dot)")
        lo, hi = (
            np.nanmin(np.vstack([desired, shown]), 0),
            np.nanmax(np.vstack([desired, shown]), 0),
        )
        half = 0.55 * float(np.max(hi - lo)) or 0.05
        for setter, mid in zip(
            (ax3.set_xlim, ax3.set_ylim, ax3.set_zlim), 0.5 * (lo + hi), strict=True
        ):
            setter(mid - half, mid + half)  # equal scales on the three axes
        for (i, j, name), cell in zip(
            ((0, 1, "xy (from above)"), (0, 2, "xz (from the side)"), (1, 2, "yz (from the side)")),
            (grid[0, 2], grid[0, 3], grid[1, 2]),
            strict=True,
        ):
            ax = fig.add_subplot(cell)
            ax.plot(desired[:, i], desired[:, j], color=DESIRED_COLOR, lw=2.0)
            ax.plot(shown[:, i], shown[:, j], color=REACHED_COLOR, lw=1.0, ls="--")
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_xlabel(f"{'xyz'[i]} [m]")
            ax.set_ylabel(f"{'xyz'[j]} [m]")
            ax.set_title(name)
            ax.grid(alpha=0.3)
        ax = fig.add_subplot(grid[1, 3])
        mm = 1e3 * position
        positive = mm[np.isfinite(mm) & (mm > 0)]
        ax.semilogy(t, np.where(mm > 0, mm, np.nan), color=REACHED_COLOR, lw=1.0)
        if positive.size:
            ax.set_ylim(max(float(positive.min()), float(positive.max()) * 1e-6) * 0.8,
                        float(positive.max()) * 1.5)  # fmt: skip
        ax.axvline(settle, color="0.4", ls=":", lw=1.0)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("position error [mm]")
        ax.set_title(
            f"after {settle:g} s: RMSE {metrics['position_rmse_mm']:.3g} mm, "
            f"max {metrics['position_max_mm']:.3g} mm"
        )
        ax.grid(alpha=0.3, which="both")
        legend_below(
            fig,
            [
                Line2D([], [], color=DESIRED_COLOR, lw=2.0, label="desired path"),
                Line2D([], [], color=REACHED_COLOR, lw=1.0, ls="--", label=label),
                Line2D([], [], color="0.4", ls=":", label=f"t_settle = {settle:g} s"),
            ],
        )
        head = title or (
            f"Task-space path of {reference.frame!r}: desired and reached, position error"
        )
        fig.suptitle(wrapped(head, run_conditions(result.info)))
    return fig


def plot_task_path(
    result: Any,
    reference: TaskTarget,
    path: str | os.PathLike[str],
    robot: Any = None,
    title: str = "",
    *,
    dpi: float = DEFAULT_DPI,
) -> Path:
    """:func:`task_path_figure`, written to ``path`` (``.png``, ``.pdf`` or ``.svg``).

    Returns
    -------
    Path
        The file written.
    """
    return save_figure(task_path_figure(result, reference, robot, title), path, dpi=dpi)
