"""The library's logger: ``logging.getLogger("afbdsc_nlink")``, and one per module under it.

The library reports progress and what it did through these loggers (INFO: a tune's trials,
where an animation is served; DEBUG: details), never by printing. It installs no handler but
a :class:`logging.NullHandler`: an application shows the messages by configuring logging
(``logging.basicConfig(level=logging.INFO)``), and the command line does so itself (``-v``
for DEBUG, ``--quiet`` for warnings only).

One kind of message cannot be left unseen: what the caller needs to go on, such as the URL
of a live view that blocks until a browser opens it. :func:`announce` logs it at INFO, and
writes it on stderr as well when no handler would show that record.
"""

from __future__ import annotations

import logging
import sys

__all__ = ["LOGGER_NAME", "announce", "get_logger", "shown"]

#: The name of the library's logger; every module's logger is a child of it.
LOGGER_NAME = "afbdsc_nlink"

logging.getLogger(LOGGER_NAME).addHandler(logging.NullHandler())


def get_logger(module: str) -> logging.Logger:
    """The logger of ``module`` (its ``__name__``, e.g. ``"afbdsc_nlink.tuning.search"``)."""
    if module != LOGGER_NAME and not module.startswith(LOGGER_NAME + "."):
        module = f"{LOGGER_NAME}.{module}"
    return logging.getLogger(module)


def shown(logger: logging.Logger, level: int) -> bool:
    """Whether a record of ``level`` on ``logger`` reaches a handler that is not a NullHandler."""
    if not logger.isEnabledFor(level):
        return False
    current: logging.Logger | None = logger
    while current is not None:
        for handler in current.handlers:
            if not isinstance(handler, logging.NullHandler) and level >= handler.level:
                return True
        current = current.parent if current.propagate else None
    return False


def announce(logger: logging.Logger, message: str, *args: object) -> None:
    """Log ``message % args`` at INFO; also on stderr if no handler would show it.

    For what the caller cannot go on without (the URL of a live view), never for progress.
    """
    logger.info(message, *args)
    if not shown(logger, logging.INFO):
        print(message % args if args else message, file=sys.stderr, flush=True)
