"""What a reproduction computed and wrote: :class:`ReproductionReport`, with its verdicts."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import InvalidInputError
from .claims import CLAIMS, ClaimVerdict

__all__ = ["ReproductionReport"]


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
    baseline_metrics : dict
        ``{controller: {metric: value}}`` of Slotine–Li and sliding mode under Fig. 4's
        conditions on the physical model (:mod:`~afbdsc_nlink.paper.baselines`; empty if
        not run).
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
    baseline_metrics: dict[str, dict[str, Any]] = field(default_factory=dict)

    def verdict(self, claim: str, model: str) -> ClaimVerdict:
        """The verdict of ``claim`` (``C1`` … ``C4``, ``E1``) on ``model``."""
        for v in self.verdicts:
            if v.claim == claim and v.model == model:
                return v
        raise InvalidInputError(
            f"No verdict for claim {claim!r} on model {model!r}; claims {sorted(CLAIMS)}, "
            f"models {list(self.models)}"
        )
