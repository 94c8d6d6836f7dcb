"""The figure of a Theorem 1 certificate: the margins over time and the bound on ``‖e‖``."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from .conditions import run_conditions, wrapped
from .panels import error_floor, fonts, log_error, subplots

__all__ = ["plot_certificate"]

#: Label and colour of each margin in the figure.
_STYLE = {
    "k1": ("k1 − 1", "tab:blue"),
    "k2": ("k2 − 1/2", "tab:green"),
    "filter": ("1/τ − |A|²/2", "tab:orange"),
    "robust": ("robust: −sᵀ(residual)/‖s‖", "tab:purple"),
    "disturbance": ("eq. 6: d0 − max|d_i|", "tab:brown"),
}


def plot_certificate(
    t: np.ndarray,
    margins: Mapping[str, np.ndarray],
    r_t: np.ndarray,
    e_norm: np.ndarray,
    bounds: Sequence[tuple[str, np.ndarray]],
    holds_from: float | None,
    r: float | None,
    info: Mapping[str, Any] | None = None,
) -> Figure:
    """Three panels against ``t`` [s] (no pyplot: a :class:`~matplotlib.figure.Figure`).

    Top: the three bounds on ``r`` of eq. 37 [1/s] and ``r(t)``, their minimum (symlog).
    Middle: the robust and disturbance margins [rad/s²] (the smallest in each of about 400
    bins: the sign term chatters). Bottom: the measured ``‖e‖`` and the bounds [rad] (log).
    Shaded: where some condition fails; dashed: ``holds_from``. The time axis is linear to
    1 s and logarithmic beyond, so that a start-up transient is seen. The ``‖e‖`` axis is
    floored at half the 1st percentile of ``‖e‖ > 0`` after ``holds_from`` (said in its
    label); each legend is beside its panel.

    Parameters
    ----------
    t : (K,)
    margins : dict of (K,)
        Each evaluated condition's margin.
    r_t : (K,)
        The admissible ``r`` at each sample [1/s].
    e_norm : (K,)
        ``‖e‖`` [rad].
    bounds : sequence of (label, (K,))
        Bounds on ``‖e‖`` [rad] (NaN where none).
    holds_from, r : float or None
        The certificate's start [s] and rate [1/s].
    info : dict, optional
        The run's ``info``: its conditions (robot, plant, controller and the gains that
        differ from the defaults, torque limit) go under the title.
    """
    with fonts():
        fig = _figure(t, margins, r_t, e_norm, bounds, holds_from, r)
        if info is not None:
            fig.suptitle(wrapped(fig.get_suptitle(), run_conditions(info)))
    return fig


def _figure(
    t: np.ndarray,
    margins: Mapping[str, np.ndarray],
    r_t: np.ndarray,
    e_norm: np.ndarray,
    bounds: Sequence[tuple[str, np.ndarray]],
    holds_from: float | None,
    r: float | None,
) -> Figure:
    """The panels of :func:`plot_certificate`, titled with the verdict."""
    fig, axes = subplots(3, 1, figsize=(10.5, 8.6), sharex=True)
    top, mid, low = axes
    for name in ("k1", "k2", "filter"):
        label, colour = _STYLE[name]
        top.plot(t, margins[name], color=colour, lw=1.2, label=label)
    top.plot(t, r_t, "k:", lw=1.4, label="r(t) = their minimum")
    top.axhline(0.0, color="0.3", lw=0.8)
    top.set_yscale("symlog", linthresh=1.0)
    top.set_ylabel("bounds on r [1/s]")
    _beside(top)
    for name in ("robust", "disturbance"):
        if name in margins:
            label, colour = _STYLE[name]
            tb, mb = _binned_min(t, margins[name])
            mid.step(tb, mb, where="post", color=colour, lw=1.0, label=label)
    mid.axhline(0.0, color="0.3", lw=0.8)
    mid.set_ylabel("margin [rad/s²]\n(smallest per bin)")
    _beside(mid)
    low.semilogy(t, np.where(e_norm > 0.0, e_norm, np.nan), "b-", lw=0.9, label="measured ‖e‖")
    for (label, values), colour in zip(bounds, ("tab:red", "tab:pink"), strict=False):
        low.semilogy(t, values, "-", color=colour, lw=1.4, label=label)
    drawn = [e_norm, *(values for _, values in bounds)]
    top_e = max((float(np.nanmax(v)) for v in drawn if np.any(np.isfinite(v))), default=None)
    floor = error_floor(t, e_norm, 1.0 if holds_from is None else holds_from)
    log_error(low, floor, top_e, label="‖e‖ [rad]")
    low.set_xlabel("t [s] (linear to 1 s, logarithmic beyond)")
    _beside(low)
    fails = _fail_spans(t, margins, r_t)
    for ax in axes:
        for a, b in fails:
            ax.axvspan(a, b, color="tab:red", alpha=0.12, lw=0)
        if holds_from is not None:
            ax.axvline(holds_from, color="k", ls="--", lw=0.9)
        ax.grid(True, alpha=0.3)
        if t[-1] > 2.0:
            ax.set_xscale("symlog", linthresh=1.0, linscale=1.0)
        ax.set_xlim(t[0], t[-1])
    if holds_from is None:
        title = "Theorem 1: not certified (some condition fails at the end)"
    else:
        title = f"Theorem 1: certified from t = {holds_from:.3g} s with r = {r:.3g} 1/s"
    fig.suptitle(title + "; shaded: a condition fails")
    return fig


def _beside(ax: Any) -> None:
    """The legend of ``ax`` to its right, outside the data."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)


def _binned_min(t: np.ndarray, m: np.ndarray, bins: int = 400) -> tuple[np.ndarray, np.ndarray]:
    """The smallest of ``m`` in each of about ``bins`` runs of samples, at each run's start."""
    size = max(1, t.size // bins)
    starts = np.arange(0, t.size, size)
    return t[starts], np.minimum.reduceat(m, starts)


def _fail_spans(
    t: np.ndarray, margins: Mapping[str, np.ndarray], r_t: np.ndarray
) -> list[tuple[float, float]]:
    """The ``[start, end]`` time spans [s] where ``r(t) <= 0`` or some margin is negative."""
    bad = r_t <= 0.0
    for name in ("robust", "disturbance"):
        if name in margins:
            bad = bad | (margins[name] < 0.0)
    if not bad.any():
        return []
    edges = np.flatnonzero(np.diff(np.concatenate(([0], bad.astype(np.int8), [0]))))
    last = t.size - 1
    pairs = zip(edges[::2], edges[1::2], strict=True)
    return [(float(t[a]), float(t[min(b, last)])) for a, b in pairs]
