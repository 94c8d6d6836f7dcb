"""The certificate in plain words: what Theorem 1 guarantees for this run, and what it does not."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .conditions import CONDITIONS

if TYPE_CHECKING:
    from .certificate import Certificate

__all__ = ["certificate_report"]


def _failures(cert: Certificate, name: str) -> str:
    """``fails at 143 samples, last at t = 0.186 s`` or ``holds at every sample``."""
    m = cert.margins[name]
    bad = np.flatnonzero(m < 0.0)
    if name in ("k1", "k2"):
        return "holds (a constant)" if m[0] > 0.0 else "fails (a constant): never certified"
    if bad.size == 0:
        return f"holds at every sample (smallest margin {m.min():.4g})"
    return (
        f"fails at {bad.size} of {m.size} samples, from t = {cert.t[bad[0]]:.4g} s to "
        f"t = {cert.t[bad[-1]]:.4g} s (smallest margin {m.min():.4g})"
    )


def certificate_report(cert: Certificate) -> str:
    """The text of :meth:`Certificate.report`: conditions, verdict, bound, and the gaps."""
    g = cert.gains
    what = cert.info.get("label") or cert.info.get("robot") or "this run"
    lines = [
        f"Certificate of Theorem 1 for {what} (AFBDSC, {cert.t.size} samples, "
        f"t = {cert.t[0]:g}..{cert.t[-1]:g} s)",
        "",
        "Conditions, evaluated at every logged sample:",
    ]
    for c in CONDITIONS:
        if c.name == "approximation":
            verdict = (
                "not evaluated: it bounds the error of the optimal weights θ*, which no run "
                "reveals; the robust condition below witnesses what the proof needs of it"
            )
        elif c.name == "disturbance" and c.name not in cert.margins:
            verdict = cert.disturbance
        else:
            verdict = _failures(cert, c.name)
        lines.append(f"- {c.name} ({c.equation}, {c.statement}): {verdict}")
    lines.append(
        f"  (gains: min k1 = {g.k1.min():g}, min k2 = {g.k2.min():g}, "
        f"1/τ = {1.0 / g.tau_f.max():g} 1/s, ρ = d0 + σ1 + σ2 = {g.rho.min():g} rad/s²; "
        f"A is replayed from the log, eq. 6 uses {cert.disturbance})"
        if "disturbance" in cert.margins
        else f"  (gains: min k1 = {g.k1.min():g}, min k2 = {g.k2.min():g}, "
        f"1/τ = {1.0 / g.tau_f.max():g} 1/s, ρ = d0 + σ1 + σ2 = {g.rho.min():g} rad/s²)"
    )
    lines.append("")
    if cert.holds_from is None or cert.bound is None or cert.r is None:
        lines += [
            "Verdict: NOT certified. The conditions do not all hold at the end of the run, so",
            "Theorem 1 guarantees nothing for it: not convergence, not a bound on the error.",
        ]
        if cert.margins["k1"][0] <= 0.0 or cert.margins["k2"][0] <= 0.0:
            lines.append("k1 > 1 and k2 > 1/2 are needed for any r > 0 (eq. 37).")
    else:
        b = cert.bound
        after = cert.t >= cert.holds_from
        later = cert.bound_from(min(cert.t[-1], max(cert.holds_from, 1.0)))
        lines += [
            f"Verdict: certified from t = {cert.holds_from:.4g} s to the end of the run, with "
            f"r = {cert.r:.4g} 1/s.",
            "From then on Ċ <= −2rC + 1/2 (eq. 37, with the witnessed robust condition in place",
            f"of V's weight terms), so C(t) <= C(t0) e^(−2r(t−t0)) + (1 − e^(−2r(t−t0)))/(4r) "
            f"with C(t0) = {b.c0:.4g}, and ‖e‖ <= sqrt(2C):",
            f"  ‖e‖ <= {b(cert.t[after][0]):.4g} rad at t0, tending to sqrt(1/(2r)) = "
            f"{b.ultimate:.4g} rad; measured max ‖e‖ after t0 = "
            f"{cert.e_norm[after].max():.4g} rad, at the end {cert.e_norm[-1]:.4g} rad.",
        ]
        if later is not None and later.t0 > b.t0 and later.r > b.r:
            lines.append(
                f"  Restarted at t = {later.t0:.4g} s the run admits r = {later.r:.4g} 1/s: "
                f"ultimately ‖e‖ <= {later.ultimate:.4g} rad (Certificate.bound_from)."
            )
        lines.append(f"The bound assumes {b.assumption}.")
    lines += [
        "",
        "What this does not promise:",
        "- The future: B must bound A = e + k1 ė − q̈_d for all time (eq. 35); a finite run only",
        "  witnesses the A it had. A longer run, another reference or plant needs its own check.",
        "- Convergence to zero (Theorem 1's words): the proof's own end is V̇ <= 0 only while",
        "  C >= 1/(4r); its 'choose r >= 1/(4C)' ties r, fixed by the gains, to the state. What",
        "  follows is the ultimate bound above, never e → 0; the 1/2 of Lemma 2 sets its size.",
        "- The weights: V (eq. 27) holds ½Σθ̃ᵀΓθ̃; with V̇ <= −2rC + 1/2 alone it may grow (drift),",
        "  so the bound is on C, and rests on the robust condition the run witnessed.",
        "- Eq. 14 (approximation by the optimal weights) is not checked; the robust condition",
        "  checks the residual of the weights the run had, which is what the bound needs.",
    ]
    return "\n".join(lines)
