"""Pieces every figure of the view layer shares: the figure, its grid, fonts, legend, axes.

* :func:`subplots`: a figure and its axes without pyplot (no backend, no window), laid out
  by matplotlib's constrained engine, at the fonts of :data:`FONTS`.
* :func:`grid`: rows and columns of ``count`` panels (at most 4 columns: seven joints are
  two rows, never one squeezed row).
* :func:`legend_below`: one legend for the figure, outside every axes.
* :func:`error_floor` and :func:`log_error`: a log axis of ``|e|`` floored at a value the
  data gives (e(0) = 0 and the zero crossings of a sine error do not drag it down).
* :func:`torque_band`: a chattering torque as its min/max envelope and its mean over short
  windows, never a solid block of lines.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Any

import numpy as np
from matplotlib import rc_context
from matplotlib.figure import Figure

__all__ = [
    "FONTS",
    "TORQUE_WINDOW",
    "error_floor",
    "fonts",
    "grid",
    "legend_below",
    "log_error",
    "subplots",
    "torque_band",
    "window_stats",
]

#: Font sizes [pt] at the saved size (readable at 100 % in a report).
FONTS: dict[Any, Any] = {
    "font.size": 10.0,
    "axes.titlesize": 10.0,
    "axes.labelsize": 10.0,
    "xtick.labelsize": 9.0,
    "ytick.labelsize": 9.0,
    "legend.fontsize": 9.0,
    "figure.titlesize": 11.0,
}
#: Window of a torque band [s]: min, max and mean over each 50 ms.
TORQUE_WINDOW = 0.05
#: The error floor is this fraction of the 1st percentile of |e| > 0 after ``t_settle``...
FLOOR_FRACTION = 0.5
#: ... and never more than this many decades below the largest |e|.
ERROR_DECADES = 6.0


@contextmanager
def fonts() -> Iterator[None]:
    """The fonts of :data:`FONTS` for the figures made inside (a text keeps its size)."""
    with rc_context(FONTS):
        yield


def subplots(
    rows: int, cols: int, figsize: tuple[float, float], **kwargs: Any
) -> tuple[Figure, np.ndarray]:
    """A figure and its axes, without pyplot, laid out by the constrained engine.

    ``kwargs`` go to :meth:`Figure.subplots` (``squeeze``, ``sharex``, ...).
    """
    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.subplots(rows, cols, **kwargs)  # type: ignore[call-overload, no-any-return]


def grid(count: int) -> tuple[int, int]:
    """``(rows, cols)`` of ``count`` panels: at most 4 columns (3 for 5, 6 or 9 panels)."""
    cols = 3 if count in (5, 6, 9) else min(count, 4)
    return -(-count // cols), cols


def legend_below(fig: Figure, handles: Sequence[Any], ncol: int | None = None) -> Any:
    """One legend for ``fig``, centred below every axes (never over the data)."""
    count = len(handles)
    columns = ncol if ncol is not None else min(count, 4)
    return fig.legend(handles=list(handles), loc="outside lower center", ncol=max(columns, 1))


def error_floor(t: np.ndarray, err: np.ndarray, t_settle: float) -> float | None:
    """The lower limit of a log ``|e|`` axis [rad], or None (no positive error).

    :data:`FLOOR_FRACTION` of the 1st percentile of the positive ``|e|`` after ``t_settle``
    (of all the positive ``|e|`` if none is after it), and at most :data:`ERROR_DECADES`
    below the largest: an exact zero (e(0) = 0) or a zero crossing does not set it.
    ``err`` is ``(K,)`` or ``(K, m)`` (every column counts).
    """
    magnitude = np.abs(np.asarray(err, dtype=float))
    finite = np.isfinite(magnitude)
    if magnitude.ndim == 2:
        late = np.broadcast_to((np.asarray(t) >= t_settle)[:, None], magnitude.shape)
    else:
        late = np.asarray(t) >= t_settle
    positive = magnitude[finite & (magnitude > 0)]
    if positive.size == 0:
        return None
    settled = magnitude[finite & (magnitude > 0) & late]
    pool = settled if settled.size else positive
    floor = FLOOR_FRACTION * float(np.quantile(pool, 0.01))
    return max(floor, float(positive.max()) * 10.0**-ERROR_DECADES)


def log_error(ax: Any, floor: float | None, top: float | None, label: str = "|e| [rad]") -> None:
    """Make ``ax`` a log axis from ``floor`` to just above ``top``; the label says the floor."""
    ax.set_yscale("log")
    if floor is not None and top is not None and top > 0:
        ax.set_ylim(floor, 2.0 * max(top, 10.0 * floor))
        ax.set_ylabel(f"{label}, floor {floor:.1e}")
    else:
        ax.set_ylabel(label)


def window_stats(
    t: np.ndarray, x: np.ndarray, window: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """Per consecutive ``window`` [s] of samples of ``x`` ``(K,)``: centre, min, max, mean.

    None if a window holds fewer than 3 samples or the log fewer than 4 windows (the
    signal is then drawn as it is).
    """
    if t.size < 2:
        return None
    w = int(round(window / float(np.median(np.diff(t)))))
    count = t.size // w if w > 0 else 0
    if w < 3 or count < 4:
        return None
    used = count * w
    blocks = np.asarray(x[:used], dtype=float).reshape(count, w)
    times = np.asarray(t[:used], dtype=float).reshape(count, w)
    return times.mean(axis=1), blocks.min(axis=1), blocks.max(axis=1), blocks.mean(axis=1)


def torque_band(
    ax: Any, t: np.ndarray, tau: np.ndarray, colour: str, window: float = TORQUE_WINDOW,
    label: str | None = "τ",
) -> None:  # fmt: skip
    """``tau`` ``(K,)`` [N·m] as its min/max band and its mean over each ``window`` [s].

    The band (``gid="torque_band"``) shows how far the torque chatters, the mean line
    (``gid="torque_mean"``) what it does on average; a short log is drawn as it is.
    """
    stats = window_stats(t, tau, window)
    if stats is None:
        ax.plot(t, tau, "-", color=colour, lw=1.0, label=label, gid="torque_mean")
        return
    centre, low, high, mean = stats
    ms = f"{window * 1e3:g} ms"
    ax.fill_between(centre, low, high, color=colour, alpha=0.25, lw=0, gid="torque_band",
                    label=None if label is None else f"{label}: min–max per {ms}")  # fmt: skip
    ax.plot(centre, mean, "-", color=colour, lw=1.3, gid="torque_mean",
            label=None if label is None else f"{label}: mean per {ms}")  # fmt: skip
