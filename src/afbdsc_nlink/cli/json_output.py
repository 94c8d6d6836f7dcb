"""``--json``: the one JSON document a command prints on stdout, everything else on stderr.

While a command runs with ``--json``, :func:`json_stdout` sends whatever would go to stdout
(the human tables, a library's stray print) to stderr and keeps the real stdout for the one
document :func:`emit_json` writes. :func:`jsonable` turns a command's values into JSON's:
numpy scalars and arrays into numbers and lists, paths into text, and the non-finite numbers
(a diverged run's infinite error) into ``null``, so the output is strict JSON.
"""

from __future__ import annotations

import argparse
import contextlib
import contextvars
import json
import math
import sys
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any, TextIO

__all__ = ["conditions_of", "emit_json", "json_stdout", "jsonable"]

_STDOUT: contextvars.ContextVar[TextIO | None] = contextvars.ContextVar("json_stdout", default=None)


@contextlib.contextmanager
def json_stdout() -> Iterator[None]:
    """Keep the real stdout for :func:`emit_json`; send every other print to stderr."""
    token = _STDOUT.set(sys.stdout)
    try:
        with contextlib.redirect_stdout(sys.stderr):
            yield
    finally:
        _STDOUT.reset(token)


def emit_json(document: Mapping[str, Any]) -> None:
    """Print ``document`` as JSON on the stdout :func:`json_stdout` kept (else stdout)."""
    stream = _STDOUT.get() or sys.stdout
    print(json.dumps(jsonable(document), indent=2, allow_nan=False), file=stream, flush=True)


def jsonable(value: Any) -> Any:
    """``value`` in JSON's types (non-finite numbers as None, unknown objects as text)."""
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, str | bool) or value is None:
        return value
    if isinstance(value, int):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, list | tuple | set | frozenset):
        return [jsonable(v) for v in value]
    tolist = getattr(value, "tolist", None)  # numpy arrays and scalars
    if callable(tolist):
        return jsonable(tolist())
    return str(value)


def conditions_of(args: argparse.Namespace) -> dict[str, Any]:
    """The options a command ran with, by destination (``--t-settle`` as ``t_settle``)."""
    return {k: v for k, v in vars(args).items() if k not in ("func", "command")}
