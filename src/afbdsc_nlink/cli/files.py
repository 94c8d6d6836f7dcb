"""Single output files (``--html``, ``bench --out``): checked first, written whole.

A file is written to a temporary file in its folder and renamed into place
(:func:`~afbdsc_nlink._outputs.atomic_file`), so a reader never sees half of it and a failed
write leaves the previous file as it was.
"""

from __future__ import annotations

from pathlib import Path

from .._outputs import atomic_file, make_folder, why, write_text_atomic
from ..errors import InvalidInputError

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
