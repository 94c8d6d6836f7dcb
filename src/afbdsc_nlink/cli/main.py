"""The ``afbdsc-nlink`` command line: one sub-command per module of this package.

The parsers are built without importing the library (``--version`` and ``--help`` are
instant); each sub-command imports what it needs when it runs. ``-v``/``--verbose`` and
``-q``/``--quiet`` are taken before or after the sub-command.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import logging
import re
import signal
import sys
from collections.abc import Sequence

from .._version import __version__
from ..errors import AfbdscError, InvalidInputError
from .json_output import conditions_of, json_stdout
from .logs import CLI_LOGGER, cli_logging, level_of, one_line_warnings, os_error_message
from .parser import Parser, UsageError, unknown_options_error
from .run_folder import Terminated
from .wording import cli_wording

__all__ = ["build_parser", "flag_of", "main", "one_line_warnings", "os_error_message"]

#: Sub-command modules; each has ``add_parser(subparsers)`` and ``run(args) -> int``.
COMMANDS = ("track", "reproduce", "sweep", "tune", "bench", "robots")


def _add_global_options(parser: argparse.ArgumentParser, *, on_sub_command: bool) -> None:
    """``-v``/``--verbose`` and ``-q``/``--quiet``.

    On a sub-command their defaults are suppressed: a flag given before it is not reset by it.
    """
    group = parser.add_argument_group("output")
    unset = on_sub_command
    group.add_argument("-v", "--verbose", action="count",
                       default=argparse.SUPPRESS if unset else 0,
                       help="show the library's details (DEBUG) besides its progress (default: "
                       "progress and what was written, INFO)")  # fmt: skip
    group.add_argument("-q", "--quiet", action="store_true",
                       default=argparse.SUPPRESS if unset else False,
                       help="no progress bars and no progress lines, only warnings and errors "
                       "(default: progress shown)")  # fmt: skip


def build_parser() -> Parser:
    """The argument parser with every sub-command registered."""
    parser = Parser(
        prog="afbdsc-nlink",
        description="Adaptive fuzzy backstepping dynamic-surface control for any robot arm.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    _add_global_options(parser, on_sub_command=False)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        module = importlib.import_module(f".{name}", __package__)
        module.add_parser(sub)
        _add_global_options(sub.choices[name], on_sub_command=True)
    return parser


def sub_parser(parser: argparse.ArgumentParser, command: str) -> Parser:
    """The parser of sub-command ``command``."""
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    found: Parser = action.choices[command]
    return found


def flag_of(parser: argparse.ArgumentParser, exc: BaseException) -> str | None:
    """The option of ``parser`` that the refused field of ``exc`` (its ``.field``) came from.

    The whole field spelled as a flag (``slotine_li.lam``: ``--slotine-li-lam``), else its last
    part (``timing.plant_dt``: ``--plant-dt``, ``gains.sigma1``: ``--sigma``, the flag that
    sets both; ``controller``: ``--controllers``); None if the command has none.
    """
    field = exc.field if isinstance(exc, InvalidInputError) else None
    if not field:
        return None
    name = "--" + field.rsplit(".", 1)[-1].replace("_", "-")
    whole = "--" + field.replace(".", "-").replace("_", "-")  # slotine_li.lam: --slotine-li-lam
    flags = parser._option_string_actions
    for candidate in (whole, name, name.rstrip("0123456789"), f"{name}s"):  # controller(s)
        if candidate in flags and flags[candidate].help != argparse.SUPPRESS:
            return candidate
    return None


def _names_flag(text: str, flag: str) -> bool:
    """Whether the subject of ``text`` names ``flag`` (``--model-error``, not ``--model-errors``).

    The subject is the text before its first ``: `` or ``; `` (what follows is a hint, which
    may name the flag as the fix: ``...; give --torque-limit urdf``). Such a message needs no
    ``FLAG:`` before it: it says which option it is about.
    """
    subject = re.split(r"[:;] ", text, maxsplit=1)[0]
    return re.search(rf"(?<![\w-]){re.escape(flag)}(?![\w-])", subject) is not None


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script; returns the exit status."""
    parser = build_parser()
    try:
        args, extras = parser.parse_known_args(argv)
        if extras:
            raise unknown_options_error(sub_parser(parser, args.command), extras)
    except UsageError as exc:
        print(f"{exc.prog}: error: {exc}", file=sys.stderr)
        return 2
    command = args.command
    try:
        with (
            cli_logging(command, level_of(args.verbose, args.quiet)),
            one_line_warnings(command),
            json_stdout() if getattr(args, "json", False) else contextlib.nullcontext(),
        ):
            logging.getLogger(CLI_LOGGER).debug(
                "afbdsc-nlink %s: options %s", command, conditions_of(args)
            )
            return int(args.func(args))
    except AfbdscError as exc:
        flag = flag_of(sub_parser(parser, command), exc)
        text = cli_wording(str(exc))
        said = f"{flag}: {text}" if flag and not _names_flag(text, flag) else text
        print(f"afbdsc-nlink {command}: error: {said}", file=sys.stderr)
        return 2
    except OSError as exc:  # a path or a resource of the machine, never a bug of ours
        print(f"afbdsc-nlink {command}: error: {os_error_message(exc)}", file=sys.stderr)
        return 2
    except MemoryError:
        print(
            f"afbdsc-nlink {command}: error: out of memory; a shorter run (or, for "
            "track, a larger --log-every) needs less",
            file=sys.stderr,
        )
        return 2
    except KeyboardInterrupt:
        print(f"afbdsc-nlink {command}: interrupted", file=sys.stderr)
        return 130
    except Terminated:
        print(f"afbdsc-nlink {command}: terminated", file=sys.stderr)
        return 128 + signal.SIGTERM


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
