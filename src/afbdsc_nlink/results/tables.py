"""A result as text: its joint labels and the plant's conditions (the figures' titles)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # only for annotations
    from .result import TrackingResult

__all__ = ["conditions", "joint_labels"]


def joint_labels(result: TrackingResult) -> list[str]:
    """The joint names in ``info`` (``joint 1``, ... if it has none for each joint)."""
    names = result.info.get("joint_names") or []
    return list(names) if len(names) == result.n else [f"joint {i + 1}" for i in range(result.n)]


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
