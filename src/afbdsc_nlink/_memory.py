"""What a run's log takes, against the memory this machine has: checked before it is allocated.

:func:`check_log_memory` refuses a horizon whose log (``t``, ``q``, ``dq``, ``q_d``, ``dq_d``,
``tau`` and ``theta_norm`` of every kept sample, and the saturation flags under a torque
limit) would take more than half the memory available (:func:`available_memory`): numpy would
otherwise fail with a raw ``ValueError: Maximum allowed size exceeded`` or a ``MemoryError``
after the set-up, or make the machine swap. The other half is left to the figures, the files
and the interpreter.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable

from .errors import InvalidInputError

__all__ = ["available_memory", "check_log_memory", "format_bytes", "log_bytes"]


def available_memory() -> int | None:
    """Bytes of memory this process may still take now (None where the machine cannot tell).

    The machine's available memory (``/proc/meminfo``, else ``sysconf``), no more than what
    is left of the process's address-space limit (``ulimit -v``) where one is set: the limit
    less the address space in use (``VmSize`` in ``/proc/self/status``, where readable; else
    the whole limit).
    """
    found: int | None = None
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    found = int(line.split()[1]) * 1024
                    break
    except (OSError, ValueError, IndexError):
        pass
    if found is None:
        try:
            found = int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
        except (AttributeError, OSError, ValueError):
            pass
    try:
        import resource

        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    except (ImportError, OSError, ValueError):  # no such limit on this system
        return found
    if soft == resource.RLIM_INFINITY or soft <= 0:
        return found
    left = max(int(soft) - (_address_space_in_use() or 0), 0)
    return left if found is None else min(found, left)


def _address_space_in_use(status: str = "/proc/self/status") -> int | None:
    """Bytes of address space this process holds (``VmSize`` of ``status``); None unknown."""
    try:
        with open(status, encoding="ascii") as f:
            for line in f:
                if line.startswith("VmSize:"):
                    return int(line.split()[1]) * 1024  # in kB
    except (OSError, ValueError, IndexError):
        pass
    return None


def format_bytes(size: float) -> str:
    """``size`` in B, KiB, MiB, GiB or TiB, three significant digits."""
    for unit in ("B", "KiB", "MiB", "GiB"):
        if size < 1024:
            return f"{size:.3g} {unit}"
        size /= 1024
    return f"{size:.3g} TiB"


def log_bytes(steps: int, log_every: int, n: int, *, limited: bool = False) -> tuple[int, int]:
    """``(samples, bytes per sample)`` of one run's log of ``steps`` control periods.

    ``steps // log_every + 2`` samples (the first, every ``log_every``-th, the last); per
    sample five float64 vectors of ``n`` (``q``, ``dq``, ``q_d``, ``dq_d``, ``tau``) and three
    scalars (``t``, ``theta_norm`` of the two networks), and one bool per joint under a torque
    limit (``limited``: the saturation flags).
    """
    return steps // log_every + 2, 8 * (5 * n + 3) + (n if limited else 0)


def check_log_memory(
    steps: int,
    log_every: int,
    n: int,
    *,
    runs: int = 1,
    limited: bool = False,
    hint: Callable[[float], str] | None = None,
    field: str = "timing.log_every",
    available: int | None = None,
) -> None:
    """Refuse ``runs`` logs (:func:`log_bytes`) that need more than half the memory available.

    Parameters
    ----------
    steps, log_every, n : int
        Control periods of each run, the log's stride, the joints.
    runs : int
        Runs whose logs are kept at once (default 1).
    limited : bool
        A torque limit: the log keeps the saturation flags.
    hint : callable, optional
        ``hint(factor)`` says how to fit, ``factor`` the times too large (default: the
        ``log_every`` that fits, or a shorter duration).
    field : str
        The ``.field`` of the error (default ``"timing.log_every"``).
    available : int, optional
        Bytes available (default :func:`available_memory`; where the machine does not say,
        nothing is refused).

    Raises
    ------
    InvalidInputError
        With the bytes the logs would take, how they were counted, the memory available and
        the hint.
    """
    free = available_memory() if available is None else available
    samples, per_sample = log_bytes(steps, log_every, n, limited=limited)
    need = float(runs) * samples * per_sample
    if free is None or need <= free / 2:
        return
    factor = need / (free / 2)
    if hint is None:
        advice = (
            f"keep fewer samples with log_every={math.ceil(log_every * factor)} or more (the "
            "metrics still cover every control sample), or a shorter duration"
        )
    else:
        advice = hint(factor)
    counted = f"{runs} run{'s' if runs > 1 else ''} x {samples:,} samples x {per_sample} bytes"
    raise InvalidInputError(
        f"the logs of this run would take {format_bytes(need)} ({counted} for n = {n} joints), "
        f"more than half the memory available ({format_bytes(free)}); {advice}",
        field=field,
    )
