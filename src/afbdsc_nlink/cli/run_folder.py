"""A command's ``--out`` folder: the options, and the folder they open, checked before the work.

The folder is the library's :class:`~afbdsc_nlink._outputs.RunFolder` (written aside, swapped
in as a whole, with a manifest; Ctrl-C and SIGTERM leave the previous outputs as they were),
its messages naming ``--out`` and ``--overwrite``. A single output file (``--html``,
``bench --out``) is checked first (:func:`check_file_target`) and written whole: to a
temporary file in its folder, renamed into place (:func:`~afbdsc_nlink._outputs.atomic_file`),
so a reader never sees half of it and a failed write leaves the previous file as it was.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from .. import _outputs
from .._outputs import MANIFEST, Terminated, atomic_file, make_folder, why, write_text_atomic
from ..errors import InvalidInputError
from .json_output import conditions_of

__all__ = [
    "MANIFEST",
    "RunFolder",
    "Terminated",
    "add_out_options",
    "atomic_file",
    "check_file_target",
    "open_run_folder",
    "outputs_of",
    "write_text_atomic",
]


class RunFolder(_outputs.RunFolder):
    """The library's run folder, its messages in the command line's words (``--out``)."""

    FLAG, OVERWRITE_FLAG = "--out", "--overwrite"


def add_out_options(parser: argparse.ArgumentParser, command: str) -> None:
    """``--out`` (default ``afbdsc-out/COMMAND``) and ``--overwrite``."""
    parser.add_argument(
        "--out",
        type=Path,
        default=Path(f"afbdsc-out/{command}"),
        help=(
            f"output folder (default afbdsc-out/{command}); a run replaces it as a whole and "
            f"lists what it wrote in {MANIFEST}; a non-empty folder with other files is refused "
            "unless --overwrite"
        ),
    )
    parser.add_argument(
        "--overwrite",
        action="store_true",
        help="replace --out even if it holds files this tool did not write (they are deleted)",
    )


def open_run_folder(args: argparse.Namespace) -> RunFolder:
    """The folder of ``--out``, checked now (before any work): ``with folder as stage:``.

    Its manifest records the command and its options (:func:`~.json_output.conditions_of`).

    Raises
    ------
    InvalidInputError
        ``--out`` is a file, the root, the home or current folder, or holds files this tool
        did not write (without ``--overwrite``).
    """
    return RunFolder(args.out, args.command, conditions_of(args), overwrite=args.overwrite)


def outputs_of(folder: RunFolder) -> dict[str, Any]:
    """What ``--json`` says a run wrote: its folder and each file's path (once in place)."""
    return {"folder": str(folder.out), "files": [str(folder.out / f) for f in folder.files]}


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
