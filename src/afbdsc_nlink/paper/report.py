"""``report.md`` of the reproduction: the metrics side by side, the claims, the errata, choices."""

from __future__ import annotations

import os
import platform
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InvalidInputError
from ..results import TrackingResult
from .certificate import certificate_section, figure_name
from .claims import C2_FRACTION, CLAIMS, E1_FACTOR, ClaimVerdict
from .preset import (
    CASES,
    METRICS,
    MODELS,
    PAPER_DT,
    SENSITIVITY_OFFSET,
    SMOOTH_CASE,
    SMOOTH_EPSILON,
)

__all__ = ["ReproductionReport", "render_report"]


@dataclass
class ReproductionReport:
    """What :func:`reproduce` computed and wrote.

    Attributes
    ----------
    out_dir : Path
        Where everything was written.
    horizon : float
        Simulated time of every run [s].
    models : tuple of str
        Plant models run.
    metrics : dict
        ``{model: {case: {metric: value}}}``, as in ``metrics.json``.
    smooth_metrics : dict
        ``{model: {case: {metric: value}}}`` of the smooth variant and of fig4 beside it.
    sensitivity_metrics : dict
        ``{model: {case: {metric: value}}}`` of the nudged reruns (empty if not run).
    verdicts : list of ClaimVerdict
        C1–C4 and E1 per model.
    run_time_s : float
        Wall time of the whole reproduction up to ``report.md`` [s].
    simulation_time_s : float
        Wall time of the simulations alone [s].
    run_times_s : dict
        ``{model: {case: seconds}}`` per run (measured inside the worker).
    workers : int
        Processes used.
    files : dict
        ``{label: path}`` of every file written.
    html : Path or None
        The fig4 (physical) animation, if written.
    notes : list of str
        Anything that was skipped, and why.
    certificates : dict
        ``{model: Certificate}`` of Fig. 4's run (:func:`~afbdsc_nlink.theorem.certify`).
    """

    out_dir: Path
    horizon: float
    models: tuple[str, ...]
    metrics: dict[str, dict[str, dict[str, Any]]]
    smooth_metrics: dict[str, dict[str, dict[str, Any]]]
    verdicts: list[ClaimVerdict]
    sensitivity_metrics: dict[str, dict[str, dict[str, Any]]]
    run_time_s: float
    simulation_time_s: float
    run_times_s: dict[str, dict[str, float]]
    workers: int
    files: dict[str, Path] = field(default_factory=dict)
    html: Path | None = None
    notes: list[str] = field(default_factory=list)
    certificates: dict[str, Any] = field(default_factory=dict)

    def verdict(self, claim: str, model: str) -> ClaimVerdict:
        """The verdict of ``claim`` (``C1`` … ``C4``, ``E1``) on ``model``."""
        for v in self.verdicts:
            if v.claim == claim and v.model == model:
                return v
        raise InvalidInputError(
            f"No verdict for claim {claim!r} on model {model!r}; claims {sorted(CLAIMS)}, "
            f"models {list(self.models)}"
        )


#: What each metric is, without its unit (for tables of ratios or relative changes).
_METRIC_NAMES = {
    "rmse": "RMSE, t ≥ 1 s",
    "max_abs_error": "max \\|e\\|, t ≥ 1 s",
    "max_abs_tau": "max \\|τ\\|, whole run",
    "tau_total_variation": "TV(τ), t ≥ 1 s",
    "theta_norm_final": "final ‖θ‖",
}
_METRIC_UNITS = {
    "rmse": " [rad]",
    "max_abs_error": " [rad]",
    "max_abs_tau": " [N·m]",
    "tau_total_variation": " [N·m]",
    "theta_norm_final": "",
}
#: What each metric is, with its unit (for tables of values).
_METRIC_LABELS = {k: _METRIC_NAMES[k] + _METRIC_UNITS[k] for k in _METRIC_NAMES}
#: C3 "holds, barely" when the 40 % / 20 % RMSE ratio is below this on some joint.
C3_BARELY = 1.1
#: Every figure the report can embed: ``{file: (alt text, what it shows)}``.
_FIGURES = {
    "fig4.png": ("Fig. 4", "Fig. 4, AFBDSC: tracking, |e|, τ and τ zoomed"),
    "fig5.png": ("Fig. 5", "Fig. 5, BAFC: tracking, |e|, τ and τ zoomed"),
    "fig6a.png": ("Fig. 6(a)", "Fig. 6(a), AFBDSC with 40 % model error"),
    "fig6b.png": ("Fig. 6(b)", "Fig. 6(b), AFBDSC with 40 % model error and k1 = 200"),
    "afbdsc_vs_bafc.png": ("AFBDSC vs BAFC", "Figs. 4 and 5 overlaid: |e|, start-up and zoomed τ"),
    "tracking_error.png": ("Tracking error", "|e| of every case, log scale"),
    "smooth_variant.png": ("sgn vs tanh", "sgn(s) against tanh(s/ε): τ zoomed and |e|"),
}


