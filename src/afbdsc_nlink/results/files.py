"""A result file's pieces: the checks of an ``.npz`` when read, an atomic write's temporary file.

:meth:`TrackingResult.save <afbdsc_nlink.results.TrackingResult.save>` and ``load`` call these;
every message names the file and what is wrong with it.
"""

from __future__ import annotations

import json
import os
import secrets
import zipfile
import zlib
from pathlib import Path
from typing import IO, Any

import numpy as np

from .._describe import describe
from ..errors import InvalidInputError
from .metrics import upgrade_keys

__all__ = [
    "NPY_MAGIC", "READ_ERRORS", "ZIP_MAGIC", "check_arrays", "check_parameters",
    "json_default", "json_object",
    "member", "not_npz", "save_error", "temp_file", "unreadable", "upgraded",
]  # fmt: skip

#: How a ``.npz`` (a zip archive) and a single ``.npy`` array start.
ZIP_MAGIC = b"PK"
NPY_MAGIC = b"\x93NUMPY"

#: What numpy, zipfile and zlib raise on a truncated or corrupt archive (an encrypted
#: member is a RuntimeError, an unknown compression a NotImplementedError).
READ_ERRORS = (
    OSError, EOFError, ValueError, KeyError, zipfile.BadZipFile, zlib.error, RuntimeError,
    NotImplementedError,
)  # fmt: skip


def upgraded(p: Path, values: dict[str, Any]) -> tuple[dict[str, Any], float | None]:
    """The stored metrics under today's keys, and the window their old keys named (or None)."""
    try:
        return upgrade_keys(values)
    except InvalidInputError as exc:
        raise InvalidInputError(f"{p}: its metrics are inconsistent: {exc}") from exc


def check_metrics(p: Path, values: dict[str, Any], n: int) -> None:
    """Refuse stored metrics whose value is not a number or a list of ``n`` numbers.

    Raises
    ------
    InvalidInputError
        Naming the file, the key and what it holds.
    """

    def plain(v: Any) -> bool:
        return v is None or (isinstance(v, int | float) and not isinstance(v, bool))

    for key, value in values.items():
        if plain(value):
            continue
        if isinstance(value, list) and len(value) == n and all(plain(v) for v in value):
            continue
        held = f"{len(value)} values" if isinstance(value, list) else type(value).__name__
        raise InvalidInputError(
            f"{p}: its metrics are inconsistent: {key!r} must be a number or {n} numbers (one "
            f"per joint), got {held}: {str(value)[:60]}"
        )


def json_default(obj: object) -> object:
    """What ``json.dumps`` cannot write itself: arrays, numpy scalars, paths, objects.

    An object as :func:`~afbdsc_nlink._describe.describe` says it (never its address).
    """
    return describe(obj)


def save_error(exc: OSError, p: Path) -> OSError:
    """``exc`` of the same class and errno, naming ``p`` and saying nothing was replaced."""
    message = (
        f"could not save the result ({exc.strerror or exc}); "
        "a previous file of that name is left unchanged"
    )
    try:
        return type(exc)(exc.errno, message, str(p))
    except TypeError:  # an OSError subclass with a constructor of its own
        return OSError(exc.errno, message, str(p))


def temp_file(target: Path) -> tuple[Path, IO[bytes]]:
    """A new file ``.<name>.<random>.tmp`` next to ``target``, opened for writing.

    Created with the permissions a plain ``open`` would give (mode 0o666 less the umask).
    """
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    while True:
        tmp = target.with_name(f".{target.name}.{secrets.token_hex(4)}.tmp")
        try:
            fd = os.open(tmp, flags, 0o666)
        except FileExistsError:
            continue
        return tmp, os.fdopen(fd, "wb")


def unreadable(p: Path, what: str, exc: BaseException) -> str:
    """Why ``what`` of the file ``p`` cannot be read, from the error numpy or zipfile gave."""
    text = str(exc).strip() or type(exc).__name__
    if "pickle" in text.lower():  # numpy's message advises allow_pickle=True: never do that
        return (
            f"{p}: {what} holds Python objects (pickled data), which are never loaded; "
            "a result file holds only numbers and JSON text"
        )
    return f"{p}: {what} cannot be read (a truncated or corrupt .npz archive?): {text}"


