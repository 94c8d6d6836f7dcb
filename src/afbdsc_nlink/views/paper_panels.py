"""What the paper reproduction's figures share: the cases' names and conditions, the panels.

The cases drawn are the paper layer's :class:`~afbdsc_nlink.paper.preset.PaperCase`
(:data:`FigureCase`): :func:`case_label` names one, :func:`case_conditions` gives its
conditions for a title (plant, δ, d, gains, robust term, torque limit). The panel helpers
draw ``|e|`` on a log axis floored at the data's own scale (said in the axis label), τ as a
min/max band with its mean, and τ zoomed on a short window as held between samples.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ..control.registry import controller_class
from ..results import TrackingResult
from .panels import error_floor, subplots

__all__ = [
    "MODEL_TITLES",
    "OVERLAY_ZOOM",
    "STARTUP",
    "ZOOM",
    "FigureCase",
    "abs_error",
    "case_conditions",
    "case_label",
    "error_axis",
    "figure_name",
    "m4",
    "new_figure",
    "panel_names",
    "run_window",
    "zoomed",
]

#: The plant models' column titles.
MODEL_TITLES = {
    "printed": "printed model (M0, h0 as printed)",
    "physical": "physical model (Table 1 URDF, Pinocchio)",
}
#: Bins of the min/max decimation of dense signals (a panel is ~600 px wide).
_BINS = 1500
#: Window of the zoomed torque panels [s]: 300 samples, each visible.
ZOOM = (5.0, 5.3)
#: Window of the overlays' zoomed torque panels [s]: two switching signals on one axis, 100
#: samples each, still told apart.
OVERLAY_ZOOM = (5.0, 5.1)
#: Window of the start-up torque panel of the overlay [s].
STARTUP = (0.0, 0.3)
#: Start of the paper's metrics window [s] (``docs/protocol.md``).
T_SETTLE = 1.0

#: A simulated case: the paper layer's :class:`~afbdsc_nlink.paper.preset.PaperCase` (read
#: for its ``name``, ``title``, ``figure``, ``controller``, ``model_error``, ``k1``, ``robust``,
#: ``epsilon``, ``adaptation_sign``, ``q1_offset``, ``disturbance`` and ``gains()``). ``Any``:
#: the view layer does not import the paper layer above it.
FigureCase = Any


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
    """A case's conditions in one line: the arm, δ, d, k1, k2, τ_f, Γ, the robust term, τ limit.

    ``"two-link arm of Table 1, δ = 0.2, d = 0.5 [sin 2t, sin 2t]ᵀ rad/s², k1 = 100, ...,
    sgn(s), torque not clipped"`` (the paper's arm has no torque limit).
    """
    g = case.gains()
    filtered = getattr(controller_class(case.controller), "filtered", False)  # the DSC filter
    tau_f = f"τ_f = {g.tau_f:g} s" if filtered else "no filter (τ_f unused)"
    robust = (
        "sgn(s)" if case.robust == "sign" else f"{case.robust}(s/ε), ε = {case.epsilon:g} rad/s"
    )
    return (
        f"two-link arm of Table 1, δ = {case.model_error:g}, "
        f"d = {case.disturbance:g} [sin 2t, sin 2t]ᵀ rad/s², "
        f"k1 = {g.k1:g}, k2 = {g.k2:g}, {tau_f}, Γ = {g.gamma1:g}, {robust}, "
        "torque not clipped"
    )


def m4(t: np.ndarray, y: np.ndarray, bins: int = _BINS) -> tuple[np.ndarray, np.ndarray]:
    """Decimate a dense series to first, min, max and last sample per bin (M4).

    At the figure's resolution the line looks the same, and it draws in a fraction of the
    time. Series of up to ``4 bins`` samples are returned unchanged.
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


def run_window(res: TrackingResult, window: tuple[float, float]) -> tuple[float, float]:
    """``window`` if the run covers it, else a window as long at the end of the run."""
    lo, hi = window
    if res.t[-1] < hi:
        lo, hi = max(0.0, float(res.t[-1]) - (hi - lo)), float(res.t[-1])
    return lo, hi


def abs_error(ax: Axes, res: TrackingResult, i: int, **kwargs: Any) -> None:
    """``|e_i|`` on a log axis; its exact zeros (e(0) = 0) are not drawn."""
    err = np.abs(res.e[:, i])
    ax.semilogy(*m4(res.t, np.where(err > 0, err, np.nan)), **kwargs)


def error_axis(ax: Axes, label: str = "|e| [rad]") -> None:
    """Log axis from the floor of the errors drawn on it to just above the largest.

    The floor is :func:`~afbdsc_nlink.views.panels.error_floor` of every line on ``ax``
    (half the 1st percentile of the positive ``|e|`` after 1 s), said in the label.
    """
    lines = ax.get_lines()
    empty = np.zeros(0)
    t = np.concatenate([np.asarray(line.get_xdata(), float) for line in lines] or [empty])
    y = np.concatenate([np.asarray(line.get_ydata(), float) for line in lines] or [empty])
    floor = error_floor(t, y, T_SETTLE)
    top = float(np.nanmax(y)) if floor is not None else 1.0
    if floor is not None:
        ax.set_ylim(floor, 2.0 * max(top, 10.0 * floor))
        label = f"{label}, floor {floor:.0e}"
    ax.set_ylabel(label)
    ax.grid(True, which="major", alpha=0.3)
    ax.axvline(T_SETTLE, color="k", lw=0.6, alpha=0.5)


def zoomed(ax: Axes, res: TrackingResult, i: int, window: tuple[float, float], **kw: Any) -> None:
    """τ_i over ``window`` as held between samples (each 1 ms step visible)."""
    sel = (res.t >= window[0] - 1e-12) & (res.t <= window[1] + 1e-12)
    ax.plot(res.t[sel], res.tau[sel, i], drawstyle="steps-post", **kw)
    ax.set_xlim(*window)


def new_figure(rows: int, cols: int, width: float, height: float) -> tuple[Figure, np.ndarray]:
    """A constrained-layout grid of panels ``width`` × ``height`` [in] each, room for titles."""
    fig, axes = subplots(rows, cols, figsize=(width * cols, height * rows + 1.6), squeeze=False)
    fig.set_layout_engine("constrained", h_pad=0.04, w_pad=0.04)
    return fig, axes


def figure_name(figure: str) -> str:
    """``fig6b`` -> ``Fig. 6(b)``."""
    num = figure.removeprefix("fig")
    return f"Fig. {num}" if num.isdigit() else f"Fig. {num[:-1]}({num[-1]})"


def panel_names(figure: str | None) -> tuple[str, str]:
    """What the paper calls the tracking and the input panels of ``figure``.

    Figs. 4 and 5 have panels (a) and (b); Fig. 6 is itself split into 6(a) and 6(b),
    whose panels are called "panel 1" and "panel 2" here so no "(a)" repeats.
    """
    if figure is None:
        return "trajectory tracking", "control input"
    name = figure_name(figure)
    if figure.removeprefix("fig").isdigit():
        return f"{name}(a): trajectory tracking", f"{name}(b): control input"
    return f"{name}, panel 1: trajectory tracking", f"{name}, panel 2: control input"
