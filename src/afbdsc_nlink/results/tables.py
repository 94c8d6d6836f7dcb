"""A result as a table and as text: ``to_pandas``, the joint labels, the plant's conditions.

Used by :class:`~afbdsc_nlink.results.TrackingResult` and by the figures' titles. pandas is
only needed for :func:`result_frame` (the ``sweep`` extra).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import MissingExtraError

if TYPE_CHECKING:  # only for annotations
    from .result import TrackingResult

__all__ = ["conditions", "joint_labels", "require_pandas", "result_frame"]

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
