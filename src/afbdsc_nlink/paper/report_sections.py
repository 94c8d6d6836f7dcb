"""The sections of ``report.md`` beyond the tables.

The claims, the errata, the smooth variant, the sensitivity and the choices the paper leaves
open.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..results import TrackingResult
from .certificate import figure_name
from .claims import C2_FRACTION, CLAIMS, E1_FACTOR
from .preset import (
    METRICS,
    MODELS,
    PAPER_DT,
    SENSITIVITY_OFFSET,
    SMOOTH_CASE,
    SMOOTH_EPSILON,
)
from .report_format import (
    C3_BARELY,
    METRIC_LABELS,
    METRIC_NAMES,
    cell,
    figure,
    num,
    pct,
    tau_peak_time,
    vec,
)

if TYPE_CHECKING:
    from .outcome import ReproductionReport

__all__ = [
    "CLAIM_FIGURES",
    "FILE_NOTES",
    "choices",
    "claim_line",
    "claims_comment",
    "e1_evidence",
    "errata",
    "sensitivity",
    "smooth",
    "version",
]

#: What the other files hold.
FILE_NOTES = {
    "metrics.json": "every metric of the table above, full precision",
    "smooth_variant.json": "the metrics of the smooth variant and of fig4 beside it",
    "sensitivity.json": "the metrics of the nudged reruns",
    "baselines.json": "the metrics of Slotine–Li and sliding mode under Fig. 4's conditions",
    "report.md": "this report",
    "fig4_two_link.html": "the fig4 physical run, animated (meshcat)",
    **{
        figure_name(m): f"Theorem 1 along the fig4 {m} run: the margins and the bound on ‖e‖"
        for m in MODELS
    },
}
#: The figures beside each claim's numbers.
CLAIM_FIGURES = {
    "C1": ("afbdsc_vs_bafc.png", "fig4.png", "fig5.png"),
    "C2": (),  # the overlay above shows both (zoomed τ and start-up τ rows)
    "C3": ("fig6a.png",),
    "C4": ("fig6b.png",),
}


def claim_line(report: ReproductionReport, claim: str, model: str) -> str:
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
            f"{word} (AFBDSC/BAFC {vec(ratio)}). RMSE AFBDSC {vec(rmse4)} rad vs BAFC "
            f"{vec(rmse5)} rad"
        )
    if claim == "C2":
        tv4, tv5 = (
            a("fig4_afbdsc", "tau_total_variation"),
            a("fig5_bafc", "tau_total_variation"),
        )
        t4, t5 = a("fig4_afbdsc", "max_abs_tau"), a("fig5_bafc", "max_abs_tau")
        return (
            f"{word} (TV ratio AFBDSC/BAFC {vec(tv4 / tv5)}). TV(τ) AFBDSC {vec(tv4)} N·m vs "
            f"BAFC {vec(tv5)} N·m; beside it, max |τ| {vec(t4)} vs {vec(t5)} N·m (ratio "
            f"{vec(t4 / t5)})"
        )
    if claim == "C3":
        ratio = rmse6a / rmse4
        if v.holds and float(ratio.min()) < C3_BARELY:
            word = "**holds, barely**"
        return (
            f"{word} ({pct(ratio)}). RMSE 40 % {vec(rmse6a)} rad vs 20 % {vec(rmse4)} rad "
            f"(ratio {vec(ratio)})"
        )
    if claim == "C4":
        ratio = rmse6b / rmse6a
        back = bool(np.all(rmse6b <= rmse4))
        return (
            f"{word} ({pct(ratio)}). RMSE k1 = 200 {vec(rmse6b)} rad vs k1 = 100 "
            f"{vec(rmse6a)} rad; back to the 20 % level {vec(rmse4)} rad on every joint: "
            f"{'yes' if back else 'no'}"
        )
    return f"{word}. {v.evidence}"  # pragma: no cover - every claim is handled above


def e1_evidence(report: ReproductionReport, model: str) -> str:
    """The numbers behind the E1 check on ``model``: max |e| and ‖θ‖ of both signs."""
    mm = report.metrics[model]
    bad, good = mm["printed_adaptation_sign"], mm["fig4_afbdsc"]
    emax_bad = np.asarray(bad["max_abs_error"], dtype=float)
    emax_good = np.asarray(good["max_abs_error"], dtype=float)
    ratio = float(emax_bad.max() / emax_good.max())
    return (
        f"max |e| printed sign {vec(emax_bad)} rad vs corrected {vec(emax_good)} rad, "
        f"worst-joint ratio {num(ratio)}; final ‖θ‖ {num(bad['theta_norm_final'])} vs "
        f"{num(good['theta_norm_final'])}"
    )


def version() -> str:
    """The afbdsc-nlink version of this package."""
    from .._version import __version__

    return __version__


def claims_comment(report: ReproductionReport) -> str:
    """What the claims' verdicts say together, and how they depend on the model."""
    held = {
        c: [mm for mm in report.models if report.verdict(c, mm).holds]
        for c in ("C1", "C2", "C3", "C4")
    }
    parts = []
    for c, ok in held.items():
        barely = [mm for mm in ok if "barely" in claim_line(report, c, mm)]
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


