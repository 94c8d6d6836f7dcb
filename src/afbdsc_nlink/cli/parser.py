"""The command line's argument parser: one-line, typed errors that suggest the closest name.

:class:`Parser` is an :class:`argparse.ArgumentParser` whose errors are raised as
:class:`UsageError` (an :class:`~afbdsc_nlink.errors.InvalidInputError`: the command line
prints it on one line, without the usage block, and exits with status 2) and whose refused
choices name the closest one (``--anti-windup bypas``: did you mean 'bypass'?).
:func:`unknown_options_error` does the same for options no sub-command knows
(``--torq-limit``: did you mean --torque-limit?).

Only the standard library is imported here: building the parser stays instant.
"""

from __future__ import annotations

import argparse
import difflib
from collections.abc import Iterable, Sequence
from typing import Any, NoReturn

from ..errors import InvalidInputError

__all__ = ["Parser", "UsageError", "closest", "unknown_options_error"]


class UsageError(InvalidInputError):
    """A command line that does not parse; ``prog`` is the (sub-)command it is for."""

    def __init__(self, message: str, prog: str) -> None:
        super().__init__(message)
        self.prog = prog


def closest(word: str, candidates: Iterable[str]) -> str | None:
    """The candidate closest to ``word`` (difflib's ratio >= 0.6), or None."""
    found = difflib.get_close_matches(word, list(candidates), n=1, cutoff=0.6)
    return found[0] if found else None


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are :class:`UsageError` with a suggestion."""

    def error(self, message: str) -> NoReturn:
        """Raise :class:`UsageError` (argparse would print the usage and exit)."""
        raise UsageError(" ".join(message.split()), self.prog)

    def _check_value(self, action: argparse.Action, value: Any) -> None:
        # argparse's own check, with the closest choice named.
        choices = action.choices
        if choices is not None and value not in choices:
            names = [str(c) for c in choices]
            near = closest(str(value), names)
            hint = f"; did you mean {near!r}?" if near is not None else ""
            raise argparse.ArgumentError(
                action,
                f"invalid choice: {value!r} (choose from {', '.join(map(repr, names))}){hint}",
            )

    def option_strings(self) -> list[str]:
        """Every option this parser takes (the hidden ones too)."""
        return [flag for action in self._actions for flag in action.option_strings]


def unknown_options_error(parser: Parser, extras: Sequence[str]) -> UsageError:
    """The error for ``extras``, what ``parser`` did not recognise, each with its closest option.

    ``--name=value`` is looked up by its ``--name``.
    """
    known = parser.option_strings()
    parts: list[str] = []
    after_option = False
    for token in extras:
        if token.startswith("-") and len(token) > 1 and not _is_number(token):
            flag = token.split("=", 1)[0]
            near = closest(flag, known)
            hint = f": did you mean {near}?" if near else " (no option is close)"
            parts.append(f"unknown option {flag}{hint}")
            after_option = "=" not in token
        elif not after_option:  # the value of an unknown option is not reported on its own
            parts.append(f"unexpected argument {token!r} (no option takes it)")
    more = f" ({parser.prog} --help lists the options)"
    return UsageError(f"{'; '.join(parts)}{more}", parser.prog)


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True
