"""How much memory a run's logs would take, against what the machine has (the study's reading)."""

from __future__ import annotations

from collections.abc import Callable

from ..errors import InvalidInputError

__all__ = ["available_memory", "check_log_fits", "format_bytes"]


def available_memory() -> int | None:
    """``study.limits.available_memory``, imported when called (``--help`` stays instant)."""
    from ..study.limits import available_memory as library

    return library()


def format_bytes(size: float) -> str:
    """``size`` in B, KiB, MiB, GiB or TiB, three significant digits."""
    for unit in ("B", "KiB", "MiB", "GiB"):
        if size < 1024:
            return f"{size:.3g} {unit}"
        size /= 1024
    return f"{size:.3g} TiB"


def check_log_fits(
    need: float, what: str, hint: Callable[[float], str], available: int | None = None
) -> None:
    """Refuse a run whose logs need more than half the available memory.

    Parameters
    ----------
    need : float
        Bytes the logs would take; ``what``: how they were counted, for the message.
    hint : callable
        ``hint(factor)`` says how to fit (``factor`` = how many times too large).
    available : int, optional
        Bytes available (default: ``study.limits.available_memory``, the library's reading;
        where the machine does not say, nothing is refused).

    Raises
    ------
    InvalidInputError
        With the size it would take, the memory available and the hint.
    """
    free = available_memory() if available is None else available
    budget = None if free is None else free / 2  # the rest: figures, files, the interpreter
    if budget is not None and need > budget:
        raise InvalidInputError(
            f"the logs of this run would take {format_bytes(need)} ({what}), more than half "
            f"the memory available ({format_bytes(free or 0)}); {hint(need / budget)}"
        )
