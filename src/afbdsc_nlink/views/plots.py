"""Figures of closed-loop results (matplotlib's object API: no backend is set, no window opens).

:func:`result_figure` is what ``TrackingResult.plot`` returns; :func:`plot_tracking` writes
the three kinds of panels of a run to a file, :func:`plot_errors` the errors of several runs
overlaid. Every title carries the run's conditions (:mod:`~afbdsc_nlink.views.conditions`);
every legend is below the axes; ``|e|`` is on a log axis floored at a value the data gives
(:func:`~afbdsc_nlink.views.panels.error_floor`, said in the axis label); the torque is a
band, its min/max and mean over 50 ms (:func:`~afbdsc_nlink.views.panels.torque_band`).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from ..errors import InvalidInputError
from ..results.tables import joint_labels
from .conditions import controller_conditions, run_conditions, wrapped
from .panels import (
    TORQUE_WINDOW,
    error_floor,
    fonts,
    grid,
    legend_below,
    log_error,
    subplots,
    torque_band,
)
from .save import DEFAULT_DPI, save_figure

if TYPE_CHECKING:  # only for annotations: results imports this module lazily (result.plot)
    from ..results import TrackingResult

__all__ = [
    "KINDS", "errors_figure", "grid", "plot_errors", "plot_tracking", "result_figure", "subplots",
    "tracking_figure",
]  # fmt: skip

#: The kinds of :func:`result_figure`.
KINDS = ("tracking", "error", "torque", "torque_rate")
#: The kinds of the written tracking figure (:func:`tracking_figure`), one row or column each.
_WRITTEN = ("tracking", "error", "torque")
_WHAT = {"tracking": "q and q_d", "error": "tracking error |e|", "torque": "torque τ",
         "torque_rate": "torque rate |dτ/dt|"}  # fmt: skip
_HEADS = {
    "tracking": "Position q and reference q_d per joint",
    "error": "Tracking error |e| per joint",
    "torque": "Torque τ per joint",
    "torque_rate": "Torque rate |dτ/dt| per joint",
}


def _settle(result: TrackingResult) -> float:
    return result.t_settle


def _draw_tracking(ax: Any, result: TrackingResult, i: int) -> None:
    ax.plot(result.t, result.q[:, i], "b-", lw=1.4, label="q")
    ax.plot(result.t, result.q_d[:, i], "r--", lw=1.0, label="q_d")  # on top: q hides nothing
    ax.set_ylabel("position [rad]")


def _draw_error(ax: Any, result: TrackingResult, i: int) -> None:
    """|e| on a log axis floored by :func:`error_floor`; e = 0 samples are not drawn."""
    err = np.abs(result.e[:, i])
    settle = _settle(result)
    ax.plot(result.t, np.where(err > 0, err, np.nan), "k-", lw=0.8, label="|e|")
    top = float(np.nanmax(err)) if err.size and np.any(err > 0) else None
    log_error(ax, error_floor(result.t, err, settle), top)
    if result.q_measured is not None:  # what the controller saw: a delay hides the error
        seen = np.abs(result.q_measured[:, i] - result.q_d[:, i])
        ax.plot(result.t, np.where(seen > 0, seen, np.nan), color="tab:blue", lw=0.6, alpha=0.7)
    if result.t.size and result.t[0] < settle < result.t[-1]:
        ax.axvline(settle, color="0.5", lw=0.8, ls=":", label=f"t_settle = {settle:g} s")


def _rates(result: TrackingResult, tau: np.ndarray) -> np.ndarray:
    """``|τ_{k+1} − τ_k| / (t_{k+1} − t_k)`` ``(K − 1, n)`` [N·m/s] between logged samples."""
    return np.abs(np.diff(tau, axis=0)) / np.diff(result.t)[:, None]


def _draw_torque_rate(ax: Any, result: TrackingResult, i: int) -> None:
    """The commanded torque's rate (and, after an actuation, the applied one's), log axis."""
    if result.t.size < 2:
        return
    mid = 0.5 * (result.t[1:] + result.t[:-1])
    commanded = result.tau if result.tau_commanded is None else result.tau_commanded
    rate = _rates(result, commanded)[:, i]
    ax.plot(mid, np.where(rate > 0, rate, np.nan), color="tab:purple", lw=0.6)
    if result.tau_commanded is not None:
        applied = _rates(result, result.tau)[:, i]
        ax.plot(mid, np.where(applied > 0, applied, np.nan), color="tab:green", lw=0.8)
    limit = result.info.get("torque_rate_limit")
    if limit is not None:
        ax.axhline(float(limit[i]), color="k", ls="--", lw=0.8)
    ax.set_yscale("log")
    ax.set_ylabel("|dτ/dt| [N·m/s]")


def _draw_torque(ax: Any, result: TrackingResult, i: int) -> None:
    torque_band(ax, result.t, result.tau[:, i], "tab:green")
    ax.set_ylabel("torque τ [N·m]")


_DRAW = {
    "tracking": _draw_tracking,
    "error": _draw_error,
    "torque": _draw_torque,
    "torque_rate": _draw_torque_rate,
}


def _handles(kind: str, result: TrackingResult) -> list[Any]:
    """The legend of a kind's panels (drawn once, below the grid)."""
    ms = f"{TORQUE_WINDOW * 1e3:g} ms"
    settle = _settle(result)
    handles: dict[str, list[Any]] = {
        "tracking": [Line2D([], [], color="b", lw=1.4, label="q"),
                     Line2D([], [], color="r", ls="--", lw=1.0, label="q_d")],
        "error": [Line2D([], [], color="k", lw=0.8, label="|e| (e = 0 samples not drawn)"),
                  Line2D([], [], color="0.5", ls=":", lw=0.8,
                         label=f"t_settle = {settle:g} s (metrics window from here)")],
        "torque": [Patch(color="tab:green", alpha=0.25, label=f"τ: min–max per {ms}"),
                   Line2D([], [], color="tab:green", lw=1.3, label=f"τ: mean per {ms}")],
        "torque_rate": [Line2D([], [], color="tab:purple", lw=0.6,
                               label="commanded τ (what the controller asked)")],
    }  # fmt: skip
    if result.q_measured is not None:
        handles["error"].insert(1, Line2D([], [], color="tab:blue", lw=0.6,
                                          label="|q̃ − q_d|: what the controller saw"))  # fmt: skip
    if result.tau_commanded is not None:
        handles["torque_rate"].append(
            Line2D([], [], color="tab:green", lw=0.8, label="applied τ (after the actuation)")
        )
    if result.info.get("torque_rate_limit") is not None:
        handles["torque_rate"].append(
            Line2D([], [], color="k", ls="--", lw=0.8, label="the arm's torque-rate limit")
        )
    return handles[kind]


