"""A finished robustness study: its table, what it was, a summary, and Parquet files.

Needs the ``sweep`` extra (pandas, pyarrow).
"""

from __future__ import annotations

import json
import os
import secrets
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._html import html_table
from .._validate import integer, number
from ..errors import InvalidInputError, MissingExtraError
from ..results.metrics import windowed_key
from ..results.task_metrics import TASK_METRICS
from ..sim.feasibility import FEASIBLE_EFFORT

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["Study", "require_sweep_extra"]

#: The key of the study's description in the Parquet file's metadata.
_META_KEY = b"afbdsc_nlink.study"


def require_sweep_extra() -> Any:
    """``pandas``, or a :class:`MissingExtraError` naming the extra to install."""
    try:
        import pandas as pd
        import pyarrow  # noqa: F401
    except ImportError as exc:
        raise MissingExtraError(
            f"sweeps need the 'sweep' extra ({exc.name} is missing): "
            'pip install "afbdsc-nlink[sweep]"'
        ) from exc
    return pd


@dataclass(eq=False)
class Study:
    """The result of :func:`~afbdsc_nlink.study.sweep`.

    Attributes
    ----------
    table : pandas.DataFrame
        One row per (run, controller): ``run``, ``controller``, the uncertainty fields,
        the metrics (each the worst joint's value: ``rmse``, ``max_abs_error`` [rad] and
        ``tau_total_variation`` [N·m] over ``t >= t_settle``, ``max_abs_tau`` [N·m]; the same
        names whatever the window, which is ``info["t_settle"]``), ``effort_ratio`` (the largest
        ``max |τ_i| / effort_i`` over joints with an effort limit), ``required_effort``
        (the plant's: the largest ``max |τ*_i| / limit_i`` of the torque a perfect controller
        needs along ``q_d``, :mod:`~afbdsc_nlink.sim.feasibility`), ``theta_norm_final``,
        ``diverged``,
        ``diverged_at_s``, ``wall_time_s``.
    info : dict
        What the study was (robot, reference, controllers, uncertainty, seed, horizon, …).
    logs : dict
        With ``log_every``: ``(controller, run) -> (t, q, tau)`` decimated logs.
    """

    table: Any
    info: dict[str, Any] = field(default_factory=dict)
    logs: dict[tuple[str, int], tuple[np.ndarray, np.ndarray, np.ndarray]] = field(
        default_factory=dict
    )

    @property
    def t_settle(self) -> float:
        """Start of the metrics window [s]."""
        return float(self.info.get("t_settle", 1.0))

    @property
    def error_column(self) -> str:
        """The column of the worst joint's max |e| after ``t_settle``: ``max_abs_error``."""
        return "max_abs_error"

    def summary(self, tolerance: float = 1e-2, feasible: float = FEASIBLE_EFFORT) -> Any:
        """Per controller: median, 95th percentile and worst max |e|, and the fraction within.

        Also ``over_effort``, the fraction of runs that asked a joint more torque than its
        URDF effort limit (whether or not the study clipped the torque). A run that diverged
        counts as outside the tolerance and as an infinite error in the quantiles.

        The same over the *feasible* plants, those whose ``required_effort`` (the torque a
        perfect controller needs along ``q_d``, :mod:`~afbdsc_nlink.sim.feasibility`) is at
        most ``feasible``: ``feasible_runs``, ``median_feasible``, ``p95_feasible``,
        ``within_tolerance_feasible`` and ``diverged_feasible``, so that "the controller
        failed" (a feasible plant) and "no controller could" (an infeasible one) are told
        apart. A plant whose required effort is NaN (no effort limits, a plant without
        inverse dynamics, a study saved before the column) is neither: it counts in
        ``unknown_runs``; with no feasible plant the quantiles and the fraction over the
        feasible plants are NaN (and ``diverged_feasible`` 0).

        The commanded torque's rate, where the table has it: ``median_max_tau_rate`` [N·m/s]
        (of each run's worst joint) and ``median_rate_exceeded`` (the fraction of samples above
        the robot's rate limit; NaN without one), and ``feasible_in_rate_runs``, the plants
        whose ``required_rate`` is at most ``feasible`` (beside ``feasible_runs``, feasible in
        effort; NaN where no plant's rate limit is known).

        A study on a task reference also gets ``median_<m>`` and ``worst_<m>`` of each
        task-space metric ``<m>`` (:data:`~afbdsc_nlink.results.task_metrics.TASK_METRICS`,
        [mm] and [deg]), a diverged run counting as infinite.

        Parameters
        ----------
        tolerance : float
            Max |e| [rad] within which a run tracks.
        feasible : float
            Largest required effort of a feasible plant (default 0.9: 10 % of the actuators
            left for the feedback), a finite number >= 0.

        Returns
        -------
        pandas.DataFrame
            Indexed by controller.

        Raises
        ------
        InvalidInputError
            ``tolerance`` or ``feasible`` is not a finite number >= 0.
        """
        pd = require_sweep_extra()
        tolerance = number("tolerance", tolerance, minimum=0.0, strict=False, unit="rad")
        feasible = number("feasible", feasible, minimum=0.0, strict=False)
        rows = []
        col = self.error_column
        for name, group in self.table.groupby("controller", sort=False):
            err = group[col].to_numpy(dtype=float).copy()
            err[group["diverged"].to_numpy(dtype=bool) | np.isnan(err)] = np.inf
            diverged = group["diverged"].to_numpy(dtype=bool)
            effort = (
                group["required_effort"].to_numpy(dtype=float)
                if "required_effort" in group
                else np.full(err.size, np.nan)
            )
            known = ~np.isnan(effort)
            holdable = known & (effort <= feasible)
            rows.append(
                {
                    "controller": name,
                    "runs": int(err.size),
                    "median": float(np.median(err)),
                    "p95": float(np.quantile(err, 0.95, method="higher")),
                    "worst": float(np.max(err)),
                    "within_tolerance": float(np.mean(err <= tolerance)),
                    "over_effort": _over_effort(group),
                    "diverged": int(group["diverged"].sum()),
                    "feasible_runs": int(holdable.sum()),
                    "unknown_runs": int((~known).sum()),
                    **_over_feasible(err[holdable], diverged[holdable], tolerance),
                    **_rate_summary(group, feasible),
                    **_task_summary(group, diverged),
                }
            )
        return pd.DataFrame(rows).set_index("controller")

    # --- figures (matplotlib's object API: nothing is written, pyplot is untouched) ----
    def plot_curve(
        self, field: str | None = None, bins: int = 8, feasible: float = FEASIBLE_EFFORT
    ) -> Figure:
        """Median and 95th percentile of max |e| [rad] against ``field``, per controller.

        ``field``: a varied uncertainty field (default: the first); the runs are binned in
        ``bins`` along it, each run a dot, hollow where its plant is infeasible (required
        effort above ``feasible``). See :func:`~afbdsc_nlink.views.study.robustness_curve_figure`.

        Raises
        ------
        InvalidInputError
            The study varies nothing, has no column ``field``, ``field`` is not text or not a
            numeric column (``controller``), ``field`` does not vary, or ``bins`` is not an
            integer >= 1.
        """
        from ..views.study import robustness_curve_figure  # the view layer, only when asked

        bins = integer("bins", bins, minimum=1)
        if field is not None:
            if not isinstance(field, str):
                raise InvalidInputError(
                    f"field must be the name of a column (text), got {type(field).__name__} "
                    f"{field!r}"
                )
            column = self.table[field] if field in self.table.columns else None
            if column is not None and (column.dtype.kind not in "fiu" or column.dtype.kind == "b"):
                raise InvalidInputError(
                    f"field {field!r} holds {column.dtype} values, not numbers: the curve is "
                    "drawn along a numeric column (a varied uncertainty field)"
                )
        return robustness_curve_figure(self, field, bins, feasible)

    def plot_distribution(
        self, tolerance: float | None = 1e-2, feasible: float = FEASIBLE_EFFORT
    ) -> Figure:
        """The cumulative distribution of the worst joint's max |e| [rad], per controller.

        A dashed line at ``tolerance`` [rad] (None: none); infeasible plants hollow. See
        :func:`~afbdsc_nlink.views.study.error_distribution_figure`.
        """
        from ..views.study import error_distribution_figure  # the view layer, only when asked

        return error_distribution_figure(self, tolerance, feasible)

    # --- files ---------------------------------------------------------------------
    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the table and ``info`` to one Parquet file, atomically (``.parquet``).

        The folder is created if it does not exist.
        """
        require_sweep_extra()
        import pyarrow as pa
        import pyarrow.parquet as pq

        p = Path(path)
        if p.suffix != ".parquet":
            raise InvalidInputError(f"Study.save writes Parquet: name a .parquet file, got {p}")
        if p.is_dir():
            raise InvalidInputError(f"Study.save: {p} is a folder; name a .parquet file")
        if p.parent.exists() and not p.parent.is_dir():
            raise InvalidInputError(f"Study.save: {p.parent} is a file, not a folder")
        p.parent.mkdir(parents=True, exist_ok=True)  # a folder it creates if needed
        table = pa.Table.from_pandas(self.table, preserve_index=False)
        meta = dict(table.schema.metadata or {})
        meta[_META_KEY] = json.dumps(self.info, default=_json_default).encode()
        table = table.replace_schema_metadata(meta)
        write_parquet_atomic(table, p, pq)
        return p

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Study:
        """Read a study written by :meth:`save`.

        A study of a release whose metric columns named the window (``max_abs_error_after_1s``)
        loads with today's columns (``max_abs_error``); its window is ``info["t_settle"]``.

        Raises
        ------
        InvalidInputError
            The file is missing, not Parquet, or not a study: no description, a description
            that is not a JSON object, or a table without a study's columns (``run``,
            ``controller``, ``diverged`` and ``max_abs_error``).
        """
        require_sweep_extra()
        import pyarrow.parquet as pq

        p = Path(path)
        if not p.is_file():
            raise InvalidInputError(f"No study file {p}")
        try:
            table = pq.read_table(p)
        except Exception as exc:  # pyarrow raises its own ArrowInvalid, OSError, ...
            raise InvalidInputError(f"{p} is not a Parquet file: {exc}") from exc
        meta = table.schema.metadata or {}
        if _META_KEY not in meta:
            raise InvalidInputError(f"{p} is a Parquet file but not a study (no description)")
        try:
            info = json.loads(meta[_META_KEY])
        except ValueError as exc:
            raise InvalidInputError(
                f"{p} is not a study: its description is not JSON ({exc})"
            ) from exc
        if not isinstance(info, dict):
            raise InvalidInputError(
                f"{p} is not a study: its description is a JSON {type(info).__name__}, "
                "expected an object"
            )
        study = cls(table.to_pandas(), info)
        try:
            t_settle = study.t_settle
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(
                f"{p} is not a study: its t_settle is {info['t_settle']!r}"
            ) from exc
        study.table = _upgraded_columns(p, study.table, t_settle)
        needed = ["run", "controller", "diverged", "max_abs_error"]
        columns = list(study.table.columns)
        missing = [c for c in needed if c not in columns]
        if missing:
            raise InvalidInputError(
                f"{p} is not a study: its table lacks the columns {missing} (it has "
                f"{columns[:8]}{' ...' if len(columns) > 8 else ''})"
            )
        return study

    def facts(self) -> list[tuple[str, str]]:
        """``(label, text)`` pairs of the reprs: what was swept and the summary's headline.

        Per controller: the median and worst of the worst joint's max |e| after
        ``t_settle`` [rad], the fraction within 1e-2 rad and the runs that diverged.
        """
        info = self.info
        controllers = list(dict.fromkeys(self.table["controller"])) if len(self.table) else []
        facts = [
            ("robot", str(info.get("robot"))),
            ("runs", f"{info.get('runs')} plants x {len(controllers)} controllers = "
                     f"{len(self.table)} rows"),
            ("controllers", ", ".join(map(str, controllers)) or "none"),
            ("varied", ", ".join(map(str, info.get("varied") or [])) or "nothing"),
        ]  # fmt: skip
        if "duration" in info:
            facts.append(("duration", f"{info['duration']:g} s, t_settle {self.t_settle:g} s"))
        try:
            summary = self.summary() if len(self.table) else None
        except (KeyError, ValueError, TypeError, MissingExtraError):  # a table built by hand
            summary = None
        if summary is not None:
            for name, row in summary.iterrows():
                facts.append((f"{name}", _headline(row)))
        return facts

    def __repr__(self) -> str:
        facts = dict(self.facts())
        head = (
            f"Study(robot={facts.pop('robot')!r}, runs={self.info.get('runs')}, "
            f"controllers=[{facts.pop('controllers')}], varied=[{facts.pop('varied')}], "
            f"rows={len(self.table)})"
        )
        facts.pop("runs")
        facts.pop("duration", None)
        return "\n".join([head, *(f"  {k}: {v}" for k, v in facts.items())])

    def _repr_html_(self) -> str:
        """The facts of :meth:`__repr__` as a small HTML table (a notebook shows it)."""
        return html_table("Study", self.facts())


def _upgraded_columns(p: Path, table: Any, t_settle: float) -> Any:
    """The table with columns that named the window (an older file) under today's names.

    Raises
    ------
    InvalidInputError
        A column names another window than the study's ``t_settle``.
    """
    renames = {}
    for column in table.columns:
        old = windowed_key(str(column))
        if old is None:
            continue
        if f"{old[1]:g}" != f"{t_settle:g}":
            raise InvalidInputError(
                f"{p} is inconsistent: its column {column!r} names the window t >= {old[1]:g} s "
                f"but the study's t_settle is {t_settle:g} s"
            )
        renames[column] = old[0]
    return table.rename(columns=renames) if renames else table


def _headline(row: Any) -> str:
    """One controller's summary in a line: median and worst max |e|, within 1e-2, diverged."""
    return (
        f"median max |e| {row['median']:.3g} rad, worst {row['worst']:.3g} rad, "
        f"{100 * row['within_tolerance']:.0f} % within 0.01 rad, {int(row['diverged'])} diverged"
    )


