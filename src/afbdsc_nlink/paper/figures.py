"""The figures of the paper reproduction (matplotlib's object API: no backend is set).

* ``fig4.png`` … ``fig6b.png``: laid out as the paper's Figs. 4–6, (a) trajectory tracking,
  ``q`` and ``q_d`` per joint, and (b) control input ``τ`` per joint; one column per plant
  model (``printed``, ``physical``).
* ``tracking_error.png``: ``|e|`` per joint on a log scale, every case overlaid (the paper
  has no such figure, and it is what decides claims C1, C3 and C4).
* ``smooth_variant.png``: ``sgn(s)`` against ``tanh(s/ε)``: the torque over a short window
  and the tracking error.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

from ..results import TrackingResult
from ..views.plots import subplots

if TYPE_CHECKING:  # pragma: no cover
    from .preset import PaperCase

__all__ = ["plot_paper_figure", "plot_smooth_variant", "plot_tracking_errors", "write_all"]

_MODEL_TITLES = {"printed": "printed M0, h0", "physical": "Table 1 URDF (Pinocchio)"}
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


def _save(fig: Figure, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=_DPI)
    return path


def plot_paper_figure(results: Mapping[str, TrackingResult], path: str | Path, title: str) -> Path:
    """One of Figs. 4–6: rows (a) ``q``, ``q_d`` [rad] per joint, (b) ``τ`` [N·m] per joint.

    Parameters
    ----------
    results : mapping model name -> TrackingResult
        One column per plant model.
    path : path
        PNG to write.
    title : str
        Figure title.
    """
    models = list(results)
    n = next(iter(results.values())).n
    fig, axes = subplots(
        2 * n, len(models), figsize=(5.6 * len(models), 2.0 * 2 * n + 0.8), squeeze=False,
        sharex=True,
    )  # fmt: skip
    for col, model in enumerate(models):
        res = results[model]
        for i in range(n):
            ax = axes[i, col]
            ax.plot(*_m4(res.t, res.q_d[:, i]), color="k", ls="--", lw=1.4, label=f"q_d{i + 1}")
            ax.plot(
                *_m4(res.t, res.q[:, i]), color=_JOINT_COLOURS[i % 2], lw=0.9, label=f"q{i + 1}"
            )
            ax.set_ylabel(f"q{i + 1} [rad]")
            ax.legend(loc="upper right", fontsize=7, ncol=2)
            axu = axes[n + i, col]
            axu.plot(*_m4(res.t, res.tau[:, i]), color=_JOINT_COLOURS[i % 2], lw=0.3)
            axu.set_ylabel(f"τ{i + 1} [N·m]")
            # The start-up transient (E4) dwarfs the rest; show it clipped, say so.
            steady = res.tau[res.t >= 1.0, i] if np.any(res.t >= 1.0) else res.tau[:, i]
            lo, hi = float(steady.min()), float(steady.max())
            pad = 0.15 * (hi - lo) + 1e-9
            axu.set_ylim(lo - pad, hi + pad)
            peak = float(np.abs(res.tau[:, i]).max())
            if peak > hi + pad or -peak < lo - pad:
                axu.text(
                    0.99, 0.03, f"clipped: max |τ{i + 1}| = {peak:.3g} N·m near t = 0",
                    transform=axu.transAxes, ha="right", va="bottom", fontsize=7,
                )  # fmt: skip
        axes[0, col].set_title(f"(a) trajectory tracking — {_MODEL_TITLES.get(model, model)}")
        axes[n, col].set_title(f"(b) control input — {_MODEL_TITLES.get(model, model)}")
        axes[-1, col].set_xlabel("t [s]")
        if "diverged_at" in res.info:
            axes[0, col].text(
                0.5, 0.5, f"diverged at t = {res.info['diverged_at']:.3f} s",
                transform=axes[0, col].transAxes, ha="center", color="red",
            )  # fmt: skip
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, Path(path))


def plot_tracking_errors(
    results: Mapping[tuple[str, str], TrackingResult],
    models: Sequence[str],
    cases: Sequence[PaperCase],
    path: str | Path,
) -> Path:
    """``|e_i(t)|`` [rad], log scale: rows are joints, columns models, lines cases."""
    n = results[(models[0], cases[0].name)].n
    fig, axes = subplots(
        n, len(models), figsize=(6.0 * len(models), 3.0 * n + 0.8), squeeze=False,
        sharex=True, sharey="row",
    )  # fmt: skip
    for col, model in enumerate(models):
        for i in range(n):
            ax = axes[i, col]
            for case in cases:
                res = results[(model, case.name)]
                colour, ls = _CASE_STYLES.get(case.name, (None, "-"))
                ax.semilogy(
                    *_m4(res.t, np.abs(res.e[:, i]) + 1e-12), color=colour, ls=ls, lw=0.7,
                    label=case.name,
                )  # fmt: skip
            ax.axvline(1.0, color="k", lw=0.6, alpha=0.5)
            ax.set_ylabel(f"|e{i + 1}| [rad]")
            ax.set_ylim(1e-7, None)
            ax.grid(True, which="both", alpha=0.25)
        axes[0, col].set_title(f"tracking error — {_MODEL_TITLES.get(model, model)}")
        axes[-1, col].set_xlabel("t [s]  (metrics use t ≥ 1 s, right of the vertical line)")
    axes[0, 0].legend(fontsize=7, loc="upper right", ncol=2)
    fig.tight_layout()
    return _save(fig, Path(path))


def plot_smooth_variant(
    results: Mapping[tuple[str, str], TrackingResult],
    models: Sequence[str],
    sign_case: str,
    smooth_case: str,
    path: str | Path,
    window: tuple[float, float] = (10.0, 10.5),
) -> Path:
    """``sgn(s)`` against ``tanh(s/ε)``: τ per joint over ``window`` [s], and ``|e|``."""
    n = results[(models[0], sign_case)].n
    fig, axes = subplots(
        n + 1, len(models), figsize=(6.0 * len(models), 2.6 * (n + 1) + 0.6), squeeze=False
    )
    for col, model in enumerate(models):
        a, b = results[(model, sign_case)], results[(model, smooth_case)]
        lo, hi = window
        if a.t[-1] < hi:  # short horizons: the last half second
            lo, hi = max(0.0, a.t[-1] - 0.5), a.t[-1]
        sel = (a.t >= lo) & (a.t <= hi)
        for i in range(n):
            ax = axes[i, col]
            ax.plot(a.t[sel], a.tau[sel, i], color="tab:orange", lw=0.6, label="sgn(s) (paper)")
            ax.plot(b.t[sel], b.tau[sel, i], color="black", lw=1.0, label="tanh(s/ε)")
            ax.set_ylabel(f"τ{i + 1} [N·m]")
            ax.set_xlabel("t [s]")
            ax.legend(fontsize=7, loc="upper right")
        ax = axes[n, col]
        for res, colour, label in ((a, "tab:orange", "sgn"), (b, "black", "tanh")):
            for i in range(n):
                ax.semilogy(
                    *_m4(res.t, np.abs(res.e[:, i]) + 1e-12), color=colour, lw=0.6,
                    ls="-" if i == 0 else "--", label=f"|e{i + 1}| {label}",
                )  # fmt: skip
        ax.set_ylim(1e-7, None)
        ax.set_ylabel("|e| [rad]")
        ax.set_xlabel("t [s]")
        ax.legend(fontsize=7, loc="upper right", ncol=2)
        axes[0, col].set_title(
            f"control input, t in [{lo:g}, {hi:g}] s — {_MODEL_TITLES.get(model, model)}"
        )
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    fig.suptitle("Robust term: sgn(s) (paper) vs boundary layer tanh(s/ε)")
    fig.tight_layout()
    return _save(fig, Path(path))


def write_all(
    results: Mapping[tuple[str, str], TrackingResult],
    models: Sequence[str],
    cases: Sequence[PaperCase],
    out: Path,
) -> dict[str, Path]:
    """Write every figure of the reproduction into ``out``; returns ``{file name: path}``."""
    files: dict[str, Path] = {}
    for case in cases:
        if case.figure is None:
            continue
        name = f"{case.figure}.png"
        files[name] = plot_paper_figure(
            {m: results[(m, case.name)] for m in models}, out / name, case.title
        )
    paper_cases = [c for c in cases if c.robust == "sign" and c.q1_offset == 0.0]
    files["tracking_error.png"] = plot_tracking_errors(
        results, models, paper_cases, out / "tracking_error.png"
    )
    smooth = [c for c in cases if c.robust != "sign"]
    if smooth:
        files["smooth_variant.png"] = plot_smooth_variant(
            results, models, "fig4_afbdsc", smooth[0].name, out / "smooth_variant.png"
        )
    return files
