"""The search space of a controller with its own gains class: Slotine–Li's, sliding mode's.

Its names are the fields of the class its registry entry names (``gains=``), its default the
``TUNE_SPACE`` of its module; a range is a float field's, a list holds choices, one value is
fixed. Each end of a range and each choice is checked by building the class, so a refused
value is refused before any trial runs. :mod:`~afbdsc_nlink.tuning.space` holds the AFBDSC's
and dispatches here.
"""

from __future__ import annotations

import dataclasses
import importlib
import math
import numbers
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..errors import InvalidInputError
from ..registry import controller_entry

__all__ = ["gains_at", "gains_class_of", "is_number", "resolve_fields", "tune_space_of"]


def is_number(value: Any) -> bool:
    """A real number (not a bool, not text)."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


def gains_class_of(controller: str) -> type | None:
    """The gains dataclass a tune of ``controller`` searches, or None for the AFBDSC's.

    ``slotine_li``: :class:`~afbdsc_nlink.control.SlotineLiGains`; ``sliding_mode``:
    :class:`~afbdsc_nlink.control.SlidingModeGains` (the registry entry's ``gains``); None
    for a controller that takes ``AfbdscGains`` (the AFBDSC and BAFC).

    Raises
    ------
    InvalidInputError
        For an unknown controller, or one with neither (nothing to tune).
    """
    entry = controller_entry(controller)
    if entry.takes_gains:
        return None
    if entry.gains is None:
        raise InvalidInputError(
            f"controller {controller!r} has no gains a tune searches (neither AfbdscGains nor a "
            "gains class in its registry entry)"
        )
    module, _, name = entry.gains.partition(":")
    cls: type = getattr(importlib.import_module(module), name)
    return cls


def _space_names(space: Any) -> None:
    """Refuse a ``space`` that is not a mapping of text names."""
    if not isinstance(space, Mapping):
        raise InvalidInputError(
            f"space must map parameter names to ranges, choices or values, got "
            f"{type(space).__name__}"
        )
    names = [k for k in space if not isinstance(k, str)]
    if names:
        raise InvalidInputError(
            f"space must map parameter names (text) to entries, got the key(s) {names!r}"
        )


def resolve_fields(cls: type, controller: str, space: Mapping[str, Any] | None) -> dict[str, Any]:
    """The space of a controller searched in the fields of its gains class ``cls``."""
    out = tune_space_of(controller)
    if space is not None:
        _space_names(space)
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(space) - known)
        if unknown:
            raise InvalidInputError(
                f"space names unknown parameter(s) {unknown} of {controller}; its parameters "
                f"are the fields of {cls.__name__}: {sorted(known)}"
            )
        out.update(space)
    floats = {f.name for f in dataclasses.fields(cls) if f.type in ("float", float)}
    for name, entry in out.items():
        out[name] = _checked_field(cls, controller, name, entry, name in floats)
    return out


def _checked_field(cls: type, controller: str, name: str, entry: Any, real: bool) -> Any:
    """One entry of a gains-class space: a range of a float field, a list, or a value."""
    if isinstance(entry, tuple):
        if not real:
            raise InvalidInputError(
                f"space[{name!r}] of {controller} is a choice: give a list, got {entry!r}"
            )
        low, high, scale = checked_range(name, entry)
        for bound in (low, high):
            gains_at(cls, controller, {name: bound})  # each end is a value the gain takes
        return (low, high, scale)
    if isinstance(entry, list):
        if not entry:
            raise InvalidInputError(f"space[{name!r}] is an empty list of choices")
        for choice in entry:
            gains_at(cls, controller, {name: choice})
        return list(entry)
    gains_at(cls, controller, {name: entry})
    return entry


def range_shaped(entry: tuple[Any, ...]) -> bool:
    """Whether ``entry`` has a range's shape ``(low, high[, "log"|"linear"])``."""
    return len(entry) == 2 or (len(entry) == 3 and entry[2] in ("log", "linear"))


def checked_range(name: str, entry: tuple[Any, ...]) -> tuple[float, float, str]:
    """``(low, high, scale)`` of a range entry ``(low, high[, "log"|"linear"])``, checked.

    The one check of a space's range, for the AFBDSC's space and a gains class's alike.
    """
    if not range_shaped(entry):
        raise InvalidInputError(
            f"space[{name!r}] must be (low, high) (log scale), (low, high, 'linear') or a "
            f"list of choices, got {entry!r}"
        )
    if not all(is_number(v) for v in entry[:2]):
        raise InvalidInputError(
            f"space[{name!r}] must be a numeric range (low, high[, 'log'|'linear']), got {entry!r}"
        )
    low, high = float(entry[0]), float(entry[1])
    log = len(entry) == 2 or entry[2] == "log"
    if not (math.isfinite(low) and math.isfinite(high) and low < high):
        raise InvalidInputError(f"space[{name!r}] needs finite low < high, got {entry!r}")
    if (log and low <= 0) or low < 0:
        raise InvalidInputError(
            f"space[{name!r}] low must be > 0 on a log scale (>= 0 on a linear one), got {entry!r}"
        )
    return low, high, "log" if log else "linear"


def gains_at(cls: type, controller: str, point: Mapping[str, Any]) -> Any:
    """``cls(**point)``, a refusal as :class:`InvalidInputError` naming the point."""
    for name, value in point.items():
        if isinstance(value, str) or value is None:
            raise InvalidInputError(
                f"space: {controller}'s {name} must be a number or a bool, got {value!r}"
            )
    try:
        return cls(**point)
    except (InvalidInputError, TypeError, ValueError) as exc:
        raise InvalidInputError(
            f"space: the point {dict(point)!r} of {controller} is refused: {exc}"
        ) from exc


def tune_space_of(controller: str) -> dict[str, Any]:
    """A copy of the ``TUNE_SPACE`` its registry entry names (``tune_space="module:NAME"``).

    Raises
    ------
    InvalidInputError
        For a controller whose entry names none.
    """
    entry = controller_entry(controller)
    if entry.tune_space is None:
        raise InvalidInputError(f"controller {controller!r} names no default tune space")
    module, _, name = entry.tune_space.partition(":")
    return dict(getattr(importlib.import_module(module), name))
