"""The figures of the paper reproduction (matplotlib's object API: no backend is set).

The cases drawn are the paper layer's :class:`~afbdsc_nlink.paper.preset.PaperCase`
(:data:`FigureCase`); :func:`write_all` is called by
:func:`~afbdsc_nlink.paper.reproduce.reproduce`.

* ``fig4.png`` … ``fig6b.png``: laid out as the paper's Figs. 4–6, trajectory tracking
  (``q`` and ``q_d``) and control input ``τ`` per joint, plus two rows the paper lacks: the
  tracking error ``|e|`` on a log scale and ``τ`` zoomed on a few hundred milliseconds, where
  the ``sgn(s)`` chattering shows as a signal; one column per plant model (``printed``,
  ``physical``). The conditions (δ, d, gains) are in each title.
* ``afbdsc_vs_bafc.png``: Fig. 4 (AFBDSC) and Fig. 5 (BAFC) overlaid: ``|e|``, the start-up
  torque and the zoomed torque (claims C1 and C2).
* ``tracking_error.png``: ``|e|`` per joint on a log scale, every case overlaid (the paper
  has no such figure, and it is what decides claims C1, C3 and C4).
* ``smooth_variant.png``: ``sgn(s)`` against ``tanh(s/ε)``: the torque over a short window
  and the tracking error.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import rc_context
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ..control.registry import controller_class
from ..results import TrackingResult
from .plots import subplots
from .save import save_figure

__all__ = [
    "case_conditions",
    "case_label",
    "plot_afbdsc_vs_bafc",
    "plot_paper_figure",
    "plot_smooth_variant",
    "plot_tracking_errors",
    "write_all",
]

_MODEL_TITLES = {
    "printed": "printed model (M0, h0 as printed)",
    "physical": "physical model (Table 1 URDF, Pinocchio)",
}
_JOINT_COLOURS = ("tab:blue", "tab:red")
_CASE_STYLES = {
    "fig4_afbdsc": ("tab:blue", "-"),
    "fig5_bafc": ("tab:orange", "-"),
    "fig6a_afbdsc_40": ("tab:green", "-"),
    "fig6b_afbdsc_40_k1_200": ("tab:purple", "-"),
    "printed_adaptation_sign": ("tab:gray", ":"),
    "fig4_afbdsc_tanh": ("black", "--"),
}
_DPI = 110
#: Bins of the min/max decimation of dense signals (a panel is ~600 px wide).
_BINS = 1500
#: Lower limit of the ``|e|`` axes [rad]: e(0) = 0, and below this nothing is readable.
_E_FLOOR = 1e-6
#: Window of the zoomed torque panels [s]: 300 samples, each visible.
_ZOOM = (5.0, 5.3)
#: Window of the start-up torque panel of the overlay [s].
_STARTUP = (0.0, 0.3)
#: Font sizes [pt] at the saved size (readable at 100 % in a report).
_FONTS: dict[Any, Any] = {
    "font.size": 10.0,
    "axes.titlesize": 10.0,
    "axes.labelsize": 10.0,
    "xtick.labelsize": 9.0,
    "ytick.labelsize": 9.0,
    "legend.fontsize": 9.0,
    "figure.titlesize": 11.0,
}


#: A simulated case: the paper layer's :class:`~afbdsc_nlink.paper.preset.PaperCase` (read
#: for its ``name``, ``title``, ``figure``, ``controller``, ``model_error``, ``k1``, ``robust``,
#: ``epsilon``, ``adaptation_sign``, ``q1_offset``, ``disturbance`` and ``gains()``). ``Any``:
#: the view layer does not import the paper layer above it.
FigureCase = Any


@contextmanager
def _style() -> Iterator[None]:
    with rc_context(_FONTS):
        yield


def case_label(case: FigureCase) -> str:
    """Plain-language name of a case: ``"AFBDSC, 40 % model error, k1 = 200"``."""
    parts = [case.controller.upper(), f"{100 * case.model_error:g} % model error"]
    if case.k1 != 100.0:
        parts.append(f"k1 = {case.k1:g}")
    if case.adaptation_sign == "printed":
        parts.append("printed adaptation sign (E1)")
    if case.robust != "sign":
        parts.append(f"{case.robust}(s/ε), ε = {case.epsilon:g} rad/s")
    if case.q1_offset:
        parts.append(f"q1(0) = {case.q1_offset:g} rad")
    return ", ".join(parts)


def case_conditions(case: FigureCase) -> str:
    """The conditions of a case in one line: δ, d, k1, k2, τ_f, Γ and the robust term."""
    g = case.gains()
    filtered = getattr(controller_class(case.controller), "filtered", False)  # the DSC filter
    tau_f = f"τ_f = {g.tau_f:g} s" if filtered else "no filter (τ_f unused)"
    robust = (
        "sgn(s)" if case.robust == "sign" else f"{case.robust}(s/ε), ε = {case.epsilon:g} rad/s"
    )
    return (
        f"δ = {case.model_error:g}, d = {case.disturbance:g} [sin 2t, sin 2t]ᵀ rad/s², "
        f"k1 = {g.k1:g}, k2 = {g.k2:g}, {tau_f}, Γ = {g.gamma1:g}, {robust}"
    )


def _m4(t: np.ndarray, y: np.ndarray, bins: int = _BINS) -> tuple[np.ndarray, np.ndarray]:
    """Decimate a dense series to first, min, max and last sample per bin (M4).

    At the figure's resolution (a chattering torque has ~30 samples per pixel) the line
    looks the same, and it draws in a fraction of the time. Series of up to ``4 bins``
    samples are returned unchanged.
    """
    size = t.size
    width = size // bins
    if width < 4:
        return t, y
    used = width * bins
    blocks = y[:used].reshape(bins, width)
    base = np.arange(bins)[:, None] * width
    picks = np.concatenate(
        (
            base,
            base + np.argmin(blocks, axis=1)[:, None],
            base + np.argmax(blocks, axis=1)[:, None],
            base + width - 1,
        ),
        axis=1,
    )
    picks.sort(axis=1)
    sel = np.concatenate((picks.ravel(), np.arange(used, size)))
    return t[sel], y[sel]


def _window(res: TrackingResult, window: tuple[float, float]) -> tuple[float, float]:
    """``window`` if the run covers it, else a window as long at the end of the run."""
    lo, hi = window
    if res.t[-1] < hi:
        lo, hi = max(0.0, float(res.t[-1]) - (hi - lo)), float(res.t[-1])
    return lo, hi


def _abs_error(ax: Axes, res: TrackingResult, i: int, **kwargs: Any) -> None:
    """``|e_i|`` on a log axis (exact zeros, as e(0), drop below the floor)."""
    ax.semilogy(*_m4(res.t, np.maximum(np.abs(res.e[:, i]), 1e-300)), **kwargs)


def _error_axis(ax: Axes, label: str = "|e| [rad]") -> None:
    """Log axis from :data:`_E_FLOOR` to just above the largest error drawn on it."""
    top = max((float(np.max(line.get_ydata())) for line in ax.get_lines()), default=1.0)
    ax.set_ylim(_E_FLOOR, 2.0 * max(top, 10.0 * _E_FLOOR))
    ax.set_ylabel(label)
    ax.grid(True, which="major", alpha=0.3)
    ax.axvline(1.0, color="k", lw=0.6, alpha=0.5)


def _zoom(ax: Axes, res: TrackingResult, i: int, window: tuple[float, float], **kw: Any) -> None:
    """τ_i over ``window`` as held between samples (each 1 ms step visible)."""
    sel = (res.t >= window[0] - 1e-12) & (res.t <= window[1] + 1e-12)
    ax.plot(res.t[sel], res.tau[sel, i], drawstyle="steps-post", **kw)
    ax.set_xlim(*window)


def _new(rows: int, cols: int, width: float, height: float) -> tuple[Figure, np.ndarray]:
    fig, axes = subplots(rows, cols, figsize=(width * cols, height * rows + 1.4), squeeze=False)
    fig.set_layout_engine("constrained", h_pad=0.04, w_pad=0.04)
    return fig, axes


def _figure_name(figure: str) -> str:
    """``fig6b`` -> ``Fig. 6(b)``."""
    num = figure.removeprefix("fig")
    return f"Fig. {num}" if num.isdigit() else f"Fig. {num[:-1]}({num[-1]})"


def _panel_names(figure: str | None) -> tuple[str, str]:
    """What the paper calls the tracking and the input panels of ``figure``.

    Figs. 4 and 5 have panels (a) and (b); Fig. 6 is itself split into 6(a) and 6(b),
    whose panels are called "panel 1" and "panel 2" here so no "(a)" repeats.
    """
    if figure is None:
        return "trajectory tracking", "control input"
    name = _figure_name(figure)
    if figure.removeprefix("fig").isdigit():
        return f"{name}(a): trajectory tracking", f"{name}(b): control input"
    return f"{name}, panel 1: trajectory tracking", f"{name}, panel 2: control input"


def plot_paper_figure(
    results: Mapping[str, TrackingResult],
    path: str | Path,
    title: str,
    case: FigureCase | None = None,
    zoom: tuple[float, float] = _ZOOM,
) -> Path:
    """One of Figs. 4–6 with the tracking error and a zoom of τ; one column per model.

    Rows: ``q`` and ``q_d`` [rad] (both joints), ``|e|`` [rad] on a log scale, ``τ1`` and
    ``τ2`` [N·m] over the run (the start-up peak clipped, its value in the title), and
    ``τ1``, ``τ2`` over ``zoom`` (shaded in the full-run rows).

    Parameters
    ----------
    results : mapping model name -> TrackingResult
        One column per plant model.
    path : path
        PNG to write.
    title : str
        Figure title.
    case : FigureCase, optional
        The case drawn: its conditions go under the title and its paper figure names the
        panels.
    zoom : (float, float)
        Window of the zoomed torque rows [s] (the last as long if the run is shorter).
    """
    models = list(results)
    n = next(iter(results.values())).n
    track, inputs = _panel_names(case.figure if case is not None else None)
    with _style():
        fig, axes = _new(2 + 2 * n, len(models), 5.8, 1.75)
        for col, model in enumerate(models):
            res = results[model]
            window = _window(res, zoom)
            ax_q, ax_e = axes[0, col], axes[1, col]
            for i in range(n):
                colour = _JOINT_COLOURS[i % 2]
                ax_q.plot(*_m4(res.t, res.q[:, i]), color=colour, lw=1.6)
                ax_q.plot(*_m4(res.t, res.q_d[:, i]), color="k", ls="--", lw=0.9)
                _abs_error(ax_e, res, i, color=colour, lw=0.7)
            ax_q.set_ylabel("q, q_d [rad]")
            ax_q.set_title(f"{_MODEL_TITLES.get(model, model)}\n{track}")
            _error_axis(ax_e)
            ax_e.set_title("tracking error |e| (not in the paper; metrics use t ≥ 1 s)")
            for i in range(n):
                colour = _JOINT_COLOURS[i % 2]
                axu = axes[2 + i, col]
                axu.plot(*_m4(res.t, res.tau[:, i]), color=colour, lw=0.3)
                axu.axvspan(*window, color="gold", alpha=0.35, lw=0)
                axu.set_ylabel(f"τ{i + 1} [N·m]")
                # The start-up transient (E4) dwarfs the rest; show it clipped, say so.
                steady = res.tau[res.t >= 1.0, i] if np.any(res.t >= 1.0) else res.tau[:, i]
                lo, hi = float(steady.min()), float(steady.max())
                pad = 0.15 * (hi - lo) + 1e-9
                axu.set_ylim(lo - pad, hi + pad)
                peak = float(np.abs(res.tau[:, i]).max())
                clipped = (
                    f" (start-up peak {peak:.3g} N·m clipped)"
                    if peak > hi + pad or -peak < lo - pad
                    else ""
                )
                axu.set_title(f"{inputs} τ{i + 1}{clipped}" if i == 0 else f"τ{i + 1}{clipped}")
                axz = axes[2 + n + i, col]
                _zoom(axz, res, i, window, color=colour, lw=0.8)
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
        handles = [
            Line2D([], [], color=_JOINT_COLOURS[i % 2], lw=1.6, label=f"joint {i + 1} (q{i + 1}, "
                   f"|e{i + 1}|, τ{i + 1})")
            for i in range(n)
        ]  # fmt: skip
        handles.append(Line2D([], [], color="k", ls="--", lw=0.9, label="reference q_d"))
        fig.legend(handles=handles, loc="outside lower center", ncol=len(handles))
        sub = f"\n{case_conditions(case)}" if case is not None else ""
        fig.suptitle(f"{title}{sub}")
        return save_figure(fig, Path(path), dpi=_DPI)


def plot_afbdsc_vs_bafc(
    results: Mapping[tuple[str, str], TrackingResult],
    models: Sequence[str],
    afbdsc: FigureCase,
    bafc: FigureCase,
    path: str | Path,
    zoom: tuple[float, float] = _ZOOM,
) -> Path:
    """Fig. 4 against Fig. 5: ``|e|`` per joint, τ1 at start-up and τ per joint over ``zoom``."""
    n = results[(models[0], afbdsc.name)].n
    pair = ((afbdsc, "tab:blue", 0.9), (bafc, "tab:orange", 0.9))
    with _style():
        fig, axes = _new(2 * n + 1, len(models), 5.8, 1.75)
        for col, model in enumerate(models):
            ref = results[(model, afbdsc.name)]
            window = _window(ref, zoom)
            startup = _window(ref, _STARTUP)
            for case, colour, lw in pair:
                res = results[(model, case.name)]
                for i in range(n):
                    _abs_error(axes[i, col], res, i, color=colour, lw=0.7)
                    _zoom(axes[n + 1 + i, col], res, i, window, color=colour, lw=lw)
                _zoom(axes[n, col], res, 0, startup, color=colour, lw=lw)
            for i in range(n):
                _error_axis(axes[i, col], f"|e{i + 1}| [rad]")
                axes[i, col].set_xlim(float(ref.t[0]), float(ref.t[-1]))
                axes[i, col].set_title(
                    f"{_MODEL_TITLES.get(model, model)}\ntracking error, joint {i + 1}"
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
                label=f"{case_label(case)} ({_figure_name(case.figure or '')})",
            )
            for case, colour, _ in pair
        ]
        fig.legend(handles=handles, loc="outside lower center", ncol=len(handles))
        fig.suptitle(
            "AFBDSC (Fig. 4) vs BAFC (Fig. 5), same parameters\n" + case_conditions(afbdsc)
            + "; BAFC: analytic α̇, no filter"
        )  # fmt: skip
        return save_figure(fig, Path(path), dpi=_DPI)


def plot_tracking_errors(
    results: Mapping[tuple[str, str], TrackingResult],
    models: Sequence[str],
    cases: Sequence[FigureCase],
    path: str | Path,
) -> Path:
    """``|e_i(t)|`` [rad], log scale: rows are joints, columns models, lines cases."""
    n = results[(models[0], cases[0].name)].n
    with _style():
        fig, axes = _new(n, len(models), 6.0, 2.9)
        for col, model in enumerate(models):
            for i in range(n):
                ax = axes[i, col]
                for case in cases:
                    res = results[(model, case.name)]
                    colour, ls = _CASE_STYLES.get(case.name, (None, "-"))
                    _abs_error(ax, res, i, color=colour, ls=ls, lw=0.7)
                _error_axis(ax, f"|e{i + 1}| [rad]")
                ax.set_xlim(float(res.t[0]), float(res.t[-1]))
                ax.set_title(
                    f"{_MODEL_TITLES.get(model, model)}\njoint {i + 1}" if i == 0
                    else f"joint {i + 1}"
                )  # fmt: skip
            axes[-1, col].set_xlabel("t [s]  (metrics use t ≥ 1 s, right of the vertical line)")
        handles = []
        for case in cases:
            colour, ls = _CASE_STYLES.get(case.name, (None, "-"))
            label = case_label(case) + (f" ({_figure_name(case.figure)})" if case.figure else "")
            handles.append(Line2D([], [], color=colour, ls=ls, lw=1.4, label=label))
        fig.legend(handles=handles, loc="outside lower center", ncol=2)
        fig.suptitle(
            "Tracking error of every case, d = 0.5 [sin 2t, sin 2t]ᵀ rad/s², k2 = 25, "
            "τ_f = 0.04 s, Γ = 0.01, sgn(s); δ and k1 per case in the legend"
        )
        return save_figure(fig, Path(path), dpi=_DPI)


def plot_smooth_variant(
    results: Mapping[tuple[str, str], TrackingResult],
    models: Sequence[str],
    sign_case: str,
    smooth_case: str,
    path: str | Path,
    window: tuple[float, float] = _ZOOM,
    conditions: str = "",
) -> Path:
    """``sgn(s)`` against ``tanh(s/ε)``: τ per joint over ``window`` [s], and ``|e|``."""
    n = results[(models[0], sign_case)].n
    with _style():
        fig, axes = _new(n + 1, len(models), 6.0, 2.3)
        for col, model in enumerate(models):
            a, b = results[(model, sign_case)], results[(model, smooth_case)]
            lo, hi = _window(a, window)
            for i in range(n):
                ax = axes[i, col]
                _zoom(ax, a, i, (lo, hi), color="tab:orange", lw=0.8)
                _zoom(ax, b, i, (lo, hi), color="black", lw=1.2)
                ax.set_ylabel(f"τ{i + 1} [N·m]")
                ax.set_xlabel("t [s]")
                ax.set_title(
                    f"{_MODEL_TITLES.get(model, model)}\ncontrol input τ{i + 1}, t in "
                    f"[{lo:g}, {hi:g}] s (1 ms steps)"
                    if i == 0
                    else f"control input τ{i + 1}, t in [{lo:g}, {hi:g}] s"
                )
            ax = axes[n, col]
            for res, colour in ((a, "tab:orange"), (b, "black")):
                for i in range(n):
                    _abs_error(ax, res, i, color=colour, lw=0.6, ls="-" if i == 0 else "--")
            _error_axis(ax)
            ax.set_xlim(float(a.t[0]), float(a.t[-1]))
            ax.set_title("tracking error |e1| (solid), |e2| (dashed)")
            ax.set_xlabel("t [s]")
        for ax in axes.flat:
            ax.grid(True, alpha=0.3)
        handles = [
            Line2D([], [], color="tab:orange", lw=1.4, label="sgn(s), as in the paper (Fig. 4)"),
            Line2D([], [], color="black", lw=1.4, label="tanh(s/ε), boundary layer"),
        ]
        fig.legend(handles=handles, loc="outside lower center", ncol=2)
        sub = f"\n{conditions}" if conditions else ""
        fig.suptitle(f"Robust term: sgn(s) (paper) vs boundary layer tanh(s/ε){sub}")
        return save_figure(fig, Path(path), dpi=_DPI)


def write_all(
    results: Mapping[tuple[str, str], TrackingResult],
    models: Sequence[str],
    cases: Sequence[FigureCase],
    out: Path,
) -> dict[str, Path]:
    """Write every figure of the reproduction into ``out``; returns ``{file name: path}``."""
    files: dict[str, Path] = {}
    for case in cases:
        if case.figure is None:
            continue
        name = f"{case.figure}.png"
        files[name] = plot_paper_figure(
            {m: results[(m, case.name)] for m in models}, out / name, case.title, case
        )
    by_name = {c.name: c for c in cases}
    if "fig4_afbdsc" in by_name and "fig5_bafc" in by_name:
        files["afbdsc_vs_bafc.png"] = plot_afbdsc_vs_bafc(
            results, models, by_name["fig4_afbdsc"], by_name["fig5_bafc"],
            out / "afbdsc_vs_bafc.png",
        )  # fmt: skip
    paper_cases = [c for c in cases if c.robust == "sign" and c.q1_offset == 0.0]
    files["tracking_error.png"] = plot_tracking_errors(
        results, models, paper_cases, out / "tracking_error.png"
    )
    smooth = [c for c in cases if c.robust != "sign"]
    if smooth:
        files["smooth_variant.png"] = plot_smooth_variant(
            results, models, "fig4_afbdsc", smooth[0].name, out / "smooth_variant.png",
            conditions=case_conditions(smooth[0]),
        )  # fmt: skip
    return files
