"""Figures of a robustness study: the error distribution and a robustness curve per controller.

Both read a :class:`~afbdsc_nlink.study.Study`'s table (matplotlib's object API, no backend).
A diverged run is drawn at the top of the distribution (an infinite error) and counted in
the legend. Each curve's bin says how many plants it holds, and the axis says which other
fields vary inside every bin. A plant that no controller could hold, its ``required_effort``
(the torque a perfect controller needs along ``q_d``, :mod:`~afbdsc_nlink.sim.feasibility`) above
``feasible``, is drawn as a hollow marker: a failure there is the plant's, not the
controller's.

The robustness curve draws the error by default; ``metric="max_tau_rate"`` draws the
commanded torque's largest rate [N·m/s] instead, with the robot's torque-rate limit dashed
(Franka's 1000 N·m/s on a Panda): how often a real interface would have to distort it.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from .._validate import number
from ..errors import InvalidInputError
from ..model.robot import TORQUE_RATE_LIMITS
from ..sim.feasibility import FEASIBLE_EFFORT
from ..sim.uncertainty import DRAW_FIELDS
from .conditions import study_conditions, study_plant, varied_fields, wrapped
from .panels import fonts, subplots
from .save import DEFAULT_DPI, save_figure

__all__ = [
    "error_distribution_figure",
    "plot_error_distribution",
    "plot_robustness_curve",
    "robustness_curve_figure",
]

_COLOURS = {
    "afbdsc": "tab:blue",
    "bafc": "tab:orange",
    "computed_torque": "tab:green",
    "pd_gravity": "tab:red",
}
_UNITS = {name: unit for name, _, _, _, unit in DRAW_FIELDS}
#: Colours of the other labels (a controller's variants in a combined table), in order.
_OTHERS = ("tab:cyan", "tab:purple", "tab:brown", "tab:olive", "tab:pink", "tab:gray")


def _colours(controllers: list[str]) -> dict[str, str]:
    """One colour per controller label, the same for its dots, quantiles and steps."""
    out: dict[str, str] = {}
    spare = iter(c for c in _OTHERS)
    for name in controllers:
        out[name] = _COLOURS.get(name) or next(spare, "black")
    return out


#: The metrics a robustness curve draws: (axis label, unit).
CURVE_METRICS = {
    "max_abs_error": ("worst joint's max |e|", "rad"),
    "max_tau_rate": ("worst joint's max commanded |dτ/dt|", "N·m/s"),
}


def _errors(study: Any, controller: str, column: str | None = None) -> tuple[Any, np.ndarray]:
    rows = study.table[study.table["controller"] == controller]
    err = rows[column or study.error_column].to_numpy(dtype=float).copy()
    err[rows["diverged"].to_numpy(dtype=bool) | np.isnan(err)] = np.inf
    return rows, err


def _infeasible(rows: Any, feasible: float) -> np.ndarray:
    """Where a plant's required effort is above ``feasible`` (False where it is unknown)."""
    if "required_effort" not in rows:
        return np.zeros(len(rows), dtype=bool)
    return rows["required_effort"].to_numpy(dtype=float) > feasible  # NaN: False


def _infeasible_legend(ax: Any, count: int, feasible: float) -> None:
    """A legend entry for the hollow markers (drawn off the data, so it shows once)."""
    ax.plot([], [], "o", mfc="none", mec="0.3", ms=6,
            label=f"infeasible plant ({count}): required effort > {feasible:g}")  # fmt: skip


def plot_error_distribution(
    study: Any,
    path: str | os.PathLike[str],
    tolerance: float | None = None,
    feasible: float = FEASIBLE_EFFORT,
    *,
    dpi: float = DEFAULT_DPI,
) -> Path:
    """:func:`error_distribution_figure`, written to ``path`` (its folder created).

    The suffix of ``path`` is the format (``.png``, ``.pdf``, ``.svg``); ``dpi`` the
    resolution [dots per inch]. Returns the file written.
    """
    figure = error_distribution_figure(study, tolerance, feasible)
    return save_figure(figure, path, dpi=dpi)