def _joints(result: TrackingResult, joints: Sequence[int | str] | None) -> list[int]:
    """The indices of ``joints`` (indices or names; None: every joint)."""
    labels = joint_labels(result)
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


def _entry(name: str, info: Mapping[str, Any]) -> str:
    """A legend entry: the run's label, its controller and the gains changed."""
    described = controller_conditions(info)
    return described if described.startswith(f"{name} (") else f"{name}: {described}"


def run_title(result: TrackingResult, what: str) -> str:
    """``what`` on the first line, the run's conditions (wrapped) below."""
    return wrapped(what, run_conditions(result.info))


def result_figure(
    result: TrackingResult, kind: str = "tracking", joints: Sequence[int | str] | None = None
) -> Figure:
    """One panel per joint against t [s] in a grid of up to 4 columns; see ``TrackingResult.plot``.

    The title is ``what`` and the run's conditions (robot, plant, controller and the gains
    that differ from the defaults, torque limit); the legend is below the grid.
    """
    if kind not in _DRAW:
        raise InvalidInputError(f"kind must be one of {list(KINDS)}, got {kind!r}")
    chosen = _joints(result, joints)
    labels = joint_labels(result)
    rows, cols = grid(len(chosen))
    with fonts():
        fig, axes = subplots(rows, cols, figsize=(3.8 * cols + 0.4, 2.6 * rows + 1.6),
                             squeeze=False)  # fmt: skip
        for ax, i in zip(axes.flat, chosen, strict=False):
            _DRAW[kind](ax, result, i)
            ax.set_title(labels[i])
            ax.set_xlabel("t [s]")
            ax.grid(True, which="both", alpha=0.3)
        for ax in list(axes.flat)[len(chosen) :]:
            ax.set_visible(False)
        legend_below(fig, _handles(kind, result))
        fig.suptitle(run_title(result, _HEADS[kind]))
    return fig


def plot_tracking(
    result: TrackingResult,
    path: str | os.PathLike[str],
    title: str = "",
    *,
    dpi: float = DEFAULT_DPI,
) -> Path:
    """:func:`tracking_figure`, written to ``path`` (its folder created).

    Parameters
    ----------
    result : TrackingResult
    path : path
        The file; its suffix is the format (``.png``, ``.pdf`` or ``.svg``).
    title : str
        First line of the title (default: what the panels show); the run's conditions
        follow it.
    dpi : float
        Resolution [dots per inch] (default 150).

    Returns
    -------
    Path
        The file written.
    """
    return save_figure(tracking_figure(result, title), path, dpi=dpi)


