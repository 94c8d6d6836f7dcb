"""The overlays of the paper reproduction: one figure, several cases on the same axes.

* ``afbdsc_vs_bafc.png`` (:func:`plot_afbdsc_vs_bafc`): Fig. 4 (AFBDSC) and Fig. 5 (BAFC)
  overlaid: ``|e|``, the start-up torque and the zoomed torque (claims C1 and C2).
* ``tracking_error.png`` (:func:`plot_tracking_errors`): ``|e|`` per joint on a log scale,
  every case overlaid (the paper has no such figure, and it is what decides claims C1, C3
  and C4).
* ``smooth_variant.png`` (:func:`plot_smooth_variant`): ``sgn(s)`` against ``tanh(s/ε)``:
  the torque over a short window and the tracking error.

Each title carries the conditions (arm, disturbance, gains, torque limit); the legend is
below the panels; ``|e|`` axes are floored at the errors' own scale (said in the label).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from matplotlib.lines import Line2D

from ..results import TrackingResult
from .conditions import wrapped
from .panels import fonts, legend_below
from .paper_panels import (
    MODEL_TITLES,
    OVERLAY_ZOOM,
    STARTUP,
    FigureCase,
    abs_error,
    case_conditions,
    case_label,
    error_axis,
    figure_name,
    new_figure,
    run_window,
    zoomed,
)
from .save import DEFAULT_DPI, save_figure

__all__ = ["plot_afbdsc_vs_bafc", "plot_smooth_variant", "plot_tracking_errors"]

_CASE_STYLES = {
    "fig4_afbdsc": ("tab:blue", "-"),
    "fig5_bafc": ("tab:orange", "-"),
    "fig6a_afbdsc_40": ("tab:green", "-"),
    "fig6b_afbdsc_40_k1_200": ("tab:purple", "-"),
    "printed_adaptation_sign": ("tab:gray", ":"),
    "fig4_afbdsc_tanh": ("black", "--"),
}


def plot_afbdsc_vs_bafc(
    results: Mapping[tuple[str, str], TrackingResult],
    models: Sequence[str],
    afbdsc: FigureCase,
    bafc: FigureCase,
    path: str | Path,
    zoom: tuple[float, float] = OVERLAY_ZOOM,
    *,
    dpi: float = DEFAULT_DPI,
) -> Path:
    """Fig. 4 against Fig. 5: ``|e|`` per joint, τ1 at start-up and τ per joint over ``zoom``."""
    n = results[(models[0], afbdsc.name)].n
    pair = ((afbdsc, "tab:blue", 0.9), (bafc, "tab:orange", 0.9))
    with fonts():
        fig, axes = new_figure(2 * n + 1, len(models), 5.8, 1.75)
        for col, model in enumerate(models):
            ref = results[(model, afbdsc.name)]
            window = run_window(ref, zoom)
            startup = run_window(ref, STARTUP)
            for case, colour, lw in pair:
                res = results[(model, case.name)]
                for i in range(n):
                    abs_error(axes[i, col], res, i, color=colour, lw=0.7)
                    zoomed(axes[n + 1 + i, col], res, i, window, color=colour, lw=lw)
                zoomed(axes[n, col], res, 0, startup, color=colour, lw=lw)
            for i in range(n):
                error_axis(axes[i, col], f"|e{i + 1}| [rad]")
                axes[i, col].set_xlim(float(ref.t[0]), float(ref.t[-1]))
                axes[i, col].set_title(
                    f"{MODEL_TITLES.get(model, model)}\ntracking error, joint {i + 1}"
                    if i == 0
                    else f"tracking error, joint {i + 1}"
                )
                axes[n + 1 + i, col].set_ylabel(f"τ{i + 1} [N·m]")
                axes[n + 1 + i, col].set_title(
                    f"control input τ{i + 1}, t in [{window[0]:g}, {window[1]:g}] s (1 ms steps)"
                )
            axes[n, col].set_ylabel("τ1 [N·m]")
            axes[n, col].set_title(
                f"start-up: τ1, t in [{startup[0]:g}, {startup[1]:g}] s (the max |τ| of C2)"
            )
            for row in (n - 1, n, 2 * n):
                axes[row, col].set_xlabel("t [s]")
        for ax in axes.flat:
            ax.grid(True, alpha=0.3)
        handles = [
            Line2D(
                [],
                [],
                color=colour,
                lw=1.6,
                label=f"{case_label(case)} ({figure_name(case.figure or '')})",
            )
            for case, colour, _ in pair
        ]
        legend_below(fig, handles, ncol=len(handles))
        conditions = case_conditions(afbdsc) + "; BAFC: analytic α̇, no filter"
        fig.suptitle(wrapped("AFBDSC (Fig. 4) vs BAFC (Fig. 5), same parameters", conditions))
        return save_figure(fig, Path(path), dpi=dpi)


def plot_tracking_errors(
    results: Mapping[tuple[str, str], TrackingResult],
    models: Sequence[str],
    cases: Sequence[FigureCase],
    path: str | Path,
    *,
    dpi: float = DEFAULT_DPI,
) -> Path:
    """``|e_i(t)|`` [rad], log scale: rows are joints, columns models, lines cases."""
    n = results[(models[0], cases[0].name)].n
    with fonts():
        fig, axes = new_figure(n, len(models), 6.0, 2.9)
        for col, model in enumerate(models):
            for i in range(n):
                ax = axes[i, col]
                for case in cases:
                    res = results[(model, case.name)]
                    colour, ls = _CASE_STYLES.get(case.name, (None, "-"))
                    abs_error(ax, res, i, color=colour, ls=ls, lw=0.7)
                error_axis(ax, f"|e{i + 1}| [rad]")
                ax.set_xlim(float(res.t[0]), float(res.t[-1]))
                ax.set_title(
                    f"{MODEL_TITLES.get(model, model)}\njoint {i + 1}" if i == 0
                    else f"joint {i + 1}"
                )  # fmt: skip
            axes[-1, col].set_xlabel("t [s]  (metrics use t ≥ 1 s, right of the vertical line)")
        handles = []
        for case in cases:
            colour, ls = _CASE_STYLES.get(case.name, (None, "-"))
            label = case_label(case) + (f" ({figure_name(case.figure)})" if case.figure else "")
            handles.append(Line2D([], [], color=colour, ls=ls, lw=1.4, label=label))
        legend_below(fig, handles, ncol=2)
        fig.suptitle(wrapped(
            "Tracking error of every case",
            "two-link arm of Table 1, d = 0.5 [sin 2t, sin 2t]ᵀ rad/s², k2 = 25, τ_f = 0.04 s, "
            "Γ = 0.01, sgn(s), torque not clipped; δ and k1 per case in the legend",
        ))  # fmt: skip
        return save_figure(fig, Path(path), dpi=dpi)


def plot_smooth_variant(
    results: Mapping[tuple[str, str], TrackingResult],
    models: Sequence[str],
    sign_case: str,
    smooth_case: str,
    path: str | Path,
    window: tuple[float, float] = OVERLAY_ZOOM,
    conditions: str = "",
    *,
    dpi: float = DEFAULT_DPI,
) -> Path:
    """``sgn(s)`` against ``tanh(s/ε)``: τ per joint over ``window`` [s], and ``|e|``."""
    n = results[(models[0], sign_case)].n
    with fonts():
        fig, axes = new_figure(n + 1, len(models), 6.0, 2.3)
        for col, model in enumerate(models):
            a, b = results[(model, sign_case)], results[(model, smooth_case)]
            lo, hi = run_window(a, window)
            for i in range(n):
                ax = axes[i, col]
                zoomed(ax, a, i, (lo, hi), color="tab:orange", lw=0.8)
                zoomed(ax, b, i, (lo, hi), color="black", lw=1.2)
                ax.set_ylabel(f"τ{i + 1} [N·m]")
                ax.set_xlabel("t [s]")
                ax.set_title(
                    f"{MODEL_TITLES.get(model, model)}\ncontrol input τ{i + 1}, t in "
                    f"[{lo:g}, {hi:g}] s (1 ms steps)"
                    if i == 0
                    else f"control input τ{i + 1}, t in [{lo:g}, {hi:g}] s"
                )
            ax = axes[n, col]
            for res, colour in ((a, "tab:orange"), (b, "black")):
                for i in range(n):
                    abs_error(ax, res, i, color=colour, lw=0.6, ls="-" if i == 0 else "--")
            error_axis(ax)
            ax.set_xlim(float(a.t[0]), float(a.t[-1]))
            ax.set_title("tracking error |e1| (solid), |e2| (dashed)")
            ax.set_xlabel("t [s]")
        for ax in axes.flat:
            ax.grid(True, alpha=0.3)
        handles = [
            Line2D([], [], color="tab:orange", lw=1.4, label="sgn(s), as in the paper (Fig. 4)"),
            Line2D([], [], color="black", lw=1.4, label="tanh(s/ε), boundary layer"),
        ]
        legend_below(fig, handles, ncol=2)
        head = "Robust term: sgn(s) (paper) vs boundary layer tanh(s/ε)"
        fig.suptitle(wrapped(head, conditions) if conditions else head)
        return save_figure(fig, Path(path), dpi=dpi)
