"""The gains file: a controller's tuned ``AfbdscGains`` and ``AfbdscSettings`` as JSON.

The format (what ``afbdsc-nlink tune`` writes and ``track``/``sweep --gains FILE`` read)::

    {"controller": "afbdsc",
     "gains": {"k1": 100.0, "k2": 25.0, ..., "sigma2": 2.0},
     "settings": {"structure": "auto", "universe": "paper", "robust": "sign", ...}}

Every field of ``gains`` is an :class:`~afbdsc_nlink.control.AfbdscGains` field (a number or
one per joint); every field of ``settings`` an :class:`~afbdsc_nlink.control.AfbdscSettings`
field (a universe given by name only). A field that is missing keeps its default; an unknown
one is refused. Plain Python and numpy only: reading a file needs no extra.
"""

from __future__ import annotations

import dataclasses
import json
import os
import secrets
from pathlib import Path
from typing import Any

from ..control import AfbdscGains, AfbdscSettings
from ..errors import InvalidInputError
from ..registry import controller_entry

__all__ = ["gains_document", "read_gains_file", "write_gains_file"]

_KEYS = ("controller", "gains", "settings")


def gains_document(
    gains: AfbdscGains, settings: AfbdscSettings, controller: str = "afbdsc"
) -> dict[str, Any]:
    """The JSON-able document of a controller's gains and settings (every field written)."""
    if not controller_entry(controller).takes_gains:
        raise InvalidInputError(
            f"controller {controller!r} takes no AfbdscGains; a gains file is for afbdsc or bafc"
        )
    values = {}
    for f in dataclasses.fields(settings):
        value = getattr(settings, f.name)
        if f.name == "universe" and not isinstance(value, str):
            raise InvalidInputError(
                "a gains file holds a universe by name ('paper' or 'limits'), got explicit "
                "Universe objects"
            )
        values[f.name] = value
    return {
        "controller": controller,
        "gains": {f.name: _plain(getattr(gains, f.name)) for f in dataclasses.fields(gains)},
        "settings": values,
    }


def _plain(value: Any) -> Any:
    return list(value) if isinstance(value, tuple) else value


def write_gains_file(
    path: str | os.PathLike[str],
    gains: AfbdscGains,
    settings: AfbdscSettings,
    controller: str = "afbdsc",
) -> Path:
    """Write the gains file atomically (a temporary file, then ``os.replace``)."""
    p = Path(path)
    write_text_atomic(p, json.dumps(gains_document(gains, settings, controller), indent=2) + "\n")
    return p


def write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` to a temporary file beside ``path``, then ``os.replace`` it into place."""
    tmp = path.with_name(f".{path.name}.{secrets.token_hex(4)}.tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def read_gains_file(path: str | os.PathLike[str]) -> tuple[str, AfbdscGains, AfbdscSettings]:
    """``(controller, gains, settings)`` of a gains file.

    Raises
    ------
    InvalidInputError
        If the file is missing, not JSON, has an unknown key or field, or a refused value.
    """
    p = Path(path)
    if not p.is_file():
        raise InvalidInputError(f"No gains file {p}")
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InvalidInputError(f"gains file {p} is not JSON: {exc}") from exc
    if not isinstance(doc, dict) or "controller" not in doc:
        raise InvalidInputError(
            f"gains file {p} must be an object with 'controller', 'gains' and 'settings'"
        )
    unknown = sorted(set(doc) - set(_KEYS))
    if unknown:
        raise InvalidInputError(f"gains file {p} has unknown key(s) {unknown}; expected {_KEYS}")
    controller = doc["controller"]
    if not isinstance(controller, str) or not controller_entry(controller).takes_gains:
        raise InvalidInputError(
            f"gains file {p} is for controller {controller!r}, which takes no AfbdscGains"
        )
    parts: list[AfbdscGains | AfbdscSettings] = []
    for key, cls in (("gains", AfbdscGains), ("settings", AfbdscSettings)):
        values = doc.get(key, {})
        if not isinstance(values, dict):
            raise InvalidInputError(f"gains file {p}: {key!r} must be an object, got {values!r}")
        names = {f.name for f in dataclasses.fields(cls)}
        bad = sorted(set(values) - names)
        if bad:
            raise InvalidInputError(
                f"gains file {p}: unknown {key} field(s) {bad}; the fields of {cls.__name__} "
                f"are {sorted(names)}"
            )
        if key == "gains":
            values = {k: tuple(v) if isinstance(v, list) else v for k, v in values.items()}
        try:
            parts.append(cls(**values))
        except InvalidInputError as exc:
            raise InvalidInputError(f"gains file {p}: {exc}") from exc
    gains, settings = parts
    assert isinstance(gains, AfbdscGains) and isinstance(settings, AfbdscSettings)
    return controller, gains, settings
