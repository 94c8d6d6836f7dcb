"""Figures of closed-loop results (matplotlib's object API: no backend is set, no window opens)."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ..results import TrackingResult
from .save import save_figure

__all__ = ["plot_errors", "plot_tracking", "subplots"]


def subplots(
    rows: int, cols: int, figsize: tuple[float, float], **kwargs: Any
) -> tuple[Figure, np.ndarray]:
    """A figure and its axes, without pyplot: no backend is selected and no window opens."""
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(rows, cols, **kwargs)  # type: ignore[call-overload, no-any-return]


def _joint_labels(result: TrackingResult) -> list[str]:
    names = result.info.get("joint_names") or []
    return list(names) if len(names) == result.n else [f"joint {i + 1}" for i in range(result.n)]


def _save(fig: Figure, path: str | os.PathLike[str], title: str) -> Path:
    """Title, lay out and write as PNG (creating the folder)."""
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return save_figure(fig, path, dpi=110)


def plot_tracking(result: TrackingResult, path: str | os.PathLike[str], title: str = "") -> Path:
    """Per joint: q and q_d [rad], the error e [rad] and the torque τ [N·m] against t [s]."""
    n = result.n
    labels = _joint_labels(result)
    fig, axes = subplots(3, n, figsize=(3.2 * n + 1.0, 7.5), squeeze=False, sharex=True)
    for i in range(n):
        ax = axes[0, i]
        ax.plot(result.t, result.q_d[:, i], "r--", lw=1.2, label="q_d")
        ax.plot(result.t, result.q[:, i], "b-", lw=0.9, label="q")
        ax.set_title(labels[i], fontsize=9)
        axes[1, i].plot(result.t, result.e[:, i], "k-", lw=0.8)
        axes[2, i].plot(result.t, result.tau[:, i], "g-", lw=0.5)
        axes[2, i].set_xlabel("t [s]")
    axes[0, 0].set_ylabel("position [rad]")
    axes[1, 0].set_ylabel("error e [rad]")
    axes[2, 0].set_ylabel("torque τ [N·m]")
    axes[0, 0].legend(loc="upper right", fontsize=8)
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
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
