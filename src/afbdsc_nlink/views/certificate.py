"""The figure of a Theorem 1 certificate: the margins over time and the bound on ``‖e‖``."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

from .plots import subplots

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
) -> Figure:
    """Three panels against ``t`` [s] (no pyplot: a :class:`~matplotlib.figure.Figure`).

    Top: the three bounds on ``r`` of eq. 37 [1/s] and ``r(t)``, their minimum (symlog).
    Middle: the robust and disturbance margins [rad/s²] (the smallest in each of about 400
    bins: the sign term chatters). Bottom: the measured ``‖e‖`` and the bounds [rad] (log).
    Shaded: where some condition fails; dashed: ``holds_from``. The time axis is linear to
    1 s and logarithmic beyond, so that a start-up transient is seen.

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
    """
    fig, axes = subplots(3, 1, figsize=(8.0, 8.2), sharex=True)
    top, mid, low = axes
    for name in ("k1", "k2", "filter"):
        label, colour = _STYLE[name]
        top.plot(t, margins[name], color=colour, lw=1.2, label=label)
    top.plot(t, r_t, "k:", lw=1.4, label="r(t) = their minimum")
    top.axhline(0.0, color="0.3", lw=0.8)
    top.set_yscale("symlog", linthresh=1.0)
    top.set_ylabel("bounds on r [1/s]")
    top.legend(loc="lower right", fontsize=8, ncol=2)
    for name in ("robust", "disturbance"):
        if name in margins:
            label, colour = _STYLE[name]
            tb, mb = _binned_min(t, margins[name])
            mid.step(tb, mb, where="post", color=colour, lw=1.0, label=label)
    mid.axhline(0.0, color="0.3", lw=0.8)
    mid.set_ylabel("margin [rad/s²]\n(smallest per bin)")
    low_y, high_y = mid.get_ylim()
    mid.set_ylim(low_y, high_y + 0.3 * (high_y - low_y))  # room for the legend above
    mid.legend(loc="upper center", fontsize=8, ncol=2)
    low.semilogy(t, np.where(e_norm > 0.0, e_norm, np.nan), "b-", lw=0.9, label="measured ‖e‖")
    for (label, values), colour in zip(bounds, ("tab:red", "tab:pink"), strict=False):
        low.semilogy(t, values, "-", color=colour, lw=1.4, label=label)
    low.set_ylabel("‖e‖ [rad]")
    low.set_xlabel("t [s] (linear to 1 s, logarithmic beyond)")
    low.legend(loc="center right", fontsize=8)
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
        title = "Theorem 1: not certified (some condition fails at the end; shaded: fails)"
    else:
        title = f"Theorem 1: certified from t = {holds_from:.3g} s with r = {r:.3g} 1/s"
    fig.suptitle(title + "\nshaded: a condition fails", fontsize=10)
    fig.tight_layout()
    return fig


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
