"""How the command line words what goes wrong: warnings and system errors on one line.

:class:`OneLineWarnings` shows a warning as ``afbdsc-nlink COMMAND: warning: MESSAGE
(Category)``, the library's hints in command-line syntax; :func:`one_line_warnings` puts it in
place for a command. It pickles, so a worker process the library starts shows its warnings
the same way. :func:`os_error_message` words an ``OSError`` on one line.
"""

from __future__ import annotations

import contextlib
import sys
import warnings
from collections.abc import Iterator
from typing import Any, TextIO

from .wording import cli_wording

__all__ = ["OneLineWarnings", "one_line_warnings", "os_error_message"]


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