def error_distribution_figure(
    study: Any, tolerance: float | None = None, feasible: float = FEASIBLE_EFFORT
) -> Figure:
    """The empirical distribution of the worst joint's max |e| after ``t_settle``, per controller.

    A cumulative curve per controller on a log axis: the height at an error is the fraction
    of plants whose error stays below it; the dashed line is ``tolerance``. An infeasible
    plant (``required_effort > feasible``) is a hollow marker on its step.
    """
    feasible = number("feasible", feasible, minimum=0.0, strict=False)
    with fonts():
        fig, axes = subplots(1, 1, figsize=(10.0, 5.6), squeeze=False)
        _distribution(axes[0, 0], study, tolerance, feasible)
        _legend_beside(axes[0, 0])
        fig.suptitle(_title(study, "Tracking error over the sampled plants"))
    return fig


def _distribution(ax: Any, study: Any, tolerance: float | None, feasible: float) -> None:
    """The cumulative curves of :func:`error_distribution_figure` on ``ax``."""
    finite_all = []
    infeasible_count = 0
    colours = _colours(list(study.info.get("controllers", [])))
    for controller in study.info.get("controllers", []):
        rows, err = _errors(study, controller)
        order = np.argsort(err, kind="stable")
        hard = _infeasible(rows, feasible)[order]
        infeasible_count = max(infeasible_count, int(hard.sum()))
        ranked = err[order]
        shown = np.isfinite(ranked)
        finite = ranked[shown]
        finite_all.append(finite)
        if finite.size == 0:
            continue
        frac = np.arange(1, finite.size + 1) / err.size
        diverged = int(np.sum(~np.isfinite(err)))
        label = controller + (f" ({diverged} diverged)" if diverged else "")
        colour = colours[controller]
        ax.step(finite, frac, where="post", label=label, color=colour)
        mark = hard[shown]
        if mark.any():
            ax.plot(finite[mark], frac[mark], "o", mfc="none", mec=colour, ms=6)
    if infeasible_count:
        _infeasible_legend(ax, infeasible_count, feasible)
    values = np.concatenate(finite_all) if finite_all else np.array([])
    positive = values[values > 0]
    if positive.size:
        ax.set_xscale("log")
        ax.set_xlim(0.5 * float(positive.min()), 2.0 * float(positive.max()))
    if tolerance is not None:
        ax.axvline(
            tolerance, color="k", linestyle="--", linewidth=1, label=f"tolerance {tolerance:g} rad"
        )
    ax.set_xlabel(f"worst joint's max |e| after {study.t_settle:g} s [rad] (log)")
    ax.set_ylabel(f"fraction of the {len(study.table) // max(1, len(finite_all))} plants")
    ax.set_ylim(0.0, 1.02)
    ax.grid(True, which="both", alpha=0.3)


def plot_robustness_curve(
    study: Any,
    path: str | os.PathLike[str],
    parameter: str | None = None,
    bins: int = 8,
    feasible: float = FEASIBLE_EFFORT,
    *,
    dpi: float = DEFAULT_DPI,
    metric: str = "max_abs_error",
) -> Path:
    """:func:`robustness_curve_figure`, written to ``path`` (its folder created).

    The suffix of ``path`` is the format (``.png``, ``.pdf``, ``.svg``); ``dpi`` the
    resolution [dots per inch]. Returns the file written.
    """
    figure = robustness_curve_figure(study, parameter, bins, feasible, metric=metric)
    return save_figure(figure, path, dpi=dpi)


