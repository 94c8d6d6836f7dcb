"""``report.md``'s section on Theorem 1: the certificate of Fig. 4's run on each plant model."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..results import TrackingResult
from ..theorem import Certificate, certify
from .preset import PAPER_REFERENCE
from .report_format import written

__all__ = [
    "FIG4",
    "certificate_section",
    "fig4_certificates",
    "figure_name",
    "write_certificate_figures",
]

#: The case whose run is certified.
FIG4 = "fig4_afbdsc"


def fig4_certificates(
    results: dict[tuple[str, str], TrackingResult], models: Sequence[str]
) -> dict[str, Certificate]:
    """``{model: certify(Fig. 4's run)}`` with the exact ``q̈_d`` of the paper's reference."""
    return {m: certify(results[(m, FIG4)], reference=PAPER_REFERENCE) for m in models}


def figure_name(model: str) -> str:
    """``certificate_fig4_<model>.png``."""
    return f"certificate_fig4_{model}.png"


def write_certificate_figures(
    certs: dict[str, Certificate], out: Path, *, dpi: float = 150.0, suffix: str = ".png"
) -> dict[str, Path]:
    """Write each certificate's figure into ``out`` (format ``suffix``); ``{file name: path}``."""
    from ..views.save import save_figure

    names = {m: figure_name(m).removesuffix(".png") + suffix for m in certs}
    return {names[m]: save_figure(c.plot(), out / names[m], dpi=dpi) for m, c in certs.items()}


def _line(model: str, cert: Certificate) -> str:
    """One model's verdict and numbers."""
    failing = [
        f"{name} (last at t = {cert.t[np.flatnonzero(m < 0.0)[-1]]:.4g} s)"
        for name, m in cert.margins.items()
        if np.any(m < 0.0)
    ]
    fails = ", ".join(failing) if failing else "none"
    if cert.holds_from is None or cert.bound is None:
        return f"- {model}: **not certified**: conditions failing at the end: {fails}."
    after = cert.t >= cert.holds_from
    text = (
        f"- {model}: **certified from t = {cert.holds_from:.4g} s** (the last "
        f"{cert.t[-1] - cert.holds_from:.3g} s of the run), r = {cert.r:.3g} 1/s; "
        f"conditions that fail before: {fails}. Bound on ‖e‖: {cert.bound(cert.holds_from):.3g} "
        f"rad at t0, tending to {cert.bound.ultimate:.3g} rad; measured max ‖e‖ after t0: "
        f"{cert.e_norm[after].max():.3g} rad."
    )
    later = cert.bound_from(min(float(cert.t[-1]), max(cert.holds_from, 1.0)))
    if later is not None and later.r > cert.bound.r:
        text += (
            f" Restarted at t = {later.t0:.3g} s: r = {later.r:.3g} 1/s, ultimately "
            f"‖e‖ <= {later.ultimate:.3g} rad."
        )
    return text


def certificate_section(certs: dict[str, Certificate], files: dict[str, Path]) -> str:
    """The Markdown of the section (without its heading)."""
    lines = [
        "`certify` evaluates the sufficient conditions of the stability proof (eqs. 6, 14, "
        "35–37) at every sample of Fig. 4's run: k1 >= 1 + r, k2 >= 1/2 + r, "
        "1/τ >= |A(t)|²/2 + r with A = e + k1 ė − q̈_d replayed from the log, |d_i| <= d0 "
        "against the plant's disturbance, and the robust term dominating the residual it "
        "must absorb. With the paper's gains, k1 = 100 makes |A|²/2 far larger than "
        "1/τ = 25 while ė is large, so the third condition fails in the start-up transient "
        "and holds later.",
        "",
    ]
    lines += [_line(m, c) for m, c in certs.items()]
    lines += [
        "",
        "The bound is the proof's own (C <= C(t0) e^(−2r(t−t0)) + (1 − e^(−2r(t−t0)))/(4r), "
        "‖e‖² <= 2C): sound, but loose by the 1/2 of Lemma 2, and it rests on the conditions "
        "holding between samples and on the residual the run witnessed. It does not promise "
        "e → 0, nor anything beyond the horizon (B must bound A for all time). "
        "`docs/method.md` (Certify) says how each condition is evaluated.",
    ]
    for m in certs:
        name = written(files, figure_name(m))
        if name is not None:
            lines += ["", f"![Theorem 1 along Fig. 4's run, {m}]({name})"]
    return "\n".join(lines)