def _num(value: float) -> str:
    """The report's one number format: 3 significant digits, ``1.23e-04`` outside [0.01, 1e4)."""
    v = float(value)
    if v == 0.0 or not np.isfinite(v):
        return f"{v:g}"
    if 0.01 <= abs(v) < 1e4:
        return f"{v:#.3g}".rstrip(".")
    return f"{v:.2e}"


def _vec(values: Sequence[float] | np.ndarray) -> str:
    """``[1.23e-04, 5.60]``: a per-joint vector in :func:`_num`'s format."""
    return "[" + ", ".join(_num(v) for v in np.atleast_1d(values)) + "]"


def _pct(ratios: Sequence[float] | np.ndarray) -> str:
    """``+3.4 % / +4.9 %``: per-joint ratios as relative changes."""
    return " / ".join(f"{100.0 * (float(r) - 1.0):+.1f} %" for r in np.atleast_1d(ratios))


def _cell(value: Any) -> str:
    if isinstance(value, list):
        return " / ".join(_num(v) for v in value)
    return _num(value)


def _figure(report: ReproductionReport, *names: str) -> str:
    """Relative Markdown image links to the figures among ``names`` that were written."""
    return "\n\n".join(
        f"![{_FIGURES[n][0]}]({n})" for n in names if n in report.files and n in _FIGURES
    )


