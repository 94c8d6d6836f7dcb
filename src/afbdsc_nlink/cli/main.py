"""The ``afbdsc-nlink`` command line: one sub-command per module of this package.

The parsers are built without importing the library (``--version`` and ``--help`` are
instant); each sub-command imports what it needs when it runs.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import sys
import warnings
from collections.abc import Iterator, Sequence
from typing import Any, TextIO

from .._version import __version__
from ..errors import AfbdscError

__all__ = ["main", "one_line_warnings", "os_error_message"]

#: Sub-command modules; each has ``add_parser(subparsers)`` and ``run(args) -> int``.
COMMANDS = ("track", "reproduce", "sweep", "tune", "bench", "robots")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every sub-command registered."""
    parser = argparse.ArgumentParser(
        prog="afbdsc-nlink",
        description="Adaptive fuzzy backstepping dynamic-surface control for any robot arm.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        module = importlib.import_module(f".{name}", __package__)
        module.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with one_line_warnings(args.command):
            return int(args.func(args))
    except AfbdscError as exc:
        print(f"afbdsc-nlink {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a path or a resource of the machine, never a bug of ours
        print(f"afbdsc-nlink {args.command}: error: {os_error_message(exc)}", file=sys.stderr)
        return 2
    except MemoryError:
        print(
            f"afbdsc-nlink {args.command}: error: out of memory; a shorter run (or, for "
            "track, a larger --log-every) needs less",
            file=sys.stderr,
        )
        return 2
    except KeyboardInterrupt:
        print(f"afbdsc-nlink {args.command}: interrupted", file=sys.stderr)
        return 130


@contextlib.contextmanager
def one_line_warnings(command: str) -> Iterator[None]:
    """Warnings shown as ``afbdsc-nlink COMMAND: warning: MESSAGE (Category)``, one line each.

    Python's own format gives the file, the line number and the source line of the call, which
    mean nothing to a user of the command line. Only the display changes: the filters (which
    warnings are shown, ignored or raised) are left as they are.
    """

    def show(
        message: Warning | str,
        category: type[Warning],
        filename: str,
        lineno: int,
        file: TextIO | None = None,
        line: str | None = None,
    ) -> None:
        text = " ".join(str(message).split())
        stream: Any = sys.stderr if file is None else file
        with contextlib.suppress(OSError, ValueError):  # a closed stderr loses the warning only
            print(f"afbdsc-nlink {command}: warning: {text} ({category.__name__})", file=stream)

    previous = warnings.showwarning
    warnings.showwarning = show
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


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
