"""What the command line shows on stderr: the library's log records, one line each.

:func:`cli_logging` gives the ``afbdsc_nlink`` logger a handler that writes each record on
one line of stderr (the library's hints in command-line syntax, :func:`~.wording.cli_wording`)
and sets its level: INFO by default (progress and what was written), DEBUG with ``-v``,
WARNING with ``--quiet``. Both are given back as they were when the command ends.
"""

from __future__ import annotations

import contextlib
import logging
import sys
from collections.abc import Iterator

from .._log import LOGGER_NAME
from .wording import cli_wording

__all__ = ["CLI_LOGGER", "StderrHandler", "cli_logging", "level_of"]

#: The command line's own logger (its messages carry their ``afbdsc-nlink COMMAND:`` prefix).
CLI_LOGGER = f"{LOGGER_NAME}.cli"


def level_of(verbose: int, quiet: bool) -> int:
    """The logging level of ``-v`` (given ``verbose`` times) and ``--quiet``."""
    if quiet:
        return logging.WARNING
    return logging.DEBUG if verbose > 0 else logging.INFO


class StderrHandler(logging.Handler):
    """Each record on one line of the current ``sys.stderr``.

    The command line's records as they are; the library's INFO and DEBUG records as they
    are, its warnings and errors after ``afbdsc-nlink COMMAND: warning:`` (or ``error:``).
    """

    def __init__(self, command: str) -> None:
        super().__init__()
        self.command = command

    def emit(self, record: logging.LogRecord) -> None:
        """Write ``record`` (a stderr that is closed loses the line only)."""
        try:
            text = " ".join(record.getMessage().split())
        except (TypeError, ValueError):  # a record whose arguments do not fit its format
            self.handleError(record)
            return
        if record.levelno >= logging.WARNING and not record.name.startswith(CLI_LOGGER):
            kind = "error" if record.levelno >= logging.ERROR else "warning"
            text = f"afbdsc-nlink {self.command}: {kind}: {text}"
        with contextlib.suppress(OSError, ValueError):
            print(cli_wording(text), file=sys.stderr, flush=True)


@contextlib.contextmanager
def cli_logging(command: str, level: int) -> Iterator[None]:
    """Show the library's records at ``level`` and above on stderr for the block."""
    logger = logging.getLogger(LOGGER_NAME)
    handler = StderrHandler(command)
    previous = logger.level
    logger.addHandler(handler)
    logger.setLevel(level)
    try:
        yield
    finally:
        logger.removeHandler(handler)
        logger.setLevel(previous)
