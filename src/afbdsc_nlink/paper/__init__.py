"""The paper reproduction layer: the Section IV preset, the claims, the report, the figures.

``reproduce(out_dir)`` regenerates Figs. 4–6 with ``metrics.json`` and ``report.md``; the
protocol is ``docs/protocol.md``, the errata it handles ``docs/errata.md``.
"""

from .claims import CLAIMS, ClaimVerdict, judge_claims
from .preset import (
    CASE_BY_NAME,
    CASES,
    METRICS,
    MODELS,
    PAPER_DISTURBANCE,
    PAPER_DT,
    PAPER_GAINS,
    PAPER_HORIZON,
    PAPER_REFERENCE,
    SENSITIVITY_CASES,
    SENSITIVITY_OFFSET,
    SMOOTH_CASE,
    SMOOTH_EPSILON,
    PaperCase,
    paper_model,
    paper_spec,
    run_case,
)
from .report import ReproductionReport, render_report
from .reproduce import reproduce

__all__ = [
    "CASES",
    "CASE_BY_NAME",
    "CLAIMS",
    "METRICS",
    "MODELS",
    "PAPER_DISTURBANCE",
    "PAPER_DT",
    "PAPER_GAINS",
    "PAPER_HORIZON",
    "PAPER_REFERENCE",
    "SENSITIVITY_CASES",
    "SENSITIVITY_OFFSET",
    "SMOOTH_CASE",
    "SMOOTH_EPSILON",
    "ClaimVerdict",
    "PaperCase",
    "ReproductionReport",
    "judge_claims",
    "paper_model",
    "paper_spec",
    "render_report",
    "reproduce",
    "run_case",
]