def _over_feasible(err: np.ndarray, diverged: np.ndarray, tolerance: float) -> dict[str, Any]:
    """The summary's quantiles of the feasible plants' errors (NaN if there is none)."""
    if err.size == 0:
        nan = float("nan")
        return {"median_feasible": nan, "p95_feasible": nan, "within_tolerance_feasible": nan,
                "diverged_feasible": 0}  # fmt: skip
    return {
        "median_feasible": float(np.median(err)),
        "p95_feasible": float(np.quantile(err, 0.95, method="higher")),
        "within_tolerance_feasible": float(np.mean(err <= tolerance)),
        "diverged_feasible": int(diverged.sum()),
    }


def _median_or_nan(values: np.ndarray) -> float:
    """The median of the finite-or-inf values, NaN when every one is NaN (no warning)."""
    known = values[~np.isnan(values)]
    return float(np.median(known)) if known.size else float("nan")


def _rate_summary(group: Any, feasible: float) -> dict[str, float]:
    """The summary's torque-rate entries of the columns the table has (none: {})."""
    out: dict[str, float] = {}
    if "max_tau_rate" in group:
        out["median_max_tau_rate"] = _median_or_nan(group["max_tau_rate"].to_numpy(dtype=float))
    if "rate_exceeded_fraction" in group:
        out["median_rate_exceeded"] = _median_or_nan(
            group["rate_exceeded_fraction"].to_numpy(dtype=float)
        )
    if "required_rate" in group:
        rate = group["required_rate"].to_numpy(dtype=float)
        known = ~np.isnan(rate)
        out["feasible_in_rate_runs"] = (
            float(np.sum(known & (rate <= feasible))) if known.any() else float("nan")
        )
    return out


def _task_summary(group: Any, diverged: np.ndarray) -> dict[str, float]:
    """``median_<m>`` and ``worst_<m>`` of the task-space columns the table has (none: {})."""
    out = {}
    for key in TASK_METRICS:
        if key in group:
            values = group[key].to_numpy(dtype=float).copy()
            values[diverged | np.isnan(values)] = np.inf
            out[f"median_{key}"] = float(np.median(values))
            out[f"worst_{key}"] = float(np.max(values))
    return out


def _over_effort(group: Any) -> float:
    """The fraction of a controller's runs with ``effort_ratio > 1`` (NaN: no effort limits)."""
    if "effort_ratio" not in group:
        return float("nan")
    ratio = group["effort_ratio"].to_numpy(dtype=float)
    if np.all(np.isnan(ratio)):  # the URDF gives no effort limit
        return float("nan")
    return float(np.mean(ratio > 1.0))


def write_parquet_atomic(table: Any, path: Path, pq: Any) -> None:
    """Write a pyarrow table to ``path`` through a temporary file and ``os.replace``."""
    tmp = path.with_name(f".{path.name}.{secrets.token_hex(4)}.tmp")
    try:
        pq.write_table(table, tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def _json_default(obj: object) -> object:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    return repr(obj)
