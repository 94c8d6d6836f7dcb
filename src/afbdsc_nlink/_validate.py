"""Input checks shared by every layer: each error names the parameter and what was expected.

Numbers are Python or numpy reals; ``bool``, ``str``, ``None`` and complex values are refused
where a number is expected (``True`` is not a duration), numpy scalars are accepted.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import sys
from collections.abc import Sequence
from typing import Any

import numpy as np

from .errors import InvalidInputError

__all__ = [
    "FieldInfo",
    "call_of_time",
    "check_numbers",
    "choice",
    "field_info",
    "integer",
    "meta",
    "number",
    "per_joint",
    "vector",
]


def _field(name: str, field: str | None) -> str | None:
    """The error's ``.field``: the one given, else ``name`` if it is an identifier."""
    if field is not None:
        return field
    return name if name.isidentifier() else None


def _is_real(value: object) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


def number(
    name: str,
    value: Any,
    *,
    minimum: float | None = None,
    strict: bool = True,
    unit: str = "",
    field: str | None = None,
) -> float:
    """``value`` as a finite float, > ``minimum`` (``strict``) or >= it.

    Raises
    ------
    InvalidInputError
        Naming ``name``, the value and the range expected; its ``.field`` is ``field`` (default
        ``name`` if that is an identifier).
    """
    key = _field(name, field)
    bound = ""
    if minimum is not None:
        bound = f" {'>' if strict else '>='} {minimum:g}"
    expected = f"a finite number{bound}{' ' + unit if unit else ''}"
    if not _is_real(value):
        raise InvalidInputError(
            f"{name} must be {expected}, got {value!r} ({type(value).__name__})",
            field=key, value=value,
        )  # fmt: skip
    x = float(value)
    if not math.isfinite(x) or (minimum is not None and (x <= minimum if strict else x < minimum)):
        raise InvalidInputError(f"{name} must be {expected}, got {value!r}", field=key, value=value)
    return x


def integer(name: str, value: Any, *, minimum: int = 0, field: str | None = None) -> int:
    """``value`` as an int >= ``minimum`` (numpy integers accepted, bools refused)."""
    key = _field(name, field)
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral):
        raise InvalidInputError(
            f"{name} must be an integer >= {minimum}, got {value!r} ({type(value).__name__})",
            field=key, value=value,
        )  # fmt: skip
    if int(value) < minimum:
        raise InvalidInputError(
            f"{name} must be an integer >= {minimum}, got {value!r}", field=key, value=value
        )
    return int(value)


def vector(
    name: str,
    value: Any,
    n: int | None = None,
    *,
    broadcast: bool = True,
    field: str | None = None,
) -> np.ndarray:
    """``value`` as a finite float array of shape ``(n,)`` (a scalar is broadcast if allowed)."""
    key = _field(name, field)
    if isinstance(value, str | bytes) or value is None:
        raise InvalidInputError(
            f"{name} must be a number or numbers, got {value!r}", field=key, value=value
        )
    try:
        arr = np.atleast_1d(np.asarray(value))
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(
            f"{name} must be a number or numbers, got {value!r}", field=key, value=value
        ) from exc
    if arr.dtype.kind not in "iuf":
        raise InvalidInputError(
            f"{name} must be real numbers, got {value!r} (dtype {arr.dtype})",
            field=key,
            value=value,
        )
    arr = arr.astype(float)
    if arr.ndim != 1:
        raise InvalidInputError(
            f"{name} must be a scalar or a 1-D array, got shape {arr.shape}", field=key, value=value
        )
    if n is not None:
        if arr.shape == (1,) and broadcast:
            arr = np.full(n, arr[0])
        elif arr.shape != (n,):
            raise InvalidInputError(
                f"{name} must have shape ({n},), got {arr.shape}", field=key, value=value
            )
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{name} must be finite, got {arr}", field=key, value=value)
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


def choice(name: str, value: object, allowed: Sequence[str], *, field: str | None = None) -> None:
    """Refuse ``value`` unless it is one of ``allowed`` (the message lists them)."""
    if not isinstance(value, str) or value not in allowed:
        raise InvalidInputError(
            f"{name} must be one of {list(allowed)}, got {value!r}",
            field=_field(name, field), value=value,
        )  # fmt: skip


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


def meta(help: str, unit: str = "", minimum: float | None = None, strict: bool = True) -> dict:
    """The metadata of a user-facing numeric field: ``field(default=..., metadata=meta(...))``.

    Parameters
    ----------
    help : str
        One line: what the field is (``--help`` prints it).
    unit : str
        Its unit (``"s"``, ``"1/s"``, ``"N·m"``; ``""``: none).
    minimum : float or None
        The lowest value allowed (None: any finite number).
    strict : bool
        Whether ``minimum`` itself is refused.
    """
    return {"help": help, "unit": unit, "minimum": minimum, "strict": strict}


@dataclasses.dataclass(frozen=True)
class FieldInfo:
    """One numeric field of a frozen dataclass, read from its metadata (:func:`meta`).

    Attributes
    ----------
    name : str
        The field's name (``tau_f``).
    default : object
        Its default (``dataclasses.MISSING`` if none).
    help, unit : str
    minimum : float or None
    strict : bool
    """

    name: str
    default: Any
    help: str
    unit: str
    minimum: float | None
    strict: bool

    @property
    def bound(self) -> str:
        """``"> 0"``, ``">= 0"`` or ``""``: the range in words."""
        if self.minimum is None:
            return ""
        return f"{'>' if self.strict else '>='} {self.minimum:g}"


def field_info(cls: Any) -> tuple[FieldInfo, ...]:
    """Every field of dataclass ``cls`` (or an instance) that carries :func:`meta`, in order."""
    out = []
    for f in dataclasses.fields(cls):
        m = f.metadata
        if "help" not in m:
            continue
        default = f.default
        if default is dataclasses.MISSING and f.default_factory is not dataclasses.MISSING:
            default = f.default_factory()
        out.append(
            FieldInfo(f.name, default, str(m["help"]), str(m.get("unit", "")),
                      m.get("minimum"), bool(m.get("strict", True)))
        )  # fmt: skip
    return tuple(out)


def check_numbers(obj: Any, *, skip: Sequence[str] = ()) -> None:
    """Check every :func:`meta` field of ``obj`` that holds one number against its metadata.

    The one reader of the metadata's bounds; a field of ``skip`` (or None where None is its
    default) is left to the class's own check; a sequence is refused as not one number.
    Raises :class:`InvalidInputError` with ``.field`` the field's name.
    """
    for info in field_info(obj):
        value = getattr(obj, info.name)
        if info.name in skip:
            continue
        if value is None and info.default is None:
            continue
        number(info.name, value, minimum=info.minimum, strict=info.strict, unit=info.unit)