def robustness_curve_figure(
    study: Any,
    parameter: str | None = None,
    bins: int = 8,
    feasible: float = FEASIBLE_EFFORT,
    *,
    metric: str = "max_abs_error",
) -> Figure:
    """Median and 95th percentile of max |e| against one swept parameter, per controller.

    ``metric``: ``"max_abs_error"`` (default) or ``"max_tau_rate"``, the commanded torque's
    largest rate [N·m/s] with the robot's rate limit dashed when one is known.

    The runs are binned by ``parameter`` (default: the first varied field); each point is
    the quantile of the runs in its bin (a diverged run is an infinite error), and above
    each bin is the number of plants it holds (``n = ...``). Behind the curves, every run is
    a small dot at its own value, hollow where its plant is infeasible
    (``required_effort > feasible``); a bin holding infeasible plants is shaded in
    proportion to their share. The axis label names the other fields the study varies
    (each drawn independently, so they vary inside every bin); the legend is beside the
    axes.
    """
    feasible = number("feasible", feasible, minimum=0.0, strict=False)
    if metric not in CURVE_METRICS:
        raise InvalidInputError(f"metric must be one of {list(CURVE_METRICS)}, got {metric!r}")
    if metric not in study.table.columns:
        raise InvalidInputError(
            f"the study has no column {metric!r} (a study saved before it was measured)"
        )
    column = None if metric == "max_abs_error" else metric
    varied = varied_fields(study.info)
    if parameter is None:
        if not varied:
            raise InvalidInputError("the study varies no parameter; there is no curve to draw")
        parameter = varied[0]
    if parameter not in study.table.columns:
        raise InvalidInputError(f"the study has no column {parameter!r}; varied: {varied}")
    values = study.table[parameter].to_numpy(dtype=float)
    lo, hi = float(np.min(values)), float(np.max(values))
    if not hi > lo:
        raise InvalidInputError(f"{parameter} does not vary in this study (all {lo:g})")
    edges = np.linspace(lo, hi, bins + 1)
    runs = []
    for controller in study.info.get("controllers", []):
        rows, err = _errors(study, controller, column)
        runs.append((controller, rows[parameter].to_numpy(dtype=float), err,
                     _infeasible(rows, feasible)))  # fmt: skip
    with fonts():
        fig, axes = subplots(1, 1, figsize=(10.5, 5.8), squeeze=False)
        ax = axes[0, 0]
        _curves(ax, runs, edges, _colours([r[0] for r in runs]), feasible)
        _bin_counts(ax, runs, edges)
        ax.set_yscale("log")
        pad = 0.02 * (edges[-1] - edges[0])  # the dots at the ends stay whole
        ax.set_xlim(edges[0] - pad, edges[-1] + pad)
        ax.set_xlabel(_parameter_label(study.info, parameter))
        what, unit = CURVE_METRICS[metric]
        window = f" after {study.t_settle:g} s" if column is None else ""
        ax.set_ylabel(f"{what}{window} [{unit}] (log)")
        limit = study.info.get("torque_rate_limit") or TORQUE_RATE_LIMITS.get(
            str(study.info.get("robot"))
        )
        if column is not None and limit is not None:
            rate = float(np.max(limit))
            ax.axhline(rate, color="k", ls="-.", lw=1.0, label=f"rate limit {rate:g} N·m/s")
        ax.grid(True, which="both", alpha=0.3)
        _legend_beside(axes[0, 0])
        head = "Robustness" if column is None else "Commanded torque rate"
        fig.suptitle(_title(study, f"{head} against {parameter}"))
    return fig


