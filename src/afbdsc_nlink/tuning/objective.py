"""A trial's two objectives from its runs' columns, which plants count, and when to prune.

The objectives of a trial over the plants it ran (``run_batch`` columns, each the worst
joint's value):

1. ``error``: the 95th percentile (the order statistic at or above it, as
   ``Study.summary``'s ``p95``) of ``max |e|`` after ``t_settle`` [rad] over the feasible
   plants;
2. ``tv``: the median over the same plants of the worst joint's total variation of ``τ``
   after ``t_settle`` [N·m] (the chattering).

A plant that diverged (or whose window is empty) counts as :data:`DIVERGED_ERROR` and
:data:`DIVERGED_TV`: finite, larger than any run that stayed inside the divergence bound, so
Optuna's samplers see the worst value, not an infinity or a NaN. With no feasible plant at
all, both objectives are those worst values.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..sim.feasibility import FEASIBLE_EFFORT
from ..sim.loop import DIVERGENCE_BOUND

__all__ = [
    "RateConstraint",
    "DIVERGED_ERROR",
    "DIVERGED_TV",
    "FEASIBLE_EFFORT",
    "feasible_rows",
    "objectives",
    "rate_attrs",
    "rate_constraint",
    "should_prune",
]

#: ``max |e|`` [rad] of a diverged plant: the divergence bound on ``|q|``, which no run that
#: stayed inside it exceeds by more than the reference's amplitude.
DIVERGED_ERROR = DIVERGENCE_BOUND

#: ``TV(τ)`` [N·m] of a diverged plant.
DIVERGED_TV = 1e12


def feasible_rows(columns: Mapping[str, np.ndarray]) -> np.ndarray:
    """``(runs,)`` bool: the plants the objectives count.

    A plant is feasible when the torque its true inverse dynamics needs along ``q_d`` is
    within :data:`~afbdsc_nlink.sim.feasibility.FEASIBLE_EFFORT` (0.9) of the limits, the
    threshold of ``Study.summary``; NaN (no limits: nothing to tell) counts. Columns without
    ``required_effort`` make every plant count.
    """
    runs = len(columns["run"])
    if "required_effort" not in columns:
        return np.ones(runs, dtype=bool)
    need = np.asarray(columns["required_effort"], dtype=float)
    return ~(need > FEASIBLE_EFFORT)  # NaN compares False: feasible


def _errors(columns: Mapping[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    err = np.asarray(columns["max_abs_error"], dtype=float).copy()
    tv = np.asarray(columns["tau_total_variation"], dtype=float).copy()
    bad = np.asarray(columns["diverged"], dtype=bool) | ~np.isfinite(err)
    err[bad] = DIVERGED_ERROR
    tv[bad | ~np.isfinite(tv)] = DIVERGED_TV
    return np.minimum(err, DIVERGED_ERROR), np.minimum(tv, DIVERGED_TV)


def objectives(parts: Sequence[Mapping[str, np.ndarray]]) -> tuple[float, float, int]:
    """``(error, tv, feasible plants)`` of the runs of ``parts`` (batches' columns) together.

    Over each batch's window ``t >= t_settle`` (its columns ``max_abs_error`` and
    ``tau_total_variation``).
    """
    errs, tvs = [], []
    for columns in parts:
        keep = feasible_rows(columns)
        err, tv = _errors(columns)
        errs.append(err[keep])
        tvs.append(tv[keep])
    err = np.concatenate(errs) if errs else np.empty(0)
    tv = np.concatenate(tvs) if tvs else np.empty(0)
    if err.size == 0:
        return DIVERGED_ERROR, DIVERGED_TV, 0
    return float(np.quantile(err, 0.95, method="higher")), float(np.median(tv)), int(err.size)


def should_prune(
    value: float, stage: int, others: Sequence[Sequence[float]], *, startup: int = 5
) -> bool:
    """The median stopping rule at a stage: prune when ``value`` is worse than the median.

    Parameters
    ----------
    value : float
        The trial's error objective over its first ``stage + 1`` batches of plants [rad].
    stage : int
        0-based; every trial's batch ``k`` holds the same plants.
    others : sequence of sequences
        Each finished trial's error objective after each of its stages (``stage_errors``).
    startup : int
        No pruning before this many finished trials have reached the stage.
    """
    seen = [s[stage] for s in others if len(s) > stage]
    if len(seen) < startup:
        return False
    return value > float(np.median(seen))


def rate_attrs(parts: Sequence[Mapping[str, np.ndarray]]) -> dict[str, float]:
    """The commanded torque's rate over the feasible plants of ``parts``, as trial attributes.

    ``rate_exceeded``: the pooled fraction of sample pairs whose commanded rate is above the
    robot's torque-rate limit (each plant's worst joint, ``rate_exceeded_fraction``; a
    diverged plant counts as 1, every sample over), and ``max_tau_rate_p95`` [N·m/s]: the 95th
    percentile of the plants' largest commanded rate (a diverged plant: ``inf`` is not JSON,
    so :data:`DIVERGED_TV`). Empty where no plant has a known limit (no
    ``rate_exceeded_fraction`` to pool).
    """
    fracs, rates = [], []
    for columns in parts:
        if "rate_exceeded_fraction" not in columns:
            continue
        keep = feasible_rows(columns)
        bad = np.asarray(columns["diverged"], dtype=bool)
        frac = np.asarray(columns["rate_exceeded_fraction"], dtype=float).copy()
        rate = np.asarray(columns["max_tau_rate"], dtype=float).copy()
        frac[bad] = 1.0
        rate[bad | ~np.isfinite(rate)] = DIVERGED_TV
        fracs.append(frac[keep])
        rates.append(rate[keep])
    frac = np.concatenate(fracs) if fracs else np.empty(0)
    if frac.size == 0 or np.all(np.isnan(frac)):
        return {}
    rate = np.concatenate(rates)
    return {
        "rate_exceeded": float(np.nanmean(frac)),
        "max_tau_rate_p95": float(np.quantile(rate, 0.95, method="higher")),
    }


def rate_constraint(attrs: Mapping[str, object], allowed: float) -> float:
    """Optuna's constraint value of a trial: ``rate_exceeded − allowed`` (<= 0: feasible).

    A trial without ``rate_exceeded`` (refused, or failed before its plants ran) is
    infeasible by 1.
    """
    value = attrs.get("rate_exceeded")
    if not isinstance(value, int | float) or not np.isfinite(value):
        return 1.0
    return float(value) - float(allowed)


@dataclass(frozen=True)
class RateConstraint:
    """Optuna's ``constraints_func`` of :attr:`Search.max_rate_exceeded` (it pickles)."""

    allowed: float

    def __call__(self, trial: Any) -> tuple[float]:
        """``(rate_exceeded − allowed,)``: <= 0 is feasible."""
        return (rate_constraint(trial.user_attrs, self.allowed),)
