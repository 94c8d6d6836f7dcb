"""The figures of the paper reproduction (matplotlib's object API: no backend is set).

The cases drawn are the paper layer's :class:`~afbdsc_nlink.paper.preset.PaperCase`
(:data:`~afbdsc_nlink.views.paper_panels.FigureCase`); :func:`write_all` is called by
:func:`~afbdsc_nlink.paper.reproduce.reproduce`.

* ``fig4.png`` … ``fig6b.png`` (:func:`plot_paper_figure`, here): laid out as the paper's
  Figs. 4–6, trajectory tracking (``q`` and ``q_d``) and control input ``τ`` per joint (as
  its min/max band and mean over 50 ms: the ``sgn(s)`` term chatters at the sampling rate),
  plus two rows the paper lacks: the tracking error ``|e|`` on a log scale and ``τ`` zoomed
  on a few hundred milliseconds, where the chattering shows sample by sample; one column
  per plant model (``printed``, ``physical``). The conditions (arm, δ, d, gains, torque
  limit) are in each title.
* ``afbdsc_vs_bafc.png``, ``tracking_error.png``, ``smooth_variant.png``: the overlays of
  :mod:`~afbdsc_nlink.views.paper_overlays`.

Every writer takes ``dpi`` (default 150) and writes the format of its path's suffix
(``.png``, ``.pdf``, ``.svg``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from ..results import TrackingResult
from .conditions import wrapped
from .panels import TORQUE_WINDOW, fonts, legend_below, torque_band, window_stats
from .paper_overlays import plot_afbdsc_vs_bafc, plot_smooth_variant, plot_tracking_errors
from .paper_panels import (
    MODEL_TITLES,
    ZOOM,
    FigureCase,
    abs_error,
    case_conditions,
    case_label,
    error_axis,
    m4,
    new_figure,
    panel_names,
    run_window,
    zoomed,
)
from .save import DEFAULT_DPI, save_figure

__all__ = [
    "case_conditions",
    "case_label",
    "plot_afbdsc_vs_bafc",
    "plot_paper_figure",
    "plot_smooth_variant",
    "plot_tracking_errors",
    "write_all",
]

_JOINT_COLOURS = ("tab:blue", "tab:red")


def _torque_row(ax: object, res: TrackingResult, i: int, colour: str, title: str) -> None:
    """τ_i over the run as a band; the start-up peak clipped (its value in the title)."""
    torque_band(ax, res.t, res.tau[:, i], colour, label=None)
    late = res.t >= 1.0
    stats = window_stats(res.t[late], res.tau[late, i], TORQUE_WINDOW) if late.any() else None
    steady = res.tau[late, i] if late.any() else res.tau[:, i]
    lo, hi = (float(stats[1].min()), float(stats[2].max())) if stats else (
        float(steady.min()), float(steady.max()))  # fmt: skip
    pad = 0.15 * (hi - lo) + 1e-9
    ax.set_ylim(lo - pad, hi + pad)  # type: ignore[attr-defined]
    peak = float(np.abs(res.tau[:, i]).max())
    clipped = (
        f" (start-up peak {peak:.3g} N·m clipped)" if peak > hi + pad or -peak < lo - pad else ""
    )
    ax.set_title(f"{title}{clipped}")  # type: ignore[attr-defined]
    ax.set_ylabel(f"τ{i + 1} [N·m]")  # type: ignore[attr-defined]


def plot_paper_figure(
    results: Mapping[str, TrackingResult],
    path: str | Path,
    title: str,
    case: FigureCase | None = None,
    zoom: tuple[float, float] = ZOOM,
    *,
    dpi: float = DEFAULT_DPI,
) -> Path:
    """One of Figs. 4–6 with the tracking error and a zoom of τ; one column per model.

    Rows: ``q`` and ``q_d`` [rad] (both joints), ``|e|`` [rad] on a log scale (floored at
    the errors' own scale, said in the label), ``τ1`` and ``τ2`` [N·m] over the run as
    their min/max band and mean over 50 ms (the start-up peak clipped, its value in the
    title), and ``τ1``, ``τ2`` over ``zoom``, sample by sample (shaded in the
    full-run rows).

    Parameters
    ----------
    results : mapping model name -> TrackingResult
        One column per plant model.
    path : path
        The file; its suffix is the format (``.png``, ``.pdf``, ``.svg``).
    title : str
        First line of the title.
    case : FigureCase, optional
        The case drawn: its conditions go under the title and its paper figure names the
        panels.
    zoom : (float, float)
        Window of the zoomed torque rows [s] (the last as long if the run is shorter).
    dpi : float
        Resolution [dots per inch] (default 150).

    Returns
    -------
    Path
        The file written.
    """
    models = list(results)
    n = next(iter(results.values())).n
    track, inputs = panel_names(case.figure if case is not None else None)
    with fonts():
        fig, axes = new_figure(2 + 2 * n, len(models), 5.8, 1.75)
        for col, model in enumerate(models):
            res = results[model]
            window = run_window(res, zoom)
            ax_q, ax_e = axes[0, col], axes[1, col]
            for i in range(n):
                colour = _JOINT_COLOURS[i % 2]
                ax_q.plot(*m4(res.t, res.q[:, i]), color=colour, lw=1.6)
                ax_q.plot(*m4(res.t, res.q_d[:, i]), color="k", ls="--", lw=0.9)
                abs_error(ax_e, res, i, color=colour, lw=0.7)
            ax_q.set_ylabel("q, q_d [rad]")
            ax_q.set_title(f"{MODEL_TITLES.get(model, model)}\n{track}")
            error_axis(ax_e)
            ax_e.set_title("tracking error |e| (not in the paper; metrics use t ≥ 1 s)")
            for i in range(n):
                colour = _JOINT_COLOURS[i % 2]
                axu = axes[2 + i, col]
                _torque_row(axu, res, i, colour, f"{inputs} τ{i + 1}" if i == 0 else f"τ{i + 1}")
                axu.axvspan(*window, color="gold", alpha=0.35, lw=0)
                axz = axes[2 + n + i, col]
                zoomed(axz, res, i, window, color=colour, lw=0.8)
                axz.set_ylabel(f"τ{i + 1} [N·m]")
                axz.set_title(
                    f"τ{i + 1} zoomed, t in [{window[0]:g}, {window[1]:g}] s "
                    "(shaded above; 1 ms steps)"
                )
            for ax in axes[: 2 + n, col]:
                ax.set_xlim(float(res.t[0]), float(res.t[-1]))
            for ax in axes[: 1 + n, col]:
                ax.tick_params(labelbottom=False)
            axes[1 + n, col].set_xlabel("t [s]")
            axes[-1, col].set_xlabel("t [s]")
            if "diverged_at" in res.info:
                ax_q.text(
                    0.5, 0.5, f"diverged at t = {res.info['diverged_at']:.3g} s",
                    transform=ax_q.transAxes, ha="center", color="red",
                )  # fmt: skip
        for ax in axes.flat:
            ax.grid(True, alpha=0.3)
        ms = f"{TORQUE_WINDOW * 1e3:g} ms"
        handles: list[Any] = [
            Line2D([], [], color=_JOINT_COLOURS[i % 2], lw=1.6, label=f"joint {i + 1} (q{i + 1}, "
                   f"|e{i + 1}|, τ{i + 1})")
            for i in range(n)
        ]  # fmt: skip
        handles.append(Line2D([], [], color="k", ls="--", lw=0.9, label="reference q_d"))
        handles.append(Patch(color="0.5", alpha=0.3, label=f"τ band: min–max per {ms}, line: mean"))
        legend_below(fig, handles, ncol=len(handles))
        fig.suptitle(wrapped(title, case_conditions(case)) if case is not None else title)
        return save_figure(fig, Path(path), dpi=dpi)


def write_all(
    results: Mapping[tuple[str, str], TrackingResult],
    models: Sequence[str],
    cases: Sequence[FigureCase],
    out: Path,
    *,
    dpi: float = DEFAULT_DPI,
    suffix: str = ".png",
) -> dict[str, Path]:
    """Write every figure of the reproduction into ``out``; returns ``{file name: path}``.

    ``dpi``: resolution [dots per inch] of every figure (default 150); ``suffix``: their
    format, ``".png"`` (default), ``".pdf"`` or ``".svg"`` (the file names are
    ``fig4<suffix>``, ...).
    """
    files: dict[str, Path] = {}
    for case in cases:
        if case.figure is None:
            continue
        name = f"{case.figure}{suffix}"
        files[name] = plot_paper_figure(
            {m: results[(m, case.name)] for m in models}, out / name, case.title, case, dpi=dpi
        )
    by_name = {c.name: c for c in cases}
    if "fig4_afbdsc" in by_name and "fig5_bafc" in by_name:
        name = f"afbdsc_vs_bafc{suffix}"
        files[name] = plot_afbdsc_vs_bafc(
            results, models, by_name["fig4_afbdsc"], by_name["fig5_bafc"], out / name, dpi=dpi
        )
    paper_cases = [c for c in cases if c.robust == "sign" and c.q1_offset == 0.0]
    name = f"tracking_error{suffix}"
    files[name] = plot_tracking_errors(results, models, paper_cases, out / name, dpi=dpi)
    smooth = [c for c in cases if c.robust != "sign"]
    if smooth:
        name = f"smooth_variant{suffix}"
        files[name] = plot_smooth_variant(
            results, models, "fig4_afbdsc", smooth[0].name, out / name,
            conditions=case_conditions(smooth[0]), dpi=dpi,
        )  # fmt: skip
    return files
