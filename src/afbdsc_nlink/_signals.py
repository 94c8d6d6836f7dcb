"""Ctrl-C and SIGTERM while a run's folder is written and swapped (:mod:`._outputs`).

:func:`_sigint_deferred` holds both signals while a folder is deleted or swapped, and delivers
them once that is done; while the folder is open, SIGTERM under its default action raises
:class:`Terminated`, so that it unwinds (and the half-written folder is deleted) as Ctrl-C
does. Only the standard library is imported here.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from typing import Any

__all__ = ["Terminated"]


#: The signals held while a folder is deleted or swapped: Ctrl-C and ``kill``'s default.
_HELD = (signal.SIGINT, signal.SIGTERM)


@contextlib.contextmanager
def _sigint_deferred() -> Iterator[None]:
    """Ctrl-C and SIGTERM wait until the block is done (main thread only), then are delivered.

    Delivered as the handler in place before would have: a Python handler is called (the
    default raises ``KeyboardInterrupt``), the default action is raised again, an ignored
    signal stays ignored.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = {signum: signal.getsignal(signum) for signum in _HELD}
    held = [signum for signum, handler in previous.items() if handler is not None]
    for signum in held:  # a handler set outside Python (None) cannot be restored: left alone
        signal.signal(signum, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        for signum in held:
            signal.signal(signum, previous[signum])
        for got in dict.fromkeys(caught):  # each signal once, in the order it came
            handler = previous[signal.Signals(got)]
            if callable(handler):
                handler(got, None)
            elif handler == signal.SIG_DFL:
                signal.raise_signal(got)


class Terminated(BaseException):  # noqa: N818 - a signal, as KeyboardInterrupt is
    """SIGTERM arrived while a run wrote its folder: it unwinds as Ctrl-C does."""


def _terminate(signum: int, frame: Any) -> None:
    raise Terminated


def _raise_on_sigterm() -> Any:
    """Make SIGTERM raise :class:`Terminated` (main thread, default action only).

    Returns what to give back to :func:`_restore_sigterm` (None: nothing was changed).
    """
    if threading.current_thread() is not threading.main_thread():
        return None
    if signal.getsignal(signal.SIGTERM) != signal.SIG_DFL:  # a handler of the caller's
        return None
    signal.signal(signal.SIGTERM, _terminate)
    return signal.SIG_DFL


def _restore_sigterm(previous: Any) -> None:
    if previous is not None:
        signal.signal(signal.SIGTERM, previous)
