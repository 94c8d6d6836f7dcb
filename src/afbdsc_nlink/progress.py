"""A one-line progress display on stderr for long runs."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable

__all__ = ["progress_bar"]


def progress_bar(label: str, width: int = 30) -> Callable[[float], None]:
    """A callback ``f(fraction)`` that redraws ``label [####....] 42% 1.2 s`` on stderr."""
    start = time.perf_counter()
    tty = sys.stderr.isatty()
    last = [-1]

    def update(fraction: float) -> None:
        pct = int(100 * min(max(fraction, 0.0), 1.0))
        if not tty and pct < 100 and pct // 25 == last[0] // 25:
            return  # in a log, print at 0, 25, 50, 75 and 100 % only
        if pct == last[0]:
            return
        last[0] = pct
        filled = width * pct // 100
        bar = "#" * filled + "." * (width - filled)
        end = "\n" if pct >= 100 else ("\r" if tty else "\n")
        elapsed = time.perf_counter() - start
        sys.stderr.write(f"{label} [{bar}] {pct:3d}% {elapsed:6.1f} s{end}")
        sys.stderr.flush()

    return update
