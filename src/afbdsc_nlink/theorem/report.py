"""The certificate in plain words: what Theorem 1 guarantees for this run, and what it does not."""

from __future__ import annotations

import textwrap
from typing import TYPE_CHECKING

import numpy as np

from .conditions import CONDITIONS

if TYPE_CHECKING:
    from .certificate import Certificate

__all__ = ["certificate_report"]

#: Width of the report's lines [characters].
WIDTH = 96

#: What the certificate never promises, whatever the run (``docs/method.md``, Certify).
NOT_PROMISED = (
    "The future: B must bound A = e + k1 ė − q̈_d for all time (eq. 35); a finite run only "
    "witnesses the A it had. A longer run, another reference or another plant needs its own "
    "check.",
    "Convergence to zero, which Theorem 1 announces: the proof concludes V̇ <= 0 by choosing "
    "r >= 1/(4C), but r is fixed by the gains and C is the state; V̇ <= 0 holds only while "
    "C >= 1/(4r). What follows is an ultimate bound, never e → 0; the 1/2 of Lemma 2 sets its "
    "size.",
    "The weights: V (eq. 27) holds ½Σθ̃ᵀΓθ̃, and V̇ <= −2rC + 1/2 alone lets it grow (drift). "
    "The bound is on C and rests on the robust condition the run witnessed, not on V.",
    "Eq. 14 (the approximation error of the optimal weights θ*) is not checked; the robust "
    "condition checks the residual of the weights the run had, which is what the bound needs.",
)


def _bullet(text: str) -> str:
    return textwrap.fill(text, WIDTH, initial_indent="- ", subsequent_indent="  ")


def _verdict_of(cert: Certificate, name: str) -> str:
    """``fails at 143 of 20001 samples, from ... to ...`` or ``holds at every sample``."""
    if name == "approximation":
        return (
            "not evaluated: it bounds the error of the optimal weights θ*, which no run "
            "reveals; the robust condition witnesses what the proof needs of it"
        )
    if name not in cert.margins:
        return cert.disturbance
    m = cert.margins[name]
    if name in ("k1", "k2"):
        return "holds (a constant)" if m[0] > 0.0 else "fails (a constant): never certified"
    bad = np.flatnonzero(m < 0.0)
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
        textwrap.fill(
            f"Gains: min k1 = {g.k1.min():g} 1/s, min k2 = {g.k2.min():g} 1/s, 1/τ = "
            f"{1.0 / g.tau_f.max():g} 1/s, ρ = d0 + σ1 + σ2 = {g.rho.min():g} rad/s². A, y and "
            f"s are replayed from the log; the disturbance: {cert.disturbance}.",
            WIDTH,
        ),
        "",
        "Conditions, evaluated at every logged sample:",
    ]
    for c in CONDITIONS:
        verdict = _verdict_of(cert, c.name)
        lines.append(_bullet(f"{c.name} ({c.equation}, {c.statement}): {verdict}"))
    lines.append("")
    diverged = cert.info.get("diverged_at")
    if diverged is not None:
        lines += [f"The run diverged at t = {diverged:.4g} s; only its samples until then count."]
        lines.append("")
    if cert.holds_from is None or cert.bound is None or cert.r is None:
        lines.append(
            textwrap.fill(
                "Verdict: NOT certified. The conditions do not all hold at the end of the run, "
                "so Theorem 1 guarantees nothing for it: not convergence, not a bound on the "
                "error."
                + (
                    " k1 > 1 and k2 > 1/2 are needed for any r > 0 (eq. 37)."
                    if cert.margins["k1"][0] <= 0.0 or cert.margins["k2"][0] <= 0.0
                    else ""
                ),
                WIDTH,
            )
        )
    else:
        b = cert.bound
        after = cert.t >= cert.holds_from
        paragraphs = [
            f"Verdict: certified from t = {cert.holds_from:.4g} s to the end of the run (its "
            f"last {cert.t[-1] - cert.holds_from:.4g} s), with r = {cert.r:.4g} 1/s.",
            "From then on Ċ <= −2rC + 1/2 (eq. 37, with the witnessed robust condition in place "
            "of V's weight terms), so C(t) <= C(t0) e^(−2r(t−t0)) + (1 − e^(−2r(t−t0)))/(4r) "
            f"with C(t0) = {b.c0:.4g}, and ‖e‖ <= sqrt(2C): ‖e‖ <= {b(cert.holds_from):.4g} rad "
            f"at t0, tending to sqrt(1/(2r)) = {b.ultimate:.4g} rad. Measured: max ‖e‖ after t0 "
            f"= {cert.e_norm[after].max():.4g} rad, {cert.e_norm[-1]:.4g} rad at the end.",
        ]
        later = cert.bound_from(min(float(cert.t[-1]), max(cert.holds_from, 1.0)))
        if later is not None and later.t0 > b.t0 and later.r > b.r:
            paragraphs.append(
                f"Restarted at t = {later.t0:.4g} s the run admits r = {later.r:.4g} 1/s: "
                f"ultimately ‖e‖ <= {later.ultimate:.4g} rad (Certificate.bound_from)."
            )
        paragraphs.append(f"The bound assumes {b.assumption}.")
        if cert.witnessed:
            paragraphs.append(
                "At every sample from t0 on the run's C is within the bound on C: the sampled "
                "run agrees with that continuous-time argument."
            )
        else:
            over = np.flatnonzero(cert.replayed.c[after] > b.c_bar(cert.t[after]))
            paragraphs.append(
                f"WARNING: the sampled run departs from the continuous-time argument: its C "
                f"exceeds the bound on C at {over.size} samples from t = "
                f"{cert.t[after][over[0]]:.4g} s (dt = {cert.gains.dt:g} s is coarse for it), "
                "so the bound is not witnessed there."
            )
        lines += [textwrap.fill(p, WIDTH) for p in paragraphs]
    lines += ["", "What this does not promise:"]
    lines += [_bullet(text) for text in NOT_PROMISED]
    return "\n".join(lines)
