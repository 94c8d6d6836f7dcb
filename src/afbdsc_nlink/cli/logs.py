"""What the command line shows on stderr: log records, warnings and system errors, one line each.

:func:`cli_logging` gives the ``afbdsc_nlink`` logger a handler that writes each record on
one line of stderr (the library's hints in command-line syntax, :func:`~.wording.cli_wording`)
and sets its level: INFO by default (progress and what was written), DEBUG with ``-v``,
WARNING with ``--quiet``. Both are given back as they were when the command ends.

:class:`OneLineWarnings` shows a warning as ``afbdsc-nlink COMMAND: warning: MESSAGE
(Category)``, the library's hints in command-line syntax; :func:`one_line_warnings` puts it in
place for a command. It pickles, so a worker process the library starts shows its warnings
the same way. :func:`os_error_message` words an ``OSError`` on one line.
"""

from __future__ import annotations

import contextlib
import logging
import sys
import warnings
from collections.abc import Iterator
from typing import Any, TextIO

from .._log import LOGGER_NAME
from .wording import cli_wording

__all__ = [
    "CLI_LOGGER",
    "OneLineWarnings",
    "StderrHandler",
    "cli_logging",
    "level_of",
    "one_line_warnings",
    "os_error_message",
]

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


class OneLineWarnings:
    """A ``warnings.showwarning`` that writes ``afbdsc-nlink COMMAND: warning: ...`` lines.

    Python's own format gives the file, the line number and the source line of the call,
    which mean nothing to a user of the command line.
    """

    def __init__(self, command: str) -> None:
        self.command = command

    def __call__(
        self,
        message: Warning | str,
        category: type[Warning],
        filename: str,
        lineno: int,
        file: TextIO | None = None,
        line: str | None = None,
    ) -> None:
        """Write the warning on one line of ``file`` (default stderr)."""
        text = cli_wording(" ".join(str(message).split()))
        stream: Any = sys.stderr if file is None else file
        with contextlib.suppress(OSError, ValueError):  # a closed stderr loses the warning only
            print(
                f"afbdsc-nlink {self.command}: warning: {text} ({category.__name__})",
                file=stream,
                flush=True,
            )


@contextlib.contextmanager
def one_line_warnings(command: str) -> Iterator[None]:
    """Warnings shown by :class:`OneLineWarnings` for the block.

    Only the display changes: the filters (which warnings are shown, ignored or raised) are
    left as they are.
    """
    previous = warnings.showwarning
    warnings.showwarning = OneLineWarnings(command)
    try:
        yield
    finally:
        warnings.showwarning = previous


def os_error_message(exc: OSError) -> str:
    """``exc`` on one line: the path(s) it concerns, then the system's reason."""
    reason = exc.strerror or str(exc) or type(exc).__name__
    if exc.filename is None:
        text = reason
    elif exc.filename2 is None:
        text = f"{exc.filename}: {reason}"
    else:
        text = f"{exc.filename} -> {exc.filename2}: {reason}"
    return " ".join(text.split())
