"""The figure of a sensing and actuation comparison: the true error beside the torque rate.

:func:`plot_signal_comparison` draws, for each condition (clean, each effect alone, all
together) and each controller, two bars: the largest true ``|e|`` over the metrics window
[rad], and the largest rate of the *commanded* torque [N·m/s] with the interface's limit as a
dashed line. Both axes are logarithmic: the effects move them by decades. A diverged run's
bars are hatched: its rate is the largest before it stopped, its error (NaN when it stopped
before the window) a bar to the top of the panel.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from .conditions import wrapped
from .panels import fonts, legend_below, subplots
from .save import save_figure

__all__ = ["plot_signal_comparison"]

#: The columns the table needs.
COLUMNS = ("condition", "controller", "max_abs_error", "max_tau_rate", "diverged")


def plot_signal_comparison(
    table: Any,
    path: str | os.PathLike[str] | None = None,
    *,
    title: str,
    rate_limit: float | None = None,
    conditions: Sequence[str] | None = None,
) -> Figure | Path:
    """Bars of the true error and the commanded torque rate, per condition and controller.

    Parameters
    ----------
    table : pandas.DataFrame
        One row per (condition, controller): :data:`COLUMNS` (``max_abs_error`` [rad] and
        ``max_tau_rate`` [N·m/s] as their worst joint's).
    path : path, optional
        Where to write it (:func:`~afbdsc_nlink.views.save.save_figure`); None: return it.
    title : str
        The suptitle: what is drawn, then the conditions (robot, plant, torque limit).
    rate_limit : float, optional
        The interface's torque-rate limit [N·m/s], drawn as a dashed line.
    conditions : sequence of str, optional
        The conditions in drawing order (default: the table's order).
    """
    conds = list(dict.fromkeys(table["condition"])) if conditions is None else list(conditions)
    ctrls = list(dict.fromkeys(table["controller"]))
    width = 0.8 / max(len(ctrls), 1)
    x = np.arange(len(conds))
    with fonts():
        fig, axes = subplots(2, 1, (11.0, 7.0), sharex=True)
        colours = [f"C{i}" for i in range(len(ctrls))]
        for ax, column, label in (
            (axes[0], "max_abs_error", "max true |e| after t_settle [rad]"),
            (axes[1], "max_tau_rate", "max commanded |dτ/dt| [N·m/s]"),
        ):
            values = np.array([[_cell(table, c, k, column) for c in conds] for k in ctrls])
            finite = values[np.isfinite(values) & (values > 0)]
            top = float(finite.max()) * 3 if finite.size else 1.0
            bottom = float(finite.min()) / 3 if finite.size else 0.1
            for i, k in enumerate(ctrls):
                diverged = np.array([_cell(table, c, k, "diverged") for c in conds]) > 0
                heights = np.where(~np.isfinite(values[i]), top, values[i])
                bars = ax.bar(x + (i - (len(ctrls) - 1) / 2) * width, heights - bottom, width,
                              bottom=bottom, color=colours[i])  # fmt: skip
                for bar, gone in zip(bars, diverged, strict=True):
                    if gone:
                        bar.set_hatch("//")
                        bar.set_alpha(0.4)
            ax.set_yscale("log")
            ax.set_ylim(bottom, top)
            ax.set_ylabel(label)
            ax.grid(True, axis="y", which="major", alpha=0.3)
        handles: list[Any] = [Patch(color=colours[i], label=k) for i, k in enumerate(ctrls)]
        handles.append(Patch(facecolor="white", edgecolor="k", hatch="//", label="diverged"))
        if rate_limit is not None:
            line = axes[1].axhline(rate_limit, color="k", ls="--", lw=1.0)
            line.set_label(f"rate limit {rate_limit:g} N·m/s")
            handles.append(line)
        axes[1].set_xticks(x, conds, rotation=15, ha="right")
        legend_below(fig, handles, ncol=min(len(handles), 6))
        head, _, rest = title.partition("\n")
        fig.suptitle(wrapped(head, *rest.split("\n")) if rest else head)
    if path is None:
        return fig
    return save_figure(fig, path)


def _cell(table: Any, condition: str, controller: str, column: str) -> float:
    rows = table[(table["condition"] == condition) & (table["controller"] == controller)]
    return float(rows[column].iloc[0]) if len(rows) else float("nan")
