"""The paper's claims C1–C4 (and the erratum check E1) as a table of criteria, and the judge."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["C2_FRACTION", "CLAIMS", "E1_FACTOR", "ClaimVerdict", "fmt_vector", "judge_claims"]

#: "Clearly worse" for E1: worst-joint max |e| after 1 s at least this many times fig4's.
E1_FACTOR = 10.0
#: "Much less" for C2: total variation of τ at most this fraction of BAFC's on every joint.
C2_FRACTION = 0.5


@dataclass(frozen=True)
class ClaimVerdict:
    """Whether one claim (C1–C4) or erratum check (E1) holds on one model.

    Attributes
    ----------
    claim : str
        ``C1`` … ``C4`` or ``E1``.
    model : str
        ``printed`` or ``physical``.
    holds : bool
        The verdict under ``criterion``.
    criterion : str
        The explicit test applied.
    evidence : str
        The numbers that decide it.
    """

    claim: str
    model: str
    holds: bool
    criterion: str
    evidence: str


#: The paper's claims and the criteria by which :func:`judge_claims` decides them.
CLAIMS: dict[str, tuple[str, str]] = {
    "C1": (
        "AFBDSC tracks more exactly than BAFC (Section IV)",
        "RMSE after 1 s of fig4 (AFBDSC) < that of fig5 (BAFC) on every joint",
    ),
    "C2": (
        "the AFBDSC's control input vibrates much less than BAFC's",
        f"total variation of τ after 1 s of fig4 <= {C2_FRACTION} × that of fig5 on every joint",
    ),
    "C3": (
        "40 % model error enlarges the tracking error (Fig. 6(a), Remark 4)",
        "RMSE after 1 s of fig6a > that of fig4 on every joint",
    ),
    "C4": (
        "k1 = 200 restores the tracking (Fig. 6(b), Remark 4)",
        "RMSE after 1 s of fig6b < that of fig6a on every joint",
    ),
    "E1": (
        "the printed adaptation sign of eq. 26 is clearly worse",
        f"worst-joint max |e| after 1 s with the printed sign >= {E1_FACTOR:g} × fig4's",
    ),
}


def fmt_vector(values: Sequence[float] | np.ndarray) -> str:
    """``[1.23e-04, 5.6]``: a vector in the report's number format (3 significant digits)."""
    return "[" + ", ".join(f"{v:.3g}" for v in values) + "]"


def judge_claims(metrics: dict[str, dict[str, Any]], model: str) -> list[ClaimVerdict]:
    """Apply the criteria of :data:`CLAIMS` to one model's metrics (keys of :data:`CASES`)."""

    def m(case: str, key: str) -> np.ndarray:
        return np.asarray(metrics[case][key], dtype=float)

    rmse4, rmse5 = m("fig4_afbdsc", "rmse"), m("fig5_bafc", "rmse")
    rmse6a = m("fig6a_afbdsc_40", "rmse")
    rmse6b = m("fig6b_afbdsc_40_k1_200", "rmse")
    tv4 = m("fig4_afbdsc", "tau_total_variation")
    tv5 = m("fig5_bafc", "tau_total_variation")
    tmax4, tmax5 = m("fig4_afbdsc", "max_abs_tau"), m("fig5_bafc", "max_abs_tau")
    emax4 = m("fig4_afbdsc", "max_abs_error")
    emax_e1 = m("printed_adaptation_sign", "max_abs_error")
    th4 = float(metrics["fig4_afbdsc"]["theta_norm_final"])
    th_e1 = float(metrics["printed_adaptation_sign"]["theta_norm_final"])

    out = []
    out.append(
        ClaimVerdict(
            "C1",
            model,
            bool(np.all(rmse4 < rmse5)),
            CLAIMS["C1"][1],
            f"RMSE AFBDSC {fmt_vector(rmse4)} rad vs BAFC {fmt_vector(rmse5)} rad "
            f"(ratio AFBDSC/BAFC {fmt_vector(rmse4 / rmse5)})",
        )  # fmt: skip
    )
    out.append(
        ClaimVerdict(
            "C2",
            model,
            bool(np.all(tv4 <= C2_FRACTION * tv5)),
            CLAIMS["C2"][1],
            f"TV(τ) AFBDSC {fmt_vector(tv4)} N·m vs BAFC {fmt_vector(tv5)} N·m "
            f"(ratio {fmt_vector(tv4 / tv5)}); beside it, max |τ| {fmt_vector(tmax4)} vs "
            f"{fmt_vector(tmax5)} N·m (ratio {fmt_vector(tmax4 / tmax5)})",
        )  # fmt: skip
    )
    out.append(
        ClaimVerdict(
            "C3",
            model,
            bool(np.all(rmse6a > rmse4)),
            CLAIMS["C3"][1],
            f"RMSE 40 % {fmt_vector(rmse6a)} rad vs 20 % {fmt_vector(rmse4)} rad "
            f"(ratio {fmt_vector(rmse6a / rmse4)})",
        )  # fmt: skip
    )
    back = bool(np.all(rmse6b <= rmse4))
    out.append(
        ClaimVerdict(
            "C4",
            model,
            bool(np.all(rmse6b < rmse6a)),
            CLAIMS["C4"][1],
            f"RMSE k1 = 200 {fmt_vector(rmse6b)} rad vs k1 = 100 {fmt_vector(rmse6a)} rad "
            f"(ratio {fmt_vector(rmse6b / rmse6a)}); back to the 20 % level {fmt_vector(rmse4)} "
            f"on every joint: {'yes' if back else 'no'}",
        )  # fmt: skip
    )
    ratio = float(emax_e1.max() / emax4.max())
    out.append(
        ClaimVerdict(
            "E1",
            model,
            bool(ratio >= E1_FACTOR),
            CLAIMS["E1"][1],
            f"max |e| printed sign {fmt_vector(emax_e1)} rad vs corrected {fmt_vector(emax4)} rad "
            f"(worst-joint ratio {ratio:.3g}); final ‖θ‖ {th_e1:.4g} vs {th4:.4g}",
        )  # fmt: skip
    )
    return out