def not_npz(p: Path, head: bytes) -> str:
    """Why a file that does not start like a zip archive is not a result file."""
    if not head:
        return f"{p} is empty (0 bytes), not a result file (.npz)"
    if head.startswith(NPY_MAGIC):
        return f"{p} is a single numpy array (.npy), not a result file (.npz archive)"
    try:
        head.decode("utf-8")
    except UnicodeDecodeError:
        kind = "does not start like a zip archive"
    else:
        kind = "looks like a text file" if head.isascii() and head.strip() else "is not a zip"
    return f"{p} is not a result file (.npz archive written by TrackingResult.save): it {kind}"


def member(p: Path, data: Any, key: str) -> np.ndarray:
    """The array ``key`` of the archive; a member that fails to read names itself."""
    try:
        return np.asarray(data[key])
    except READ_ERRORS as exc:
        raise InvalidInputError(unreadable(p, f"the array {key!r}", exc)) from exc


def check_arrays(p: Path, arrays: dict[str, np.ndarray], saturated: np.ndarray | None) -> None:
    """Every array has the shape ``(K,)`` or ``(K, n)`` of the others, and holds numbers."""
    t = arrays["t"]
    if t.ndim != 1:
        raise InvalidInputError(f"{p} is inconsistent: t must be 1-D (K,), got shape {t.shape}")
    k = t.shape[0]
    q = arrays["q"]
    if q.ndim != 2 or q.shape[0] != k or q.shape[1] < 1:
        raise InvalidInputError(
            f"{p} is inconsistent: q must have shape (K, n) with K = {k} rows like t, "
            f"got shape {q.shape}"
        )
    n = q.shape[1]
    for name, arr in (*arrays.items(), ("saturated", saturated)):
        if arr is None:
            continue
        want = (k,) if name in ("t", "theta_norm") else (k, n)
        if arr.shape != want:
            raise InvalidInputError(
                f"{p} is inconsistent: {name} must have shape {want} (K = {k} samples of t, "
                f"n = {n} joints of q), got {arr.shape}"
            )
        kinds = "b" if name == "saturated" else "fiu"
        if arr.dtype.kind not in kinds:
            what = "booleans" if name == "saturated" else "real numbers"
            raise InvalidInputError(
                f"{p} is inconsistent: {name} must hold {what}, got dtype {arr.dtype}"
            )


def check_parameters(p: Path, theta_hat: np.ndarray, samples: int, names: Any) -> None:
    """``theta_hat`` is real numbers ``(K, p)``, ``p`` the count of ``names`` when given."""
    width = len(names) if isinstance(names, list) else None
    if (
        theta_hat.ndim != 2
        or theta_hat.shape[0] != samples
        or theta_hat.dtype.kind not in "fiu"
        or (width is not None and theta_hat.shape[1] != width)
    ):
        want = f"({samples}, {'p' if width is None else width})"
        raise InvalidInputError(
            f"{p} is inconsistent: theta_hat must be real numbers of shape {want} (K = "
            f"{samples} samples of t, p parameters of info['parameter_names']), got "
            f"{theta_hat.dtype} of shape {theta_hat.shape}"
        )


def json_object(p: Path, name: str, arr: np.ndarray) -> dict[str, Any]:
    """The JSON object stored as the 0-d text array ``name``."""
    if arr.shape != () or arr.dtype.kind != "U":
        raise InvalidInputError(
            f"{p}: {name} must be one JSON text, got an array of shape {arr.shape} "
            f"and dtype {arr.dtype}"
        )
    try:
        value = json.loads(str(arr))
    except ValueError as exc:
        raise InvalidInputError(f"{p}: {name} is not valid JSON ({exc})") from exc
    if not isinstance(value, dict):
        raise InvalidInputError(f"{p}: {name} must be a JSON object, got {type(value).__name__}")
    return value