def _metrics_table(metrics: dict[str, dict[str, dict[str, Any]]], cases: Sequence[str]) -> str:
    models = list(metrics)
    head = "| case | metric (joint 1 / joint 2) | " + " | ".join(models) + " |"
    rule = "|---|---|" + "---|" * len(models)
    lines = [head, rule]
    for case in cases:
        for key in METRICS:
            cells = [_cell(metrics[m][case][key]) for m in models]
            lines.append(f"| `{case}` | {_METRIC_LABELS[key]} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _tau_peak_time(result: TrackingResult) -> float:
    k = int(np.argmax(np.abs(result.tau).max(axis=1)))
    return float(result.t[k])


def render_report(
    report: ReproductionReport, results: dict[tuple[str, str], TrackingResult]
) -> str:
    """``report.md``: metrics side by side, C1–C4 judged, errata E1–E5, choices, run time."""
    m = report.metrics
    models = list(report.models)
    lines: list[str] = []
    add = lines.append
    add("# Reproduction of Figs. 4–6 of the AFBDSC paper (IEEE Access, 2022)")
    add("")
    add(
        f"Generated by `afbdsc_nlink.paper.reproduce` (afbdsc-nlink {_version()}, Python "
        f"{platform.python_version()}, numpy {np.__version__}). Every number below is computed "
        "from the runs saved in `runs/<model>/<case>.npz`; `metrics.json` holds them all."
    )
    add("")
    add(
        f"**Run time:** {_num(report.run_time_s)} s for the whole reproduction "
        f"({len(report.models) * len(next(iter(report.run_times_s.values())))} runs of "
        f"{report.horizon:g} s at 1 kHz, figures and files), of which "
        f"{_num(report.simulation_time_s)} s of simulation on {report.workers} worker "
        f"process{'es' if report.workers > 1 else ''} ({os.cpu_count()} CPUs)."
    )
    add("")
    add("## Protocol (docs/protocol.md)")
    add("")
    add(
        "Table 1 arm (l1 = 1 m, l2 = 0.5 m, m1 = 1 kg, m2 = 0.5 kg, g = 9.8 m/s², point masses "
        "at the tips, vertical plane, q from the horizontal). True plant (1 + δ)(M0 q̈ + h0) = "
        "τ + M0(q) d(t) with δ = 0.2 (0.4 for Fig. 6) and d = 0.5 [sin 2t, sin 2t]ᵀ evaluated at "
        "every RK4 stage. q_d = [0.3 sin t, 0.5 sin t]ᵀ. Gains d0 = 1, σ1 = σ2 = 2, k1 = 100 "
        "(200 in Fig. 6(b)), k2 = 25, τ_f = 0.04 s, Γ = 0.01 for all four weight vectors. "
        "Coupled networks of 5⁴ = 625 rules, the paper's sets (centres ±π/6, ±π/12, 0; width "
        "π/24), θ(0) = 0. Control period 1 ms, torque held, one classic RK4 step per period, "
        "q̈ for φ̂² = (q̇_k − q̇_{k−1})/dt (0 at k = 0), α and θ by forward Euler after u, "
        f"q(0) = q̇(0) = 0, horizon {report.horizon:g} s."
    )
    add("")
    add(
        "Models: **printed** = the paper's printed M0 and h0 (the controller's nominal model, "
        "and × (1 + δ) the plant); **physical** = the Table 1 URDF through Pinocchio (CRBA, "
        "RNEA, ABA), nominal and × (1 + δ) plant likewise."
    )
    add("")
    add("## Metrics, both models side by side")
    add("")
    add(_metrics_table(m, [c.name for c in CASES]))
    add("")
    if "tracking_error.png" in report.files:
        add(
            "The tracking error of every case above (log scale, metrics window right of the "
            "vertical line at t = 1 s):"
        )
        add("")
        add(_figure(report, "tracking_error.png"))
        add("")
    add("## The paper's claims")
    add("")
    add(
        "Each claim is judged per model by the criterion stated; **holds** or **does not "
        "hold** is decided by the numbers given, nothing else."
    )
    add("")
    for claim in ("C1", "C2", "C3", "C4"):
        add(f"### {claim}: {CLAIMS[claim][0]}")
        add("")
        add(f"Criterion: {CLAIMS[claim][1]}.")
        add("")
        for model in models:
            add(f"- {model}: {_claim_line(report, claim, model)}.")
        add("")
        figs = _figure(report, *_CLAIM_FIGURES[claim])
        if figs:
            add(figs)
            add("")
    add(_claims_comment(report))
    add("")
    add("## Errata (docs/errata.md) and what each does to the numbers")
    add("")
    add(_errata(report, results))
    add("")
    if report.certificates:
        add("## Theorem 1 along Fig. 4's run: what the proof guarantees for these gains")
        add("")
        add(certificate_section(report.certificates, report.files))
        add("")
    if report.smooth_metrics:
        add("## Smooth variant: boundary-layer robust term")
        add("")
        add(_smooth(report))
        add("")
    if report.sensitivity_metrics:
        add("## Sensitivity: how far two correct implementations can agree")
        add("")
        add(_sensitivity(report))
        add("")
    add("## Choices the paper leaves open")
    add("")
    for choice in _choices(report):
        add(f"- {choice}")
    add("")
    add("## Files")
    add("")
    for label, path in report.files.items():
        if label.count("/") == 1 and not label.endswith(".json"):
            continue  # the npz files, listed once below
        rel = Path(path).relative_to(report.out_dir).as_posix()
        what = _FIGURES[rel][1] if rel in _FIGURES else _FILE_NOTES.get(rel, "")
        add(f"- [`{rel}`]({rel})" + (f": {what}" if what else ""))
    add("- `runs/<model>/<case>.npz`: every run (`TrackingResult.load`), cases " +
        ", ".join(f"`{c}`" for c in next(iter(report.run_times_s.values()))))  # fmt: skip
    if report.notes:
        add("")
        add("## Notes")
        add("")
        for note in report.notes:
            add(f"- {note}")
    add("")
    add("## Run times per run [s]")
    add("")
    add("| case | " + " | ".join(models) + " |")
    add("|---|" + "---|" * len(models))
    for case in next(iter(report.run_times_s.values())):
        add(f"| `{case}` | " + " | ".join(f"{_num(report.run_times_s[x][case])}" for x in models)
            + " |")  # fmt: skip
    add("")
    return "\n".join(lines)


#: What the other files hold.
_FILE_NOTES = {
    "metrics.json": "every metric of the table above, full precision",
    "smooth_variant.json": "the metrics of the smooth variant and of fig4 beside it",
    "sensitivity.json": "the metrics of the nudged reruns",
    "report.md": "this report",
    "fig4_two_link.html": "the fig4 physical run, animated (meshcat)",
    **{
        figure_name(m): f"Theorem 1 along the fig4 {m} run: the margins and the bound on ‖e‖"
        for m in MODELS
    },
}
#: The figures beside each claim's numbers.
_CLAIM_FIGURES = {
    "C1": ("afbdsc_vs_bafc.png", "fig4.png", "fig5.png"),
    "C2": (),  # the overlay above shows both (zoomed τ and start-up τ rows)
    "C3": ("fig6a.png",),
    "C4": ("fig6b.png",),
}


def _claim_line(report: ReproductionReport, claim: str, model: str) -> str:
    """``**holds** (+3.4 % / +4.9 %). RMSE …``: the verdict, its margin and its numbers.

    The verdict is :func:`~afbdsc_nlink.paper.claims.judge_claims`'; the numbers are printed
    here, in the report's format, from the same metrics.
    """
    v = report.verdict(claim, model)
    mm = report.metrics[model]

    def a(case: str, key: str) -> np.ndarray:
        return np.asarray(mm[case][key], dtype=float)

    rmse4, rmse5 = a("fig4_afbdsc", "rmse"), a("fig5_bafc", "rmse")
    rmse6a = a("fig6a_afbdsc_40", "rmse")
    rmse6b = a("fig6b_afbdsc_40_k1_200", "rmse")
    word = "**holds**" if v.holds else "**does not hold**"
    if claim == "C1":
        ratio = rmse4 / rmse5
        return (
            f"{word} (AFBDSC/BAFC {_vec(ratio)}). RMSE AFBDSC {_vec(rmse4)} rad vs BAFC "
            f"{_vec(rmse5)} rad"
        )
    if claim == "C2":
        tv4, tv5 = (
            a("fig4_afbdsc", "tau_total_variation"),
            a("fig5_bafc", "tau_total_variation"),
        )
        t4, t5 = a("fig4_afbdsc", "max_abs_tau"), a("fig5_bafc", "max_abs_tau")
        return (
            f"{word} (TV ratio AFBDSC/BAFC {_vec(tv4 / tv5)}). TV(τ) AFBDSC {_vec(tv4)} N·m vs "
            f"BAFC {_vec(tv5)} N·m; beside it, max |τ| {_vec(t4)} vs {_vec(t5)} N·m (ratio "
            f"{_vec(t4 / t5)})"
        )
    if claim == "C3":
        ratio = rmse6a / rmse4
        if v.holds and float(ratio.min()) < C3_BARELY:
            word = "**holds, barely**"
        return (
            f"{word} ({_pct(ratio)}). RMSE 40 % {_vec(rmse6a)} rad vs 20 % {_vec(rmse4)} rad "
            f"(ratio {_vec(ratio)})"
        )
    if claim == "C4":
        ratio = rmse6b / rmse6a
        back = bool(np.all(rmse6b <= rmse4))
        return (
            f"{word} ({_pct(ratio)}). RMSE k1 = 200 {_vec(rmse6b)} rad vs k1 = 100 "
            f"{_vec(rmse6a)} rad; back to the 20 % level {_vec(rmse4)} rad on every joint: "
            f"{'yes' if back else 'no'}"
        )
    return f"{word}. {v.evidence}"  # pragma: no cover - every claim is handled above


def _e1_evidence(report: ReproductionReport, model: str) -> str:
    mm = report.metrics[model]
    bad, good = mm["printed_adaptation_sign"], mm["fig4_afbdsc"]
    emax_bad = np.asarray(bad["max_abs_error"], dtype=float)
    emax_good = np.asarray(good["max_abs_error"], dtype=float)
    ratio = float(emax_bad.max() / emax_good.max())
    return (
        f"max |e| printed sign {_vec(emax_bad)} rad vs corrected {_vec(emax_good)} rad, "
        f"worst-joint ratio {_num(ratio)}; final ‖θ‖ {_num(bad['theta_norm_final'])} vs "
        f"{_num(good['theta_norm_final'])}"
    )


def _version() -> str:
    from .._version import __version__

    return __version__


def _claims_comment(report: ReproductionReport) -> str:
    held = {
        c: [mm for mm in report.models if report.verdict(c, mm).holds]
        for c in ("C1", "C2", "C3", "C4")
    }
    parts = []
    for c, ok in held.items():
        barely = [mm for mm in ok if "barely" in _claim_line(report, c, mm)]
        if len(ok) == len(report.models):
            parts.append(f"{c} holds on every model")
            if barely:
                parts[-1] += f" (barely on {', '.join(barely)})"
        elif ok:
            parts.append(f"{c} holds only on {', '.join(ok)}")
        else:
            parts.append(f"{c} holds on no model")
    text = (
        "In short: " + "; ".join(parts) + ". Where a claim fails it fails in our numbers "
        "under the protocol above; the paper gives no numbers of its own to compare with, "
        "only figures."
    )
    if not held["C1"]:
        text += (
            " A likely reason for C1 (our reading, not a measured fact): BAFC differentiates "
            "x̄₂ exactly (α̇ = −k1(q̇ − q̇_d) + q̈_d), while the DSC filter replaces that by "
            "(x̄₂ − α)/τ_f, a first-order lag of τ_f = 0.04 s; the DSC's advantage is "
            "algebraic (no analytic derivative), not accuracy."
        )
    if not held["C2"]:
        text += (
            " On C2, what the filter does reduce is the start-up peak (max |τ| about halved, "
            "see the ratio above); the sampling-rate chattering after 1 s, which comes from "
            "sgn(s) (E5), is nearly the same for both controllers."
        )
    return text


def _errata(report: ReproductionReport, results: dict[tuple[str, str], TrackingResult]) -> str:
    out: list[str] = []
    m = report.metrics
    models = list(report.models)

    e1 = []
    for model in models:
        v = report.verdict("E1", model)
        word = "clearly worse" if v.holds else "not clearly worse"
        e1.append(f"{model}: {word} ({_e1_evidence(report, model)})")
    out.append(
        "- **E1, adaptation sign.** Eq. 26 prints θ̇ = −Γ⁻¹ s ψ; with θ̃ = θ* − θ (eq. 15) and "
        "u = −φ̂ … (eq. 25) the Lyapunov argument (eq. 32) needs θ̇ = +Γ⁻¹ s ψ, which every "
        f"case but `printed_adaptation_sign` uses. Criterion: {CLAIMS['E1'][1]}. "
        + "; ".join(e1)
        + "."
    )
    out.append(
        "- **E2, typos in the proof.** Eq. 30 writes −q̇_d for −q̈_d, eq. 32 ψ²(q, q̇) for "
        "ψ²(q, q̈). The controller implements eqs. 20–26 (and eq. 33), which are right, so E2 "
        "changes no number here; it matters only to someone deriving α̇ from eq. 30."
    )
    if len(models) == 2 and set(models) == set(MODELS):
        p, f = m["printed"]["fig4_afbdsc"], m["physical"]["fig4_afbdsc"]
        out.append(
            "- **E3, the printed h0 is not the Table 1 arm.** Its joint-1 Coriolis term has "
            "q̇2(q̇1 + q̇2) for q̇2(2q̇1 + q̇2), its gravity is (m1 + m2) g cos q2 on joint 1 and "
            "nothing on joint 2. The printed column runs the paper's (wrong) model as plant and "
            "nominal model, the physical column the real arm. On fig4 it changes RMSE from "
            f"{_vec(p['rmse'])} (printed) to {_vec(f['rmse'])} rad "
            f"(physical), max |τ| from {_vec(p['max_abs_tau'])} to {_vec(f['max_abs_tau'])} "
            f"N·m and the final ‖θ‖ from {_num(p['theta_norm_final'])} to "
            f"{_num(f['theta_norm_final'])}. E1's loss of tracking shows on the printed model "
            "only (see E1)."
        )
    else:
        out.append(
            "- **E3, the printed h0 is not the Table 1 arm.** Run both models to see its "
            "effect side by side."
        )
    peaks = ", ".join(
        f"{model}: at t = {_num(_tau_peak_time(results[(model, 'fig4_afbdsc')]))} s "
        f"(fig4), {_num(_tau_peak_time(results[(model, 'fig5_bafc')]))} s (fig5)"
        for model in models
    )
    out.append(
        "- **E4, initial state and horizon not given.** We start at q(0) = q̇(0) = 0 "
        f"and run {report.horizon:g} s. Since q̇_d(0) = [0.3, 0.5] rad/s, the arm starts with a "
        "velocity error, and the largest torque of each run comes from that transient "
        f"({peaks}): max |τ| is a property of this choice, which is why the error and chattering "
        "metrics start at t = 1 s."
    )
    e5 = []
    for model in models:
        tv = np.asarray(m[model]["fig4_afbdsc"]["tau_total_variation"])
        per = tv / max(1, round((report.horizon - 1.0) / PAPER_DT))
        e5.append(
            f"{model}: TV(τ) after 1 s = {_vec(tv)} N·m, i.e. a mean |τ_(k+1) − τ_k| of "
            f"{_vec(per)} N·m per 1 ms sample"
        )
    out.append(
        "- **E5, chattering.** With sgn(s) and gain d0 + σ1 + σ2 = 5 rad/s², u jumps by up to "
        "10 rad/s² whenever s changes sign, which it does at the sampling rate once s is "
        "small: " + "; ".join(e5) + ". See the smooth variant below."
    )
    return "\n".join(out)


def _smooth(report: ReproductionReport) -> str:
    out = [
        f"`{SMOOTH_CASE.name}`: fig4 with tanh(s/ε), ε = {SMOOTH_EPSILON} rad/s, in place of "
        "sgn(s); everything else identical. ε is chosen, not tuned: with ρ = 5 rad/s² the "
        f"linearised surface loop contracts s by dt·(k2 + ρ/ε) = "
        f"{_num(PAPER_DT * (25.0 + 5.0 / SMOOTH_EPSILON))} per period (< 1: no overshoot).",
        "",
        "| model | metric (joint 1 / joint 2) | sgn(s) (fig4) | tanh(s/ε) | ratio tanh/sgn |",
        "|---|---|---|---|---|",
    ]
    for model, cases in report.smooth_metrics.items():
        a, b = cases["fig4_afbdsc"], cases[SMOOTH_CASE.name]
        for key in ("rmse", "max_abs_error", "tau_total_variation"):
            ratio = np.asarray(b[key]) / np.asarray(a[key])
            out.append(
                f"| {model} | {_METRIC_LABELS[key]} | {_cell(a[key])} | {_cell(b[key])} | "
                f"{_vec(ratio)} |"
            )
    verdicts = []
    for model, cases in report.smooth_metrics.items():
        a, b = cases["fig4_afbdsc"], cases[SMOOTH_CASE.name]
        tv_ratio = np.asarray(a["tau_total_variation"]) / np.asarray(b["tau_total_variation"])
        rmse_ratio = np.asarray(b["rmse"]) / np.asarray(a["rmse"])
        verdicts.append(
            f"{model}: chattering falls by a factor {_vec(tv_ratio)} "
            f"({_vec(np.log10(tv_ratio))} orders of magnitude) while the RMSE changes by a factor "
            f"{_vec(rmse_ratio)}"
        )
    out.append("")
    out.append("; ".join(verdicts) + ".")
    figs = _figure(report, "smooth_variant.png")
    if figs:
        out += ["", figs]
    return "\n".join(out)


def _sensitivity(report: ReproductionReport) -> str:
    out = [
        f"fig4 and the printed-sign run again, with q1(0) = {SENSITIVITY_OFFSET:g} rad instead "
        "of 0 — a difference of the size rounding makes when the same protocol is coded "
        "differently (another order of sums, a linear solve instead of ABA). The relative "
        "change of each metric, |nudged − original| / |original|, per joint:",
        "",
        "| model | case | " + " | ".join(_METRIC_NAMES[k] for k in METRICS) + " |",
        "|---|---|" + "---|" * len(METRICS),
    ]
    pairs = (
        ("fig4_afbdsc", "fig4_afbdsc_nudged"),
        ("printed_adaptation_sign", "printed_adaptation_sign_nudged"),
    )
    for model, cases in report.sensitivity_metrics.items():
        for base, nudged in pairs:
            a, b = report.metrics[model][base], cases[nudged]
            cells = []
            for key in METRICS:
                x, y = np.atleast_1d(a[key]), np.atleast_1d(b[key])
                rel = np.abs(y - x) / np.maximum(np.abs(x), 1e-300)
                cells.append(" / ".join(_num(r) for r in rel))
            out.append(f"| {model} | `{base}` | " + " | ".join(cells) + " |")
    out.append("")
    growth = []
    for model, cases in report.sensitivity_metrics.items():
        for base, nudged in pairs:
            a, b = report.metrics[model][base], cases[nudged]
            rel = max(
                float(np.max(np.abs(np.atleast_1d(b[k]) - np.atleast_1d(a[k]))
                             / np.maximum(np.abs(np.atleast_1d(a[k])), 1e-300)))
                for k in METRICS
            )  # fmt: skip
            growth.append(f"{model}/{base}: {_num(rel)}")
    out.append(
        f"Largest relative change per run: {'; '.join(growth)}. Where it stays near "
        f"{SENSITIVITY_OFFSET:g} the loop forgets small differences and two implementations "
        "should agree to many digits; where it is orders larger the loop amplifies them "
        "(sgn(s) switching, and φ̂² fed by a finite-difference acceleration that depends on "
        "the last torque), so compare those metrics with a relative tolerance of that order, "
        "not digit by digit. An unstable run (the printed sign) is reproducible only "
        "qualitatively: error and ‖θ‖ growing by orders of magnitude. Runs of this code are "
        "deterministic: serial and parallel runs give identical bits."
    )
    return "\n".join(out)


def _choices(report: ReproductionReport) -> list[str]:
    steps = round(report.horizon / PAPER_DT)
    return [
        f"Samples k = 0 … {steps} (t_k = k · 1 ms) are logged; the torque of the last sample "
        f"(t = {report.horizon:g} s) is computed and counted in the metrics but never applied.",
        'The window "t ≥ 1 s" is inclusive: the sample at t = 1.000 s is in it. RMSE and max '
        "|e| are over the window's samples; TV(τ) = Σ|τ_(k+1) − τ_k| over consecutive pairs "
        "both in the window; max |τ| over the whole run, t = 0 included.",
        "‖θ‖ = sqrt(‖θ¹‖_F² + ‖θ²‖_F²), the Frobenius norm over both networks' weight "
        'matrices (2 joints × 625 rules each); "final" is after the update at the last '
        "sample.",
        "The four inputs of the coupled networks are ordered (q1, q2, q̇1, q̇2) for φ̂¹ and "
        "(q1, q2, q̈1, q̈2) for φ̂², the first input varying slowest over the 625 rules. The "
        "order does not change any number: θ(0) = 0 and the law is rule-wise, so another "
        "order only permutes θ.",
        "Γ = 0.01 enters the law as Γ⁻¹: θ̇ = (1/0.01) s ψ, per joint and network.",
        "sgn(0) = 0; α(0) = x̄₂(0) (so α̇ = 0 at k = 0); BAFC uses α = x̄₂ and the analytic "
        "α̇ = −k1(q̇ − q̇_d) + q̈_d, with the same gains and networks as the AFBDSC (τ_f unused).",
        "The printed h0 keeps its gravity term (m1 + m2) g cos q2 with no length factor, exactly "
        "as printed; g = 9.8 m/s² (Table 1 gives none).",
        "The plant with δM = δh = δ is integrated as q̈ = M0⁻¹(τ/(1 + δ) − h0) + d/(1 + δ), "
        "which is (1 + δ)(M0 q̈ + h0) = τ + M0 d exactly.",
        f"Smooth variant: tanh (not sat), ε = {SMOOTH_EPSILON} rad/s.",
        f"C2's \"much less\" is read as at most {C2_FRACTION:g} × BAFC's total variation on "
        f'every joint; E1\'s "clearly worse" as a worst-joint max |e| at least {E1_FACTOR:g} × '
        "the corrected sign's.",
        "A run whose |q| [rad] or |q̇| [rad/s] exceeded 10⁴ would be stopped and reported as "
        "diverged "
        + ("(none did)." if not any("diverged" in n for n in report.notes) else "(see Notes)."),
    ]