def tracking_figure(result: TrackingResult, title: str = "") -> Figure:
    """Per joint: q and q_d [rad], |e| [rad] and τ [N·m] against t [s] (nothing written).

    Up to 3 joints: a row per kind, a column per joint; beyond, a row per joint (a column
    per kind), so that seven joints are seven readable rows. ``title`` is the first line
    of the title; the run's conditions follow it.
    """
    n = result.n
    labels = joint_labels(result)
    by_joint = n > 3
    rows, cols = (n, 3) if by_joint else (3, n)
    with fonts():
        size = (12.5, 2.2 * n + 1.8) if by_joint else (3.9 * n + 0.8, 8.6)
        fig, axes = subplots(rows, cols, figsize=size, squeeze=False, sharex=True)
        for i in range(n):
            for k, kind in enumerate(_WRITTEN):
                ax = axes[i, k] if by_joint else axes[k, i]
                _DRAW[kind](ax, result, i)
                ax.grid(True, which="both", alpha=0.3)
                if by_joint:
                    ax.set_title(f"{labels[i]}: {_WHAT[kind]}")
                elif k == 0:
                    ax.set_title(labels[i])
        for ax in axes[-1, :]:
            ax.set_xlabel("t [s]")
        handles = [h for kind in _WRITTEN for h in _handles(kind, result)]
        legend_below(fig, handles, ncol=3)
        head = title or "q and q_d, tracking error |e| and torque τ per joint"
        fig.suptitle(run_title(result, head))
    return fig


def plot_errors(
    results: Mapping[str, TrackingResult],
    path: str | os.PathLike[str],
    title: str = "",
    *,
    dpi: float = DEFAULT_DPI,
) -> Path:
    """:func:`errors_figure`, written to ``path`` (its folder created).

    Parameters
    ----------
    results : mapping label -> TrackingResult
        Runs of one robot.
    path : path
        The file; its suffix is the format (``.png``, ``.pdf`` or ``.svg``).
    title : str
        First line of the title (default: ``"Tracking error |e| per joint"``).
    dpi : float
        Resolution [dots per inch] (default 150).

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    InvalidInputError
        ``results`` is empty.
    """
    return save_figure(errors_figure(results, title), path, dpi=dpi)


def errors_figure(results: Mapping[str, TrackingResult], title: str = "") -> Figure:
    """Tracking error |e| [rad] per joint (log axis), one line per labelled result.

    One panel per joint in a grid of up to 4 columns; the log axis is floored at half the
    1st percentile of the positive |e| after ``t_settle`` over every result (the floor is in
    the axis label; e = 0 samples are not drawn). The legend, below, names each result's
    controller and the gains that differ from the defaults; the title, the plant's
    conditions (those of the first result).
    """
    if not results:
        raise InvalidInputError("plot_errors: give at least one result")
    first = next(iter(results.values()))
    n = first.n
    labels = joint_labels(first)
    rows, cols = grid(n)
    colours = [f"C{k}" for k in range(len(results))]
    with fonts():
        fig, axes = subplots(rows, cols, figsize=(3.8 * cols + 0.4, 2.7 * rows + 1.8),
                             squeeze=False)  # fmt: skip
        for i in range(n):
            ax = axes.flat[i]
            floors, tops = [], []
            for colour, res in zip(colours, results.values(), strict=True):
                err = np.abs(res.e[:, i])
                ax.plot(res.t, np.where(err > 0, err, np.nan), lw=0.8, color=colour)
                floor = error_floor(res.t, err, _settle(res))
                if floor is not None:
                    floors.append(floor)
                    tops.append(float(np.nanmax(err)))
            log_error(ax, min(floors, default=None), max(tops, default=None))
            ax.set_title(labels[i])
            ax.set_xlabel("t [s]")
            ax.grid(True, which="both", alpha=0.3)
        for ax in list(axes.flat)[n:]:
            ax.set_visible(False)
        handles = [
            Line2D([], [], color=colour, lw=1.4, label=_entry(name, res.info))
            for colour, (name, res) in zip(colours, results.items(), strict=True)
        ]
        legend_below(fig, handles, ncol=min(len(handles), 2))
        head = title or "Tracking error |e| per joint"
        fig.suptitle(wrapped(head, run_conditions(first.info, controller=False)))
    return fig
