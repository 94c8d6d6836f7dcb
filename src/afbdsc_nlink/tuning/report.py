"""The report of a tune: the paper's gains against the tuned ones, on every plant set.

Rows: the training plants (the tune's seed) and held-out plants (seed + 1), with the torque
clipped at the tune's limits and not clipped, over all plants and over the feasible ones
(``required_effort <= 0.9``, as ``Study.summary``), for the paper's
and the tuned gains, under the tune's sensing and actuation. Beside the error, the commanded
torque's rate: the pooled fraction of samples above the robot's torque-rate limit
(``rate_exceeded``, a diverged plant counting 1) and the 95th percentile of the plants'
largest rate [N·m/s] (NaN where the robot has no known limit).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..study.study import require_sweep_extra
from .objective import DIVERGED_ERROR, FEASIBLE_EFFORT
from .result import Tuning

__all__ = ["REPORT_TOLERANCE", "report_markdown", "report_table"]

#: max |e| counted as tracking [rad] in the report.
REPORT_TOLERANCE = 1e-2


def report_table(
    tuning: Tuning,
    runs: int | None = None,
    *,
    executor: Any = None,
    workers: int | None = None,
    progress: bool = False,
) -> Any:
    """A DataFrame, one row per (plants, clipping, subset, gains) (see the module)."""
    pd = require_sweep_extra()
    seed = tuning.config["seed"]
    limits: list[tuple[str, str | None]] = (
        [("clipped", "tune")] if tuning.config["torque_limit"] is not None else []
    )
    limits.append(("not clipped", None))
    rows = []
    for plants, plant_seed, count in (
        ("training", seed, tuning.config["runs"]),
        ("held-out", seed + 1, runs),
    ):
        for clipping, limit in limits:
            study = tuning.validate(
                count, plant_seed, torque_limit=limit, executor=executor, workers=workers,
                progress=progress,
            )  # fmt: skip
            col = study.error_column
            tv_col = "tau_total_variation"
            for name, group in study.table.groupby("controller", sort=False):
                feasible = np.ones(len(group), dtype=bool)
                if "required_effort" in group:
                    feasible = ~(group["required_effort"].to_numpy(dtype=float) > FEASIBLE_EFFORT)
                for subset, keep in (("all", np.ones_like(feasible)), ("feasible", feasible)):
                    part = group[keep]
                    err = part[col].to_numpy(dtype=float).copy()
                    err[part["diverged"].to_numpy(dtype=bool) | np.isnan(err)] = DIVERGED_ERROR
                    rows.append(
                        {
                            "plants": plants, "clipping": clipping, "subset": subset,
                            "gains": str(name).rsplit(" ", 1)[-1], "runs": int(err.size),
                            "p95": float(np.quantile(err, 0.95, method="higher"))
                            if err.size else np.nan,
                            "within_tolerance": float(np.mean(err <= REPORT_TOLERANCE))
                            if err.size else np.nan,
                            "median_tv": float(np.median(part[tv_col])) if err.size else np.nan,
                            "diverged": int(part["diverged"].sum()),
                            **_rates(part),
                        }
                    )  # fmt: skip
    return pd.DataFrame(rows)


def _rates(part: Any) -> dict[str, float]:
    """``rate_exceeded`` and ``max_tau_rate_p95`` of a table's rows (NaN: none to tell)."""
    if not len(part) or "rate_exceeded_fraction" not in part:
        return {"rate_exceeded": np.nan, "max_tau_rate_p95": np.nan}
    frac = part["rate_exceeded_fraction"].to_numpy(dtype=float).copy()
    rate = part["max_tau_rate"].to_numpy(dtype=float).copy()
    bad = part["diverged"].to_numpy(dtype=bool)
    frac[bad] = 1.0
    rate[bad | ~np.isfinite(rate)] = np.inf
    return {
        "rate_exceeded": float(np.nanmean(frac)) if not np.all(np.isnan(frac)) else np.nan,
        "max_tau_rate_p95": float(np.quantile(rate, 0.95, method="higher")),
    }


def report_markdown(tuning: Tuning, table: Any) -> str:
    """The report as Markdown: what was tuned, the best gains, the table, the verdict."""
    gains, settings = tuning.best_gains, tuning.best_settings
    lines = [
        f"# Tuning {tuning.config['controller']} on {tuning.config['robot']}",
        "",
        f"{len(tuning.table)} trials, {tuning.config['runs']} training plants of "
        f"{tuning.config['duration']:g} s, seed {tuning.config['seed']}; torque limit "
        f"{tuning.config['torque_limit']}.",
        "",
        "Best gains (least p95 error on the Pareto front):",
        "",
        *(
            f"- {k} = {v:.6g}" if isinstance(v, float) else f"- {k} = {v}"
            for k, v in vars(gains).items()
        ),  # fmt: skip
        *(f"- {k} = {v}" for k, v in (vars(settings) if settings is not None else {}).items()),
        "",
        f"| plants | clipping | subset | gains | runs | p95 max abs e [rad] | "
        f"within {REPORT_TOLERANCE:g} rad | median TV [N·m] | diverged | "
        "samples over the rate limit | p95 max rate [N·m/s] |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in table.itertuples(index=False):
        lines.append(
            f"| {r.plants} | {r.clipping} | {r.subset} | {r.gains} | {r.runs} | {r.p95:.3g} | "
            f"{100 * r.within_tolerance:.0f} % | {r.median_tv:.3g} | {r.diverged} | "
            f"{_percent(r.rate_exceeded)} | {r.max_tau_rate_p95:.4g} |"
        )
    verdict = _verdict(table)
    if verdict:
        lines += ["", verdict]
    return "\n".join(lines) + "\n"


def _percent(value: float) -> str:
    return "n/a" if not np.isfinite(value) else f"{100 * value:.2g} %"


def _verdict(table: Any) -> str:
    """The target on held-out, clipped (else not clipped), feasible plants."""
    held = table[(table["plants"] == "held-out") & (table["subset"] == "feasible")]
    if not len(held):
        return ""
    clipping = "clipped" if (held["clipping"] == "clipped").any() else "not clipped"
    held = held[held["clipping"] == clipping].set_index("gains")
    paper, tuned = held.loc["paper"], held.loc["tuned"]
    ratio = paper["p95"] / tuned["p95"] if tuned["p95"] > 0 else np.inf
    return (
        f"Held-out feasible plants, {clipping}: {100 * tuned['within_tolerance']:.0f} % within "
        f"{REPORT_TOLERANCE:g} rad with the tuned gains (target >= 90 %), p95 "
        f"{tuned['p95']:.3g} rad against the paper's {paper['p95']:.3g} rad: "
        f"{ratio:.2g}x smaller (target >= 2x)."
        + (
            f" Commanded torque over the rate limit: {_percent(tuned['rate_exceeded'])} of the "
            f"samples (the paper's gains {_percent(paper['rate_exceeded'])})."
            if np.isfinite(tuned["rate_exceeded"])
            else ""
        )
    )
