"""A result as a table and as text: ``to_pandas``, the joint labels, the plant's conditions.

Used by :class:`~afbdsc_nlink.results.TrackingResult` and by the figures' titles. pandas is
only needed for :func:`result_frame` (the ``sweep`` extra).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .._describe import in_words
from .._html import html_table
from ..errors import MissingExtraError

if TYPE_CHECKING:  # only for annotations
    from .result import TrackingResult

__all__ = [
    "conditions", "html_table", "joint_labels", "require_pandas", "result_facts", "result_frame",
    "result_repr",
]  # fmt: skip

#: The columns of :func:`result_frame`, one per logged quantity, in order.
QUANTITIES = ("q", "q_d", "e", "tau")


def require_pandas(what: str) -> Any:
    """``pandas``, or a :class:`MissingExtraError` naming the ``sweep`` extra."""
    try:
        import pandas as pd
    except ImportError as exc:
        raise MissingExtraError(
            f"{what} needs pandas, part of the 'sweep' extra: pip install \"afbdsc-nlink[sweep]\""
        ) from exc
    return pd


def joint_labels(result: TrackingResult) -> list[str]:
    """The joint names in ``info`` (``joint 1``, ... if it has none for each joint)."""
    names = result.info.get("joint_names") or []
    return list(names) if len(names) == result.n else [f"joint {i + 1}" for i in range(result.n)]


def result_frame(result: TrackingResult, wide: bool = False) -> Any:
    """The logged samples as a pandas DataFrame (see :meth:`TrackingResult.to_pandas`)."""
    pd = require_pandas("TrackingResult.to_pandas")
    labels = joint_labels(result)
    k, n = result.t.size, result.n
    values = {"q": result.q, "q_d": result.q_d, "e": result.e, "tau": result.tau}
    if wide:
        columns: dict[str, Any] = {"t": result.t}
        for name in QUANTITIES:
            for j, label in enumerate(labels):
                columns[f"{name}[{label}]"] = values[name][:, j]
        return pd.DataFrame(columns)
    return pd.DataFrame(
        {
            "t": np.repeat(result.t, n),
            "joint": pd.Categorical(np.tile(np.array(labels, dtype=object), k), labels),
            **{name: np.asarray(values[name], dtype=float).reshape(k * n) for name in QUANTITIES},
        }
    )


def _short(value: Any) -> str:
    """A value of ``info`` in a few characters (a long list is summarised)."""
    words = in_words(value)  # a function, a model: by name
    if words is not None:
        return words
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, Sequence) and not isinstance(value, str):
        if len(value) > 3:
            return f"<{len(value)} values>"
        return "[" + ", ".join(_short(v) for v in value) + "]"
    return str(value)


def conditions(info: Mapping[str, Any]) -> str:
    """The plant's conditions in one line: model error, disturbance, friction, uncertainty.

    Only what differs from the nominal plant is named; ``"nominal plant"`` if nothing does.
    """
    parts = []
    for key, label in (("model_error", "model error"), ("disturbance", "disturbance"),
                       ("friction", "friction")):  # fmt: skip
        value = info.get(key)
        if value not in (None, "None", "0", "0.0", 0, 0.0):
            parts.append(f"{label} {_short(value)}")
    uncertainty = info.get("uncertainty")
    if isinstance(uncertainty, Mapping):
        for key, value in uncertainty.items():
            plain = value in (None, 0, 0.0, False, [], "none", "None")
            if plain or (key.endswith("_scale") and value == 1.0):
                continue
            parts.append(f"{key}={_short(value)}")
    return ", ".join(parts) if parts else "nominal plant"


def _worst(values: Any) -> tuple[float, int] | None:
    """The largest entry of a per-joint list and its joint, or None (no such list)."""
    if not isinstance(values, Sequence) or isinstance(values, str) or not values:
        return None
    arr = np.asarray(values, dtype=float)
    if np.all(np.isnan(arr)):
        return float("nan"), 0
    j = int(np.nanargmax(arr))
    return float(arr[j]), j


def _headline(result: TrackingResult) -> dict[str, Any]:
    """The run's metrics (every sample's, else those of the log), without a warning."""
    if result.run_metrics is not None:
        return result.run_metrics
    with warnings.catch_warnings():  # a short run: NaN metrics, said in the repr
        warnings.simplefilter("ignore")
        return result.metrics_at(result.t_settle)


def result_facts(result: TrackingResult) -> list[tuple[str, str]]:
    """``(label, text)`` pairs of the reprs: the run, the plant and the headline metrics.

    The metrics are each the worst joint's (named): max |e| and RMSE after ``t_settle``
    [rad, m for a prismatic joint], max |τ| [N·m or N], the plant's required effort if the
    run has it, the commanded torque's largest rate [N·m/s] and, with a rate limit, its
    fraction of samples above it.
    """
    info = result.info
    labels = joint_labels(result)
    k = result.t.size
    duration = float(result.t[-1] - result.t[0]) if k else 0.0
    dt = info.get("dt", float(np.median(np.diff(result.t))) if k > 1 else float("nan"))
    facts = [
        ("controller", str(info.get("label") or info.get("controller", "?"))),
        ("robot", f"{info.get('robot', '?')}, n = {result.n}"),
        ("samples", f"{k} samples over {duration:g} s, dt = {_short(dt)} s"),
        ("plant", conditions(info)),
    ]
    if "diverged_at" in info:
        facts.append(("diverged at", f"{_short(info['diverged_at'])} s"))
    if k == 0:
        return facts
    try:
        metrics = _headline(result)
    except (ValueError, IndexError, TypeError):  # a result built by hand, inconsistent
        return facts
    after = f"after {result.t_settle:g}s"
    kinds = info.get("joint_types")
    prismatic = [k == "prismatic" for k in kinds] if isinstance(kinds, list) else []
    for key, label in (("max_abs_error", "max |e|"), ("rmse", "rmse"), ("max_abs_tau", "max |τ|")):
        worst = _worst(metrics.get(key))
        if worst:
            linear = len(prismatic) == result.n and prismatic[worst[1]]
            unit = (
                ("m" if linear else "rad") if key != "max_abs_tau" else ("N" if linear else "N·m")
            )
            facts.append((f"{label} {after}" if key != "max_abs_tau" else label,
                          _value(worst, labels, unit)))  # fmt: skip
    effort = metrics.get("required_effort")
    if isinstance(effort, (int, float)) and not math.isnan(effort):
        facts.append(("required effort", f"{effort:.3g} (of the torque limit)"))
    rate = _worst(metrics.get("max_tau_rate"))
    if rate:
        unit = "N/s" if len(prismatic) == result.n and prismatic[rate[1]] else "N·m/s"
        facts.append(("max commanded |dτ/dt|", _value(rate, labels, unit)))
    over = _worst(metrics.get("rate_exceeded_fraction"))
    if over and not math.isnan(over[0]):
        share = f"{100 * over[0]:.3g} % of samples ({labels[over[1]]})"
        facts.append(("over the rate limit", share))
    return facts


def _value(worst: tuple[float, int], labels: list[str], unit: str) -> str:
    value, j = worst
    return "nan" if math.isnan(value) else f"{value:.3g} {unit} ({labels[j]})"


def result_repr(result: TrackingResult) -> str:
    """A few lines: the run, its plant, its headline metrics."""
    facts = dict(result_facts(result))
    head = (
        f"TrackingResult({facts.pop('controller')} on {facts.pop('robot')}, {facts.pop('samples')})"
    )
    plant = f"  plant: {facts.pop('plant')}"
    rest = "; ".join(f"{k}: {v}" for k, v in facts.items())
    return "\n".join([head, plant, *([f"  {rest}"] if rest else [])])
