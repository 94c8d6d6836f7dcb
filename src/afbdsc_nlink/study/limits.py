"""A study's arguments that are checked before any work: its progress callback, its memory.

:func:`check_memory` estimates what a study keeps here (the sampled plants, the table, the
logs) and one batch in flight, and refuses a study that cannot fit in the memory this machine
has available, with both figures, before anything is allocated: such a study would otherwise
fail with a raw ``MemoryError`` after seconds of work, or make the machine swap.
"""

from __future__ import annotations

from .._memory import available_memory
from ..errors import InvalidInputError

__all__ = ["available_memory", "check_memory", "study_bytes"]

#: Bytes per sampled plant (its ``PlantDraw`` and the sampling's arrays; measured: ~330).
_DRAW_BYTES = 400

#: Columns of a study's table (the uncertainty fields, the metrics, the rest: at least 24).
_COLUMNS = 24

#: Bytes per table cell, counting the copies of a batch's columns and of the concatenation.
_CELL_BYTES = 24

#: Bytes per run, step and joint of a batch in flight (the loop's working arrays; measured
#: on the two-link arm: ~72).
_STEP_BYTES = 80


def study_bytes(
    runs: int, controllers: int, n: int, steps: int, batch: int, log_samples: int | None
) -> int:
    """A lower bound of the bytes a study needs here: plants, table, logs, one batch."""
    total = runs * _DRAW_BYTES + runs * controllers * _COLUMNS * _CELL_BYTES
    if log_samples is not None:  # t, q and tau of every run, and their copy in the store
        total += runs * controllers * log_samples * (2 * n * 8) * 2
    total += min(batch, runs) * (steps + 1) * n * _STEP_BYTES
    return total


def check_memory(needed: int, what: str, available: int | None = None) -> None:
    """Refuse a study of ``needed`` bytes when this machine has less available."""
    available = available_memory() if available is None else available
    if available is None or needed <= available:
        return
    raise InvalidInputError(
        f"{what} needs at least {_size(needed)} of memory (the sampled plants, the table, "
        f"the logs and a batch in flight); this machine has {_size(available)} available: "
        "give fewer runs (or a larger log_every, a smaller batch_size)"
    )


def _size(count: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB"):
        if count < 1000 or unit == "TB":
            return f"{count:.3g} {unit}"
        count /= 1000
    raise AssertionError("unreachable")
