"""A tune's config as plain data: its plants (:class:`Uncertainty`) and its signals, both ways.

A tune stores what it ran in its study and in ``tuning.json`` as JSON; these read it back into
the objects a validation or a resumed tune runs again.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..sim.actuation import Actuation
from ..sim.sensing import Sensing
from ..sim.uncertainty import DRAW_FIELDS, Uncertainty

__all__ = ["describe_uncertainty", "signals_of", "uncertainty_of"]


def signals_of(config: Mapping[str, Any]) -> dict[str, Any]:
    """The scenario fields of a tune's signals, from its config (what ``signal_info`` wrote)."""
    out: dict[str, Any] = {}
    if config.get("sensing") is not None:
        fields: dict[str, Any] = {
            k: tuple(v) if isinstance(v, list) else v for k, v in config["sensing"].items()
        }
        out["sensing"] = Sensing(**fields)
    if config.get("actuation") is not None:
        out["actuation"] = Actuation(**config["actuation"])
    for name in ("torque_rate_limit", "error_bound", "torque_bound"):
        if config.get(name) is not None:
            out[name] = config[name]
    return out


def describe_uncertainty(uncertainty: Uncertainty) -> dict[str, Any]:
    """JSON-able, with each field's kind: ``{"payload": ["range", 0.0, 2.0], ...}``."""
    out: dict[str, Any] = {}
    for name, *_ in DRAW_FIELDS:
        value = getattr(uncertainty, name)
        kind = uncertainty.kind(name)
        if kind == "range":
            out[name] = ["range", float(value[0]), float(value[1])]
        elif kind == "values":
            out[name] = ["values", [float(v) for v in value]]
        else:
            out[name] = ["constant", float(value)]
    return out


def uncertainty_of(described: dict[str, Any]) -> Uncertainty:
    """The :class:`Uncertainty` that :func:`describe_uncertainty` described."""
    values: dict[str, Any] = {}
    for name, item in described.items():
        if item[0] == "range":
            values[name] = (item[1], item[2])
        elif item[0] == "values":
            values[name] = np.asarray(item[1], dtype=float)
        else:
            values[name] = item[1]
    return Uncertainty(**values)
