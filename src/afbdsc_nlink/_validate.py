"""Input checks shared by every layer: each error names the parameter and what was expected.

Numbers are Python or numpy reals; ``bool``, ``str``, ``None`` and complex values are refused
where a number is expected (``True`` is not a duration), numpy scalars are accepted.
"""

from __future__ import annotations

import math
import numbers
import sys
from collections.abc import Sequence
from typing import Any

import numpy as np

from .errors import InvalidInputError

__all__ = ["call_of_time", "choice", "integer", "number", "per_joint", "vector"]


def _is_real(value: object) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


def number(
    name: str,
    value: Any,
    *,
    minimum: float | None = None,
    strict: bool = True,
    unit: str = "",
) -> float:
    """``value`` as a finite float, > ``minimum`` (``strict``) or >= it.

    Raises
    ------
    InvalidInputError
        Naming ``name``, the value and the range expected.
    """
    bound = ""
    if minimum is not None:
        bound = f" {'>' if strict else '>='} {minimum:g}"
    expected = f"a finite number{bound}{' ' + unit if unit else ''}"
    if not _is_real(value):
        raise InvalidInputError(
            f"{name} must be {expected}, got {value!r} ({type(value).__name__})"
        )
    x = float(value)
    if not math.isfinite(x) or (minimum is not None and (x <= minimum if strict else x < minimum)):
        raise InvalidInputError(f"{name} must be {expected}, got {value!r}")
    return x


def integer(name: str, value: Any, *, minimum: int = 0) -> int:
    """``value`` as an int >= ``minimum`` (numpy integers accepted, bools refused)."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral):
        raise InvalidInputError(
            f"{name} must be an integer >= {minimum}, got {value!r} ({type(value).__name__})"
        )
    if int(value) < minimum:
        raise InvalidInputError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def vector(name: str, value: Any, n: int | None = None, *, broadcast: bool = True) -> np.ndarray:
    """``value`` as a finite float array of shape ``(n,)`` (a scalar is broadcast if allowed)."""
    if isinstance(value, str | bytes) or value is None:
        raise InvalidInputError(f"{name} must be a number or numbers, got {value!r}")
    try:
        arr = np.atleast_1d(np.asarray(value))
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be a number or numbers, got {value!r}") from exc
    if arr.dtype.kind not in "iuf":
        raise InvalidInputError(f"{name} must be real numbers, got {value!r} (dtype {arr.dtype})")
    arr = arr.astype(float)
    if arr.ndim != 1:
        raise InvalidInputError(f"{name} must be a scalar or a 1-D array, got shape {arr.shape}")
    if n is not None:
        if arr.shape == (1,) and broadcast:
            arr = np.full(n, arr[0])
        elif arr.shape != (n,):
            raise InvalidInputError(f"{name} must have shape ({n},), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{name} must be finite, got {arr}")
    return arr


def per_joint(name: str, value: Any, n: int) -> np.ndarray:
    """A gain given as one number or one value per joint, as an ``(n,)`` array (a copy)."""
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.size == 1:
        return np.full(n, arr[0])
    if arr.shape != (n,):
        raise InvalidInputError(
            f"{name} has {arr.size} per-joint values but the robot has n = {n} joints"
        )
    return arr.copy()


def choice(name: str, value: object, allowed: Sequence[str]) -> None:
    """Refuse ``value`` unless it is one of ``allowed`` (the message lists them)."""
    if not isinstance(value, str) or value not in allowed:
        raise InvalidInputError(f"{name} must be one of {list(allowed)}, got {value!r}")


def call_of_time(label: str, fn: Any, t: float) -> Any:
    """``fn(t)``; a function that does not take one argument is named as ``label``."""
    try:
        return fn(t)
    except TypeError as exc:
        if "positional argument" in str(exc) or "takes" in str(exc):
            raise InvalidInputError(
                f"{label} must be a function of one argument t [s]: {exc}"
            ) from exc
        raise


def is_dask_client(obj: object) -> bool:
    """``obj`` is a ``dask.distributed.Client`` (never true if distributed was not imported)."""
    distributed = sys.modules.get("distributed")
    client = getattr(distributed, "Client", None)
    return isinstance(client, type) and isinstance(obj, client)