def errata(report: ReproductionReport, results: dict[tuple[str, str], TrackingResult]) -> str:
    """The errata E1–E5 and what each does to the numbers of these runs."""
    out: list[str] = []
    m = report.metrics
    models = list(report.models)

    e1 = []
    for model in models:
        v = report.verdict("E1", model)
        word = "clearly worse" if v.holds else "not clearly worse"
        e1.append(f"{model}: {word} ({e1_evidence(report, model)})")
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
            f"{vec(p['rmse'])} (printed) to {vec(f['rmse'])} rad "
            f"(physical), max |τ| from {vec(p['max_abs_tau'])} to {vec(f['max_abs_tau'])} "
            f"N·m and the final ‖θ‖ from {num(p['theta_norm_final'])} to "
            f"{num(f['theta_norm_final'])}. E1's loss of tracking shows on the printed model "
            "only (see E1)."
        )
    else:
        out.append(
            "- **E3, the printed h0 is not the Table 1 arm.** Run both models to see its "
            "effect side by side."
        )
    peaks = ", ".join(
        f"{model}: at t = {num(tau_peak_time(results[(model, 'fig4_afbdsc')]))} s "
        f"(fig4), {num(tau_peak_time(results[(model, 'fig5_bafc')]))} s (fig5)"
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
            f"{model}: TV(τ) after 1 s = {vec(tv)} N·m, i.e. a mean |τ_(k+1) − τ_k| of "
            f"{vec(per)} N·m per 1 ms sample"
        )
    out.append(
        "- **E5, chattering.** With sgn(s) and gain d0 + σ1 + σ2 = 5 rad/s², u jumps by up to "
        "10 rad/s² whenever s changes sign, which it does at the sampling rate once s is "
        "small: " + "; ".join(e5) + ". See the smooth variant below."
    )
    return "\n".join(out)


def smooth(report: ReproductionReport) -> str:
    """The smooth variant (tanh boundary layer) against the sign term: TV(τ) and RMSE."""
    out = [
        f"`{SMOOTH_CASE.name}`: fig4 with tanh(s/ε), ε = {SMOOTH_EPSILON} rad/s, in place of "
        "sgn(s); everything else identical. ε is chosen, not tuned: with ρ = 5 rad/s² the "
        f"linearised surface loop contracts s by dt·(k2 + ρ/ε) = "
        f"{num(PAPER_DT * (25.0 + 5.0 / SMOOTH_EPSILON))} per period (< 1: no overshoot).",
        "",
        "| model | metric (joint 1 / joint 2) | sgn(s) (fig4) | tanh(s/ε) | ratio tanh/sgn |",
        "|---|---|---|---|---|",
    ]
    for model, cases in report.smooth_metrics.items():
        a, b = cases["fig4_afbdsc"], cases[SMOOTH_CASE.name]
        for key in ("rmse", "max_abs_error", "tau_total_variation"):
            ratio = np.asarray(b[key]) / np.asarray(a[key])
            out.append(
                f"| {model} | {METRIC_LABELS[key]} | {cell(a[key])} | {cell(b[key])} | "
                f"{vec(ratio)} |"
            )
    verdicts = []
    for model, cases in report.smooth_metrics.items():
        a, b = cases["fig4_afbdsc"], cases[SMOOTH_CASE.name]
        tv_ratio = np.asarray(a["tau_total_variation"]) / np.asarray(b["tau_total_variation"])
        rmse_ratio = np.asarray(b["rmse"]) / np.asarray(a["rmse"])
        verdicts.append(
            f"{model}: chattering falls by a factor {vec(tv_ratio)} "
            f"({vec(np.log10(tv_ratio))} orders of magnitude) while the RMSE changes by a factor "
            f"{vec(rmse_ratio)}"
        )
    out.append("")
    out.append("; ".join(verdicts) + ".")
    figs = figure(report, "smooth_variant.png")
    if figs:
        out += ["", figs]
    return "\n".join(out)


def sensitivity(report: ReproductionReport) -> str:
    """How far the nudged reruns move the metrics (the agreement to expect)."""
    out = [
        f"fig4 and the printed-sign run again, with q1(0) = {SENSITIVITY_OFFSET:g} rad instead "
        "of 0 — a difference of the size rounding makes when the same protocol is coded "
        "differently (another order of sums, a linear solve instead of ABA). The relative "
        "change of each metric, |nudged − original| / |original|, per joint:",
        "",
        "| model | case | " + " | ".join(METRIC_NAMES[k] for k in METRICS) + " |",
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
                cells.append(" / ".join(num(r) for r in rel))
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
            growth.append(f"{model}/{base}: {num(rel)}")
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


def choices(report: ReproductionReport) -> list[str]:
    """The choices the paper leaves open and the one this reproduction made, one each."""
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
