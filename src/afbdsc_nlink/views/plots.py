"""Figures of closed-loop results (matplotlib's object API: no backend is set, no window opens).

:func:`result_figure` is what ``TrackingResult.plot`` returns; :func:`plot_tracking` writes
the same panels, three rows per joint, to a file.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.figure import Figure

from ..errors import InvalidInputError
from ..results.tables import conditions, joint_labels
from .save import save_figure

if TYPE_CHECKING:  # only for annotations: results imports this module lazily (result.plot)
    from ..results import TrackingResult

__all__ = ["KINDS", "moving_average", "plot_errors", "plot_tracking", "result_figure", "subplots"]

#: The kinds of :func:`result_figure`.
KINDS = ("tracking", "error", "torque")
#: Window of the torque's moving average [s].
TORQUE_WINDOW = 0.05
#: The error axis spans at most this many decades below the largest |e|.
ERROR_DECADES = 6.0


def subplots(
    rows: int, cols: int, figsize: tuple[float, float], **kwargs: Any
) -> tuple[Figure, np.ndarray]:
    """A figure and its axes, without pyplot: no backend is selected and no window opens."""
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(rows, cols, **kwargs)  # type: ignore[call-overload, no-any-return]


def _joint_labels(result: TrackingResult) -> list[str]:
    return joint_labels(result)


def _save(fig: Figure, path: str | os.PathLike[str], title: str) -> Path:
    """Title, lay out and write as PNG (creating the folder)."""
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return save_figure(fig, path, dpi=110)


def moving_average(t: np.ndarray, x: np.ndarray, window: float) -> tuple[np.ndarray, np.ndarray]:
    """Centred moving average of ``x`` ``(K,)`` over ``window`` [s] of the samples ``t`` [s].

    Returns the times and averages of the full windows (``K − w + 1`` of each, ``w`` the
    window in samples); the samples themselves if ``w`` is 1 or longer than the log.
    """
    if t.size < 2:
        return t, x
    w = int(round(window / float(np.median(np.diff(t)))))
    if w <= 1 or w > t.size:
        return t, x
    c = np.concatenate(([0.0], np.cumsum(x, dtype=float)))
    return 0.5 * (t[w - 1 :] + t[: t.size - w + 1]), (c[w:] - c[:-w]) / w


def _draw_tracking(ax: Any, result: TrackingResult, i: int) -> None:
    ax.plot(result.t, result.q_d[:, i], "r--", lw=1.2, label="q_d")
    ax.plot(result.t, result.q[:, i], "b-", lw=0.9, label="q")
    ax.set_ylabel("position [rad]")


def _draw_error(ax: Any, result: TrackingResult, i: int) -> None:
    """|e| on a log axis, its lower limit clipped: e(0) = 0 does not drag it to 1e-12."""
    err = np.abs(result.e[:, i])
    positive = err[err > 0]
    ax.plot(result.t, np.where(err > 0, err, np.nan), "k-", lw=0.8)
    ax.set_yscale("log")
    if positive.size:
        top = float(positive.max())
        floor = max(float(np.quantile(positive, 0.01)), top * 10.0**-ERROR_DECADES)
        ax.set_ylim(floor / 2.0, top * 2.0)
    settle = float(result.info.get("t_settle", 1.0))
    if result.t.size and result.t[0] < settle < result.t[-1]:
        ax.axvline(settle, color="0.5", lw=0.8, ls=":")
    ax.set_ylabel("|e| [rad]")


def _draw_torque(ax: Any, result: TrackingResult, i: int) -> None:
    """The raw τ thin and light (it chatters at the sampling rate), its moving average bold."""
    ax.plot(result.t, result.tau[:, i], "-", color="tab:green", lw=0.4, alpha=0.35, label="τ")
    t_avg, avg = moving_average(result.t, result.tau[:, i], TORQUE_WINDOW)
    ax.plot(t_avg, avg, "-", color="darkgreen", lw=1.2,
            label=f"τ, {TORQUE_WINDOW * 1e3:g} ms mean", gid="torque_mean")  # fmt: skip
    ax.set_ylabel("torque τ [N·m]")


_DRAW = {"tracking": _draw_tracking, "error": _draw_error, "torque": _draw_torque}


def _joints(result: TrackingResult, joints: Sequence[int | str] | None) -> list[int]:
    """The indices of ``joints`` (indices or names; None: every joint)."""
    labels = _joint_labels(result)
    if joints is None:
        return list(range(result.n))
    if isinstance(joints, (str, int)):
        joints = [joints]
    out = []
    for j in joints:
        if isinstance(j, str):
            if j not in labels:
                raise InvalidInputError(f"joints: no joint {j!r}; the joints are {labels}")
            out.append(labels.index(j))
        elif isinstance(j, (int, np.integer)) and not isinstance(j, bool) and 0 <= j < result.n:
            out.append(int(j))
        else:
            raise InvalidInputError(
                f"joints: {j!r} is neither a joint name nor an index 0..{result.n - 1}"
            )
    if not out:
        raise InvalidInputError("joints: name at least one joint")
    return out


def grid(count: int) -> tuple[int, int]:
    """``(rows, cols)`` of ``count`` panels: at most 4 columns (3 for 5 or 6 panels)."""
    cols = 3 if count in (5, 6) else min(count, 4)
    return -(-count // cols), cols


def _title(result: TrackingResult, what: str) -> str:
    """``robot: what, controller (the plant's conditions)``."""
    info = result.info
    controller = info.get("label") or info.get("controller", "?")
    return f"{info.get('robot', 'robot')}: {what}, {controller} ({conditions(info)})"


def result_figure(
    result: TrackingResult, kind: str = "tracking", joints: Sequence[int | str] | None = None
) -> Figure:
    """One panel per joint against t [s]; see :meth:`TrackingResult.plot`."""
    if kind not in _DRAW:
        raise InvalidInputError(f"kind must be one of {list(KINDS)}, got {kind!r}")
    chosen = _joints(result, joints)
    labels = _joint_labels(result)
    rows, cols = grid(len(chosen))
    fig, axes = subplots(rows, cols, figsize=(3.6 * cols + 0.4, 2.5 * rows + 0.8), squeeze=False)
    for ax, i in zip(axes.flat, chosen, strict=False):
        _DRAW[kind](ax, result, i)
        ax.set_title(labels[i], fontsize=9)
        ax.set_xlabel("t [s]")
        ax.grid(True, which="both", alpha=0.3)
    for ax in list(axes.flat)[len(chosen) :]:
        ax.set_visible(False)
    if kind != "error":
        axes.flat[0].legend(loc="upper right", fontsize=7)
    what = {"tracking": "q and q_d", "error": "tracking error |e|", "torque": "torque τ"}[kind]
    fig.suptitle(_title(result, what), fontsize=10)
    fig.tight_layout()
    return fig


def plot_tracking(result: TrackingResult, path: str | os.PathLike[str], title: str = "") -> Path:
    """Per joint: q and q_d [rad], |e| [rad] and τ [N·m] against t [s], written to ``path``.

    The panels of :func:`result_figure`'s three kinds, one column per joint.
    """
    n = result.n
    labels = _joint_labels(result)
    fig, axes = subplots(3, n, figsize=(3.2 * n + 1.0, 7.5), squeeze=False, sharex=True)
    for i in range(n):
        for row, kind in enumerate(KINDS):
            _DRAW[kind](axes[row, i], result, i)
            axes[row, i].grid(True, which="both", alpha=0.3)
            if i:
                axes[row, i].set_ylabel("")
        axes[0, i].set_title(labels[i], fontsize=9)
        axes[2, i].set_xlabel("t [s]")
    axes[0, 0].legend(loc="upper right", fontsize=8)
    return _save(fig, path, title)


def plot_errors(
    results: Mapping[str, TrackingResult], path: str | os.PathLike[str], title: str = ""
) -> Path:
    """Tracking error per joint [rad], one line per labelled result (log scale of |e|)."""
    first = next(iter(results.values()))
    n = first.n
    labels = _joint_labels(first)
    cols = min(n, 4)
    rows = int(np.ceil(n / cols))
    fig, axes = subplots(rows, cols, figsize=(3.6 * cols, 2.8 * rows), squeeze=False)
    for i in range(n):
        ax = axes.flat[i]
        for name, res in results.items():
            ax.semilogy(res.t, np.abs(res.e[:, i]) + 1e-12, lw=0.8, label=name)
        ax.set_title(labels[i], fontsize=9)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("|e| [rad]")
        ax.grid(True, which="both", alpha=0.3)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=7)
    return _save(fig, path, title)