def _legend_beside(ax: Any) -> None:
    """The legend to the right of ``ax``, outside it (the layout makes room)."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)


def _bins(x: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """The bin of each ``x`` (the last bin holds its upper edge)."""
    return np.clip(np.searchsorted(edges, x, side="right") - 1, 0, edges.size - 2)


def _bin_counts(ax: Any, runs: list[Any], edges: np.ndarray) -> None:
    """``n = count`` above each bin: the plants in it (every controller sees the same)."""
    if not runs:
        return
    counts = np.bincount(_bins(runs[0][1], edges), minlength=edges.size - 1)
    centres = 0.5 * (edges[1:] + edges[:-1])
    for centre, count in zip(centres, counts, strict=True):
        ax.text(centre, 1.01, f"n = {count}", transform=ax.get_xaxis_transform(),
                ha="center", va="bottom", fontsize=8, gid="bin_count")  # fmt: skip
    for edge in edges[1:-1]:
        ax.axvline(edge, color="0.85", lw=0.6, zorder=0)


def _parameter_label(info: Any, parameter: str) -> str:
    """The binned field, its unit, and the other fields that vary inside every bin."""
    unit = _UNITS.get(parameter, "")
    head = f"{parameter} [{unit}]" if unit else parameter
    others = study_plant(info, skip=[parameter])
    varied = [o for o in others if o.split()[0] in varied_fields(info)]
    if not varied:
        return f"{head}; binned (no other field varies)"
    return wrapped(f"{head}; binned. Also varied in every bin (drawn independently): "
                   + ", ".join(varied), width=90)  # fmt: skip


def _curves(
    ax: Any, runs: list[Any], edges: np.ndarray, colours: dict[str, str], feasible: float
) -> None:
    """Each run a dot, each controller's median and p95 per bin, the infeasible share."""
    bins = edges.size - 1
    centres = 0.5 * (edges[1:] + edges[:-1])
    curves = []
    for controller, x, err, _ in runs:
        which = _bins(x, edges)
        median = np.full(bins, np.nan)
        p95 = np.full(bins, np.nan)
        for b in range(bins):
            e = err[which == b]
            if e.size:  # quantiles that are samples: an infinite error stays infinite
                median[b] = np.quantile(e, 0.5, method="inverted_cdf")
                p95[b] = np.quantile(e, 0.95, method="higher")
        curves.append((controller, median, p95))
    finite = np.concatenate([np.concatenate((m, p)) for _, m, p in curves] or [np.array([])])
    finite = finite[np.isfinite(finite)]
    top = 2.0 * float(np.max(finite)) if finite.size else 1.0  # where a diverged bin is drawn
    infeasible_count = 0
    if runs:  # every controller sees the same plants: shade by the first one's
        _, x, _, hard = runs[0]
        infeasible_count = int(hard.sum())
        which = _bins(x, edges)
        for b in range(bins):
            inside = which == b
            share = float(np.mean(hard[inside])) if inside.any() else 0.0
            if share > 0.0:
                ax.axvspan(edges[b], edges[b + 1], color="0.5", alpha=0.3 * share, lw=0)
    for controller, x, err, hard in runs:
        colour = colours[controller]
        y = np.where(np.isinf(err), top, err)
        ok = ~hard & ~np.isnan(y) & (y > 0)
        ax.plot(x[ok], y[ok], ".", color=colour, ms=3, alpha=0.35)
        ax.plot(x[hard], y[hard], "o", mfc="none", mec=colour, ms=5, alpha=0.8)
    ax.plot([], [], ".", color="0.4", ms=5, label="a dot: one plant (one controller's run)")
    if infeasible_count:
        _infeasible_legend(ax, infeasible_count, feasible)
        ax.fill_between([], [], color="0.5", alpha=0.3,
                        label="shade: share of infeasible plants in the bin")  # fmt: skip
    failed = False
    for controller, median, p95 in curves:
        colour = colours[controller]
        for values, style, what in ((median, "o-", "median"), (p95, "--", "p95")):
            shown = np.where(np.isinf(values), top, values)
            ok = ~np.isnan(shown)
            ax.plot(centres[ok], shown[ok], style, color=colour, label=f"{controller} {what}",
                    alpha=1.0 if what == "median" else 0.7)  # fmt: skip
            gone = np.isinf(values)
            if gone.any():
                failed = True
                ax.plot(centres[gone], np.full(int(gone.sum()), top), "x", color=colour, ms=9)
    if failed:
        ax.axhline(top, color="k", linewidth=0.8, linestyle=":",
                   label="x on this line: the quantile diverged")  # fmt: skip


def _title(study: Any, what: str) -> str:
    """``what`` on the first line, the study's conditions (wrapped) below."""
    return wrapped(what, study_conditions(study.info))
