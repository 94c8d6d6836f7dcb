"""What :class:`~afbdsc_nlink.sim.sensing.Sensing` and ``Actuation`` share.

The field metadata (``unit``, ``help``, ``minimum``, ``strict``) that validates a field and
names it in an error, the first-order low-pass of libfranka (``lowpassFilter``), and the
per-run random streams: stream ``s`` of a run seeded ``seed`` is ``default_rng([seed, s])``,
so what a run draws depends on its own seed and settings only, never on the other runs of
its batch (a study's row is its single run to the last bit).
"""

from __future__ import annotations

import math
from dataclasses import Field, field, fields
from typing import Any

import numpy as np

from .._validate import integer, number, vector
from ..errors import InvalidInputError

__all__ = ["check_fields", "lowpass_gain", "numeric", "per_joint_values", "stream"]


def numeric(
    default: Any,
    unit: str,
    help: str,
    minimum: float | None = 0.0,
    strict: bool = False,
    per_joint: bool = False,
) -> Any:
    """A dataclass field with its metadata: ``unit``, ``help``, ``minimum``, ``strict``.

    ``per_joint``: a tuple of values (one per joint) is accepted as well as one number.
    """
    return field(
        default=default,
        metadata={"unit": unit, "help": help, "minimum": minimum, "strict": strict,
                  "per_joint": per_joint},
    )  # fmt: skip


def _check(owner: str, f: Field[Any], value: Any) -> Any:
    meta = f.metadata
    label = f"{owner} {f.name}"
    unit, low, strict = meta["unit"], meta["minimum"], meta["strict"]
    if isinstance(f.default, bool):
        if not isinstance(value, bool | np.bool_):
            raise InvalidInputError(
                f"{label} must be True or False, got {value!r}", field=f.name, value=value
            )
        return bool(value)
    if isinstance(f.default, int):
        return integer(label, value, minimum=int(low or 0), field=f.name)
    if isinstance(value, tuple | list | np.ndarray):  # one value per joint
        if not meta.get("per_joint") or len(value) == 0:
            what = "one number or one per joint" if meta.get("per_joint") else "one number"
            raise InvalidInputError(
                f"{label} must be {what} [{unit}], got {value!r}", field=f.name, value=value
            )
        arr = vector(label, value, field=f.name)
        for v in arr:
            number(label, float(v), minimum=low, strict=strict, unit=unit, field=f.name)
        return tuple(float(v) for v in arr)
    return number(label, value, minimum=low, strict=strict, unit=unit, field=f.name)


def check_fields(obj: Any) -> None:
    """Validate and normalise every numeric field of ``obj`` from its metadata, in place."""
    owner = type(obj).__name__
    for f in fields(obj):
        if "unit" in f.metadata:
            object.__setattr__(obj, f.name, _check(owner, f, getattr(obj, f.name)))


def per_joint_values(owner: str, name: str, value: float | tuple[float, ...], n: int) -> np.ndarray:
    """A field's value as ``(n,)`` (one value broadcast), or a clear error on a wrong length."""
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.size not in (1, n):
        raise InvalidInputError(
            f"{owner} {name} has {arr.size} values; the robot has n = {n} joints (give one "
            "value for all or one per joint)",
            field=name, value=value,
        )  # fmt: skip
    return np.broadcast_to(arr, (n,)).copy()


def lowpass_gain(cutoff_hz: float, dt: float) -> float:
    """The weight ``a`` of ``y_k = a x_k + (1 − a) y_{k−1}``: cutoff [Hz], period ``dt`` [s].

    libfranka's ``lowpassFilter``: ``a = dt / (dt + 1 / (2π f_c))``; 1 (no filter) for
    ``f_c = 0`` (our "off"). Its gain is ``1/√2`` at ``f_c`` as ``f_c dt → 0`` (the
    continuous first-order filter ``1 / (1 + s / (2π f_c))``); at 100 Hz and 1 kHz it is 0.62.
    """
    if cutoff_hz <= 0.0:
        return 1.0
    return dt / (dt + 1.0 / (2.0 * math.pi * cutoff_hz))


def stream(seed: int, index: int) -> np.random.Generator:
    """Random stream ``index`` of the run seeded ``seed``."""
    return np.random.default_rng([seed, index])
