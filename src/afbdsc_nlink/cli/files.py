"""Single output files (``--html``, ``bench --out``): checked first, written whole.

A file is written to a temporary file in its folder and renamed into place, so a reader
never sees half of it and a failed write leaves the previous file as it was.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator
from pathlib import Path

from ..errors import InvalidInputError
from .run_folder import make_folder, why

__all__ = ["atomic_file", "check_file_target", "write_text_atomic"]


def check_file_target(path: Path, flag: str) -> Path:
    """Check that the file ``path`` can be written (its folder is created); return it.

    Raises
    ------
    InvalidInputError
        ``path`` is a folder, its folder cannot be created or written in.
    """
    path = Path(path)
    if path.is_dir():
        raise InvalidInputError(f"{flag} {path} is a folder, expected a file name")
    parent = path.parent
    make_folder(parent, flag, path)
    try:
        with atomic_file(path, keep=False) as probe:
            probe.write_bytes(b"")
    except OSError as exc:
        raise InvalidInputError(
            f"{flag} {path}: cannot write in {parent}: {why(parent, exc, detail=False)}"
        ) from exc
    return path


@contextlib.contextmanager
def atomic_file(path: Path, *, keep: bool = True) -> Iterator[Path]:
    """A temporary path next to ``path``; renamed to ``path`` when the block succeeds.

    The temporary file is removed when the block raises (or when ``keep`` is False).
    """
    path = Path(path)
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL
    while True:
        tmp = path.with_name(f".{path.name}.{secrets.token_hex(4)}.tmp{path.suffix}")
        try:
            os.close(os.open(tmp, flags, 0o666))
        except FileExistsError:
            continue
        break
    try:
        yield tmp
        if keep:
            os.replace(tmp, path)
    finally:
        with contextlib.suppress(OSError):
            tmp.unlink()


def write_text_atomic(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file renamed into place."""
    with atomic_file(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return path
