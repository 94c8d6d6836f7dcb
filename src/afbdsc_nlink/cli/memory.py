"""How much memory a run's logs would take, against what the machine has."""

from __future__ import annotations

import math
from collections.abc import Callable

from ..errors import InvalidInputError

__all__ = ["FALLBACK_MEMORY", "available_memory", "check_log_fits", "format_bytes"]

#: Used when the machine does not say how much memory is available [bytes].
FALLBACK_MEMORY = 8 * 2**30


def available_memory() -> int:
    """Memory this process may still allocate [bytes], from ``/proc/meminfo`` and ulimit.

    :data:`FALLBACK_MEMORY` where the machine does not say.
    """
    limit = math.inf
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    limit = int(line.split()[1]) * 1024
                    break
    except (OSError, ValueError, IndexError):
        pass
    try:
        import resource

        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
        if soft != resource.RLIM_INFINITY and soft > 0:
            limit = min(limit, soft)
    except (ImportError, OSError, ValueError):
        pass
    return int(FALLBACK_MEMORY if math.isinf(limit) else limit)


def format_bytes(size: float) -> str:
    """``size`` in B, KiB, MiB, GiB or TiB, three significant digits."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if size < 1024 or unit == "TiB":
            return f"{size:.3g} {unit}"
        size /= 1024
    return f"{size:.3g} TiB"  # pragma: no cover


def check_log_fits(
    need: float,
    what: str,
    hint: Callable[[float], str],
    available: int | None = None,
) -> None:
    """Refuse a run whose logs need more than half the available memory.

    Parameters
    ----------
    need : float
        Bytes the logs would take.
    what : str
        How ``need`` was counted, for the message.
    hint : callable
        ``hint(factor)`` says how to fit (``factor`` = how many times too large).
    available : int, optional
        Bytes available (default :func:`available_memory`).

    Raises
    ------
    InvalidInputError
        With the size it would take, the memory available and the hint.
    """
    free = available_memory() if available is None else available
    budget = free / 2  # the rest: the figures, the saved files, the interpreter
    if need > budget:
        raise InvalidInputError(
            f"the logs of this run would take {format_bytes(need)} ({what}), more than half "
            f"the memory available ({format_bytes(free)}); {hint(need / budget)}"
        )
