"""Slotine–Li and sliding mode beside BAFC on the paper's arm: a comparison the paper did not make.

The paper compares its AFBDSC with BAFC only. A control researcher's first question is how it
compares with the classic adaptive controller for manipulators (Slotine and Li, 1987) and with
boundary-layer sliding mode. Both run here under Fig. 4's conditions (the Table 1 arm through
Pinocchio, δ = 0.2, the paper's disturbance and reference, 1 ms, 20 s) with their own defaults
(:class:`~afbdsc_nlink.control.slotine_li.SlotineLiGains`,
:class:`~afbdsc_nlink.control.sliding_mode.SlidingModeGains`): not tuned, as the AFBDSC's
gains are the paper's. Slotine–Li needs the arm's inertial parameters, which the printed
closed-form model does not have, so these runs are on the ``physical`` model only.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..model import load_robot
from ..runs import RunSpec
from .preset import CASES, PAPER_DISTURBANCE, PAPER_DT, PAPER_HORIZON, PAPER_REFERENCE
from .report_format import vec

__all__ = ["BASELINES", "MODEL", "baseline_spec", "baselines_section"]

#: The registered controllers run beside the paper's two.
BASELINES: tuple[str, ...] = ("slotine_li", "sliding_mode")

#: The plant model they run on (the one with inertial parameters).
MODEL = "physical"

#: Fig. 4's model error δ (the baselines run under its conditions).
_FIG4 = next(c for c in CASES if c.name == "fig4_afbdsc")


def baseline_spec(name: str, horizon: float = PAPER_HORIZON) -> RunSpec:
    """The run of baseline ``name`` under Fig. 4's conditions on the Table 1 URDF."""
    return RunSpec(
        robot=load_robot("two_link"),
        reference=PAPER_REFERENCE,
        duration=horizon,
        controller=name,
        model_error=_FIG4.model_error,
        disturbance=PAPER_DISTURBANCE,
        disturbance_level="acceleration",
        dt=PAPER_DT,
        q0=np.zeros(2),
        dq0=np.zeros(2),
        label=f"{MODEL}/{name}",
        info={"paper_model": MODEL, "paper_case": name},
    )


def baselines_section(
    metrics: dict[str, dict[str, Any]], baseline_metrics: dict[str, dict[str, Any]]
) -> str:
    """The report's section: one row per controller, RMSE, max |e| and TV(τ) per joint."""
    rows = {
        "AFBDSC (Fig. 4)": metrics.get("fig4_afbdsc"),
        "BAFC (Fig. 5)": metrics.get("fig5_bafc"),
        **{name: baseline_metrics.get(name) for name in BASELINES},
    }
    lines = [
        "Under Fig. 4's conditions on the **physical** model (δ = 0.2, the paper's "
        "disturbance), each with its own defaults, none tuned; the metrics over t ≥ 1 s, per "
        "joint. The paper made no such comparison; `docs/robustness.md` has the same "
        "controllers on hundreds of Panda and xArm7 plants.",
        "",
        "| controller | RMSE [rad] | max \\|e\\| [rad] | TV(τ) [N·m] |",
        "|---|---|---|---|",
    ]
    for label, values in rows.items():
        if values is None:
            continue
        lines.append(
            f"| {label} | {vec(values['rmse'])} | {vec(values['max_abs_error'])} | "
            f"{vec(values['tau_total_variation'])} |"
        )
    sl, bafc = baseline_metrics.get("slotine_li"), metrics.get("fig5_bafc")
    if sl is not None and bafc is not None:
        ratio = np.asarray(sl["rmse"]) / np.asarray(bafc["rmse"])
        lines += [
            "",
            f"Slotine–Li's RMSE is {vec(ratio)} × BAFC's per joint, with a torque whose total "
            f"variation is {vec(np.asarray(sl['tau_total_variation']))} N·m against BAFC's "
            f"{vec(np.asarray(bafc['tau_total_variation']))}: the fuzzy controllers' sgn(s) "
            "term buys their accuracy with chattering; the 20 % model error lies inside "
            "Slotine–Li's model class (θ × 1.2), the disturbance outside it.",
        ]
    return "\n".join(lines)
