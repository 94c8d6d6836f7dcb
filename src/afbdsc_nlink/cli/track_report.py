"""What ``track`` shows: the metrics table and the ``--json`` document."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from .json_output import conditions_of
from .run_folder import RunFolder, outputs_of

__all__ = ["document", "print_table"]


def _table_meaning(t_settle: float) -> tuple[str, ...]:
    """What the columns of the metrics table are (printed under it)."""
    after = f"after {t_settle:g} s"
    return (
        f"  e = q - q_d is the tracking error; '{after}' leaves the start-up transient out.",
        f"  RMSE {after}: root mean square of e over t >= {t_settle:g} s, of the worst joint "
        "[rad or m].",
        f"  max|e| {after}: the largest |e| over t >= {t_settle:g} s, of the worst joint "
        "[rad or m].",
        "  max|τ|: the largest |torque| at the joints over the whole run, of the worst joint.",
        f"  TV(τ) {after}: total variation sum |τ(k+1) - τ(k)| over t >= {t_settle:g} s, "
        "summed over the joints [N·m]: how much the torque chatters.",
        "  Per-joint values are in metrics.json.",
    )


def print_table(metrics: dict[str, Any], t_settle: float = 1.0) -> None:
    """Print each controller's worst-joint metrics and what the columns mean (stdout)."""
    from ..results.metrics import metric_names

    after = f"after {t_settle:g} s"
    header = (
        f"{'controller':>16} {f'RMSE {after} [rad]':>22} {f'max|e| {after}':>18} "
        f"{'max|τ| [N·m]':>14} {f'TV(τ) {after}':>16}"
    )
    print(header)
    if not metrics:
        return
    rmse_key, emax_key, tmax_key, tv_key = metric_names()
    for name, m in metrics.items():
        rmse = max(m[rmse_key])
        emax = max(m[emax_key])
        tmax = max(m[tmax_key])
        tv = sum(m[tv_key])
        print(f"{name:>16} {rmse:22.3e} {emax:18.3e} {tmax:14.2f} {tv:16.3g}")
    print("\n".join(_table_meaning(t_settle)))
    _print_task_table(metrics, after)


#: The task-space metrics of a ``--path`` run (``results.task_metrics``' keys) and their columns.
_TASK_COLUMNS = (
    ("position_rmse_mm", "position RMSE [mm]"),
    ("position_max_mm", "position max [mm]"),
    ("orientation_rmse_deg", "orientation RMSE [°]"),
    ("orientation_max_deg", "orientation max [°]"),
)


def _print_task_table(metrics: dict[str, Any], after: str) -> None:
    """Where the tool frame was against the ``--path`` (nothing for a joint-space run)."""
    rows = {k: m for k, m in metrics.items() if _TASK_COLUMNS[0][0] in m}
    if not rows:
        return
    print(f"\n{'controller':>16} " + " ".join(f"{title:>21}" for _, title in _TASK_COLUMNS))
    for name, m in rows.items():
        print(f"{name:>16} " + " ".join(f"{m[key]:21.4g}" for key, _ in _TASK_COLUMNS))
    print(f"  the tool frame's distance to the path and the angle to its orientation, {after}.")


def document(
    args: argparse.Namespace,
    robot: Any,
    results: dict[str, Any],
    metrics: dict[str, Any],
    diverged: list[str],
    reports: dict[str, str],
    folder: RunFolder,
    html_alone: Path | None,
) -> dict[str, Any]:
    """The ``--json`` document: what was run, each controller's metrics and info, the files.

    The metrics are each result's own mapping, whatever its keys; a diverged controller's
    entry is ``{"diverged_at": t}``.
    """
    outputs = outputs_of(folder)
    if html_alone is not None:
        outputs["files"].append(str(html_alone))
    return {
        "command": "track",
        "robot": {"name": robot.name, "n": robot.n, "joint_names": list(robot.joint_names)},
        "conditions": conditions_of(args),
        "metrics": metrics,
        "info": {name: res.info for name, res in results.items()},
        "diverged": diverged,
        "certificates": reports,
        "outputs": outputs,
    }
