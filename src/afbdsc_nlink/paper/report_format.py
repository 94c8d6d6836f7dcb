"""How ``report.md`` writes numbers, vectors, tables of metrics and its figures."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..results import TrackingResult
from .preset import (
    METRICS,
)

if TYPE_CHECKING:
    from .outcome import ReproductionReport

__all__ = [
    "C3_BARELY",
    "FIGURES",
    "METRIC_LABELS",
    "METRIC_NAMES",
    "METRIC_UNITS",
    "cell",
    "figure",
    "metrics_table",
    "num",
    "pct",
    "tau_peak_time",
    "vec",
]

#: What each metric is, without its unit (for tables of ratios or relative changes).
METRIC_NAMES = {
    "rmse": "RMSE, t ≥ 1 s",
    "max_abs_error": "max \\|e\\|, t ≥ 1 s",
    "max_abs_tau": "max \\|τ\\|, whole run",
    "tau_total_variation": "TV(τ), t ≥ 1 s",
    "theta_norm_final": "final ‖θ‖",
}
METRIC_UNITS = {
    "rmse": " [rad]",
    "max_abs_error": " [rad]",
    "max_abs_tau": " [N·m]",
    "tau_total_variation": " [N·m]",
    "theta_norm_final": "",
}
#: What each metric is, with its unit (for tables of values).
METRIC_LABELS = {k: METRIC_NAMES[k] + METRIC_UNITS[k] for k in METRIC_NAMES}
#: C3 "holds, barely" when the 40 % / 20 % RMSE ratio is below this on some joint.
C3_BARELY = 1.1
#: Every figure the report can embed: ``{file: (alt text, what it shows)}``.
FIGURES = {
    "fig4.png": ("Fig. 4", "Fig. 4, AFBDSC: tracking, |e|, τ and τ zoomed"),
    "fig5.png": ("Fig. 5", "Fig. 5, BAFC: tracking, |e|, τ and τ zoomed"),
    "fig6a.png": ("Fig. 6(a)", "Fig. 6(a), AFBDSC with 40 % model error"),
    "fig6b.png": ("Fig. 6(b)", "Fig. 6(b), AFBDSC with 40 % model error and k1 = 200"),
    "afbdsc_vs_bafc.png": ("AFBDSC vs BAFC", "Figs. 4 and 5 overlaid: |e|, start-up and zoomed τ"),
    "tracking_error.png": ("Tracking error", "|e| of every case, log scale"),
    "smooth_variant.png": ("sgn vs tanh", "sgn(s) against tanh(s/ε): τ zoomed and |e|"),
}


def num(value: float) -> str:
    """The report's one number format: 3 significant digits, ``1.23e-04`` outside [0.01, 1e4)."""
    v = float(value)
    if v == 0.0 or not np.isfinite(v):
        return f"{v:g}"
    if 0.01 <= abs(v) < 1e4:
        return f"{v:#.3g}".rstrip(".")
    return f"{v:.2e}"


def vec(values: Sequence[float] | np.ndarray) -> str:
    """``[1.23e-04, 5.60]``: a per-joint vector in :func:`num`'s format."""
    return "[" + ", ".join(num(v) for v in np.atleast_1d(values)) + "]"


def pct(ratios: Sequence[float] | np.ndarray) -> str:
    """``+3.4 % / +4.9 %``: per-joint ratios as relative changes."""
    return " / ".join(f"{100.0 * (float(r) - 1.0):+.1f} %" for r in np.atleast_1d(ratios))


def cell(value: Any) -> str:
    """A table cell: a list as a vector, a number in a few digits."""
    if isinstance(value, list):
        return " / ".join(num(v) for v in value)
    return num(value)


#: The formats the reproduction's figures may be written in; the report names them ``.png``.
FIGURE_SUFFIXES = (".png", ".pdf", ".svg")


def canonical(name: str) -> str:
    """A figure's file name as the report knows it (``fig4.pdf`` → ``fig4.png``)."""
    stem, dot, suffix = name.rpartition(".")
    return f"{stem}.png" if dot and f".{suffix}" in FIGURE_SUFFIXES else name


def written(files: Any, name: str) -> str | None:
    """The file written for figure ``name`` (``fig4.png``), in whichever format; None if none."""
    return next((label for label in files if canonical(label) == name), None)


def figure(report: ReproductionReport, *names: str) -> str:
    """Relative Markdown image links to the figures among ``names`` that were written."""
    links = []
    for n in names:
        label = written(report.files, n)
        if label is not None and n in FIGURES:
            links.append(f"![{FIGURES[n][0]}]({label})")
    return "\n\n".join(links)


def metrics_table(metrics: dict[str, dict[str, dict[str, Any]]], cases: Sequence[str]) -> str:
    """The markdown table of every metric of ``cases``, the models side by side."""
    models = list(metrics)
    head = "| case | metric (joint 1 / joint 2) | " + " | ".join(models) + " |"
    rule = "|---|---|" + "---|" * len(models)
    lines = [head, rule]
    for case in cases:
        for key in METRICS:
            cells = [cell(metrics[m][case][key]) for m in models]
            lines.append(f"| `{case}` | {METRIC_LABELS[key]} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def tau_peak_time(result: TrackingResult) -> float:
    """The time [s] of the largest |τ| of a run, over every joint."""
    k = int(np.argmax(np.abs(result.tau).max(axis=1)))
    return float(result.t[k])
