"""Outputs written whole: a file renamed into place, a run's folder swapped in as a whole.

:func:`atomic_file` writes a file through a temporary file beside it, renamed into place: a
reader never sees half of it and a failed write leaves the previous file as it was.

A :class:`RunFolder` (``Tuning.save``, the command line's ``--out``) is written into a fresh
hidden folder next to its target, which then takes its place (the old folder is renamed
aside, the new one renamed in, the old one deleted): a rerun replaces the previous run's
outputs as a whole, never mixing files of two runs, and a run that fails, is interrupted
(Ctrl-C) or terminated (SIGTERM) leaves the previous outputs as they were and no hidden
folder behind. The folder gets a manifest, :data:`MANIFEST`, listing what the run wrote; a
non-empty folder holding anything else is refused unless ``overwrite`` is given, so nothing
a user put there is deleted unasked (a caller names the files an earlier version of it wrote
without a manifest: a folder of exactly these is a previous run's). The manifest never lists
itself; a refused folder is an :class:`~afbdsc_nlink.errors.InvalidInputError` with
``field="folder"``. Ctrl-C and SIGTERM during the swap: :mod:`._signals`.

Only the standard library is imported here: building the command line's parser stays
instant.
"""

from __future__ import annotations

import contextlib
import datetime
import json
import math
import os
import secrets
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from ._signals import (
    Terminated,
    _raise_on_sigterm,
    _restore_sigterm,
    _sigint_deferred,
)
from ._version import __version__
from .errors import InvalidInputError

__all__ = [
    "MANIFEST", "RunFolder", "Terminated", "atomic_file", "check_run_folder", "make_folder",
    "why", "write_text_atomic",
]  # fmt: skip

#: The manifest a run writes into its folder: the command, its arguments and the files.
MANIFEST = ".afbdsc-nlink-run.json"

#: Names of the hidden folders next to ``--out`` while a run writes and swaps.
_NEW, _OLD = "afbdsc-new", "afbdsc-old"


def why(path: Path, exc: OSError, detail: bool = True) -> str:
    """What is wrong with ``path``: a file where a folder is needed, or the system's reason.

    With ``detail``, the file the system names is added when it is not ``path``.
    """
    for part in (path, *path.parents):
        if part.exists():
            if not part.is_dir():
                return f"{part} is a file, not a folder"
            break
    where = ""
    if detail and exc.filename and str(exc.filename) != str(path):
        where = f" ({exc.filename})"
    return f"{exc.strerror or exc}{where}"


def make_folder(path: Path, flag: str, shown: Path, field: str | None = None) -> None:
    """Create the folder ``path`` (and its parents), refused naming ``flag`` and ``shown``.

    ``field`` is the error's ``.field`` (its value ``shown``).
    """
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidInputError(
            f"{flag} {shown}: cannot create the folder {path}: {why(path, exc)}",
            field=field, value=None if field is None else shown,
        ) from exc  # fmt: skip


def _real(path: Path) -> Path:
    """``path`` absolute with symbolic links resolved (a link to a folder: its target)."""
    return Path(os.path.realpath(path))


def check_run_folder(
    out: Path,
    flag: str = "folder",
    overwrite: bool = False,
    overwrite_flag: str = "overwrite=True",
    *,
    earlier: frozenset[str] = frozenset(),
) -> Path:
    """Check that a run may replace the folder ``out``; return its real path.

    ``flag`` begins the messages, naming the folder (``"--out"`` on the command line,
    ``"Tuning.save: folder"``), and ``overwrite_flag`` is the way to pass ``overwrite``.
    ``earlier``: the files an earlier version of the caller wrote without a manifest; a
    folder holding exactly these (and nothing else) is a previous run's, replaced.

    Raises
    ------
    InvalidInputError
        With ``field="folder"``: ``out`` is a file, the root, the current folder (or holds
        it), the home folder, an unreadable folder, or a non-empty folder with files this
        tool did not write (without ``overwrite``).
    """
    real = _real(out)
    if real.exists() and not real.is_dir():
        raise _refused(f"{flag} {out} is a file, expected a folder for the run's outputs", out)
    if real.parent == real:
        raise _refused(f"{flag} {out} is the root folder, expected a folder of its own", out)
    cwd = _real(Path.cwd())
    whole = "a run replaces its output folder as a whole, deleting what else is in it"
    if real == cwd or real in cwd.parents:
        raise _refused(
            f"{flag} {out} is the current folder or holds it; {whole}: choose a folder of its own",
            out,
        )
    if real == _real(Path.home()):
        raise _refused(f"{flag} {out} is the home folder; {whole}: choose a folder of its own", out)
    if real.is_dir() and not overwrite:
        foreign = _foreign(real, flag, out, earlier)
        if foreign:
            more = f" and {len(foreign) - 3} more" if len(foreign) > 3 else ""
            raise _refused(
                f"{flag} {out} holds files this tool did not write ({', '.join(foreign[:3])}"
                f"{more}; no {MANIFEST} lists them); a run replaces the folder as a whole: "
                f"choose another folder, or pass {overwrite_flag} to replace it",
                out,
            )
    return real


def _refused(message: str, out: Path) -> InvalidInputError:
    """The error refusing the output folder ``out``: its field is ``"folder"``."""
    return InvalidInputError(message, field="folder", value=out)


def _entries(folder: Path, within: set[str] | None = None) -> list[str]:
    """Files and folders under ``folder``, relative with ``/`` (links not followed).

    With ``within``, folders not in it are listed but not entered (their content does not
    matter: they are foreign as a whole); without it, everything is listed.
    """
    found: list[str] = []

    def fail(exc: OSError) -> None:
        raise exc

    for root, dirs, files in os.walk(folder, onerror=fail):
        rel = Path(root).relative_to(folder)
        for name in (*dirs, *files):
            found.append((rel / name).as_posix())
        if within is not None:
            dirs[:] = [d for d in dirs if (rel / d).as_posix() in within]
    return sorted(found)


def _listed(real: Path) -> set[str] | None:
    """The files (and their folders) the manifest in ``real`` lists; None without one."""
    try:
        manifest = json.loads((real / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    files = manifest.get("files") if isinstance(manifest, dict) else None
    if not isinstance(files, list):
        return None
    listed: set[str] = {MANIFEST}
    for name in files:
        if isinstance(name, str):
            listed.add(name)
            listed.update(p.as_posix() for p in Path(name).parents if p != Path("."))
    return listed


def _foreign(real: Path, flag: str, shown: Path, earlier: frozenset[str]) -> list[str]:
    """What in the folder ``real`` a previous run did not write (per its manifest).

    Without a manifest, everything is foreign (the top level is listed), unless the folder
    holds exactly the files ``earlier`` (an earlier version's output, which wrote none).
    """
    try:
        listed = _listed(real)
        if listed is None:
            top = sorted(os.listdir(real))
            if earlier and set(top) == earlier and all((real / n).is_file() for n in top):
                return []
            return top
        entries = _entries(real, within=listed)
    except OSError as exc:
        raise _refused(f"{flag} {shown}: cannot read the folder: {why(real, exc)}", shown) from exc
    return [e for e in entries if e not in listed]


def _new_folder(parent: Path, stem: str) -> Path:
    """A new, empty folder ``.<stem>.<random>`` in ``parent`` (permissions as ``mkdir``)."""
    while True:
        path = parent / f".{stem}.{secrets.token_hex(4)}"
        try:
            path.mkdir()
        except FileExistsError:
            continue
        return path


class RunFolder:
    """A run's output folder, written aside and swapped into place as a whole.

    Use as a context manager: ``with RunFolder(out, "Tuning.save") as stage:`` write into
    ``stage``; when the block ends normally a manifest is written and ``stage`` replaces
    ``out``. When it raises (an error, Ctrl-C, or SIGTERM: in the main thread, under the
    default action, SIGTERM raises :class:`Terminated` while the folder is open), ``stage``
    is deleted and ``out`` is left as it was.

    Parameters
    ----------
    out : Path
        The output folder, as the user named it.
    command : str
        What writes the folder (``"tune"``, ``"Tuning.save"``), recorded in the manifest.
    arguments : dict
        Its arguments, recorded in the manifest (paths as text).
    overwrite : bool
        Replace a folder that holds files this tool did not write.
    flag : str, optional
        How ``out`` is named in the messages (default :attr:`FLAG`).
    earlier : frozenset of str, optional
        The files an earlier version of ``command`` wrote without a manifest: a folder of
        exactly these is replaced without ``overwrite`` (:func:`check_run_folder`).
    """

    #: How the folder and ``overwrite`` are named in the messages (a subclass may rename them:
    #: the command line's ``--out`` and ``--overwrite``).
    FLAG, OVERWRITE_FLAG = "folder", "overwrite=True"

    def __init__(
        self,
        out: Path,
        command: str,
        arguments: dict[str, Any] | None = None,
        *,
        overwrite: bool = False,
        flag: str | None = None,
        earlier: frozenset[str] = frozenset(),
    ) -> None:
        self.out = Path(out)
        self.command = command
        self.arguments = dict(arguments or {})
        self.overwrite = overwrite
        self.flag = self.FLAG if flag is None else flag
        self.overwrite_flag = self.OVERWRITE_FLAG
        self.earlier = frozenset(earlier)
        self.target = self._check(self.out)
        self.stage: Path | None = None
        self._sigterm: Any = None
        #: What the run wrote, relative to ``out`` (the manifest's list, once it is written).
        self.files: list[str] = []

    def _check(self, out: Path) -> Path:
        """:func:`check_run_folder` of ``out`` with this folder's flags; its real path."""
        return check_run_folder(
            out, self.flag, self.overwrite, self.overwrite_flag, earlier=self.earlier
        )

    def check_apart(
        self, path: Path | None, flag: str, holds: str, field: str | None = None
    ) -> None:
        """Refuse ``path`` (named ``flag``, holding ``holds``) inside the folder or around it.

        Inside, the swap would take it with the old outputs; around it, the outputs would be
        written into what it holds. ``None``: no such path, nothing to check. Refused with
        even ``overwrite``; ``field`` is the error's ``.field``.
        """
        if path is None:
            return
        real = _real(Path(path))
        if real == self.target or self.target in real.parents:
            raise InvalidInputError(
                f"{flag} {path} is inside {self.flag} {self.out}, which a run replaces as a "
                f"whole ({flag} would go with it): put it beside the output folder",
                field=field, value=path,
            )  # fmt: skip
        if real in self.target.parents:
            raise InvalidInputError(
                f"{self.flag} {self.out} is inside {flag} {path}, which holds only {holds}: "
                "put the output folder beside it",
                field=field, value=path,
            )  # fmt: skip

    def final(self, path: Path) -> Path:
        """Where ``path`` (in the stage) will be once the folder is in place."""
        if self.stage is None:
            return path
        return self.out / Path(path).relative_to(self.stage)

    def __enter__(self) -> Path:
        make_folder(self.target.parent, self.flag, self.out, field="folder")
        self._sigterm = _raise_on_sigterm()  # before the stage exists: never left behind
        try:
            self.stage = _new_folder(self.target.parent, f"{self.target.name}.{_NEW}")
        except OSError as exc:
            _restore_sigterm(self._sigterm)
            raise _refused(
                f"{self.flag} {self.out}: cannot write in {self.target.parent}: "
                f"{why(self.target.parent, exc, detail=False)}",
                self.out,
            ) from exc
        except BaseException:
            _restore_sigterm(self._sigterm)
            raise
        return self.stage

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: Any
    ) -> None:
        try:
            self._finish(kind)
        finally:
            _restore_sigterm(self._sigterm)

    def _finish(self, kind: type[BaseException] | None) -> None:
        stage = self.stage
        assert stage is not None, "RunFolder.__exit__ without __enter__"
        if kind is not None:
            with _sigint_deferred():
                shutil.rmtree(stage, ignore_errors=True)
            return
        try:
            self._write_manifest(stage)
            # Files may have appeared in --out while the run went on: check again, the folder
            # that is swapped (``out`` may be relative, and the run may have changed folder).
            self._check(self.target)
        except BaseException:
            with _sigint_deferred():
                shutil.rmtree(stage, ignore_errors=True)
            raise
        self._swap(stage)

    def _write_manifest(self, stage: Path) -> None:
        files = [
            e
            for e in _entries(stage)
            if e != MANIFEST and ((stage / e).is_file() or (stage / e).is_symlink())
        ]  # never itself (a manifest written into the stage by a save nested in a command)
        doc = {
            "tool": "afbdsc-nlink",
            "version": __version__,
            "command": self.command,
            "arguments": {k: _jsonable(v) for k, v in self.arguments.items()},
            "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "files": files,
        }
        (stage / MANIFEST).write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
        self.files = files

    def _swap(self, stage: Path) -> None:
        target = self.target
        old: Path | None = None
        swapped = False
        try:
            with _sigint_deferred():
                try:
                    if os.path.lexists(target):
                        old = _new_folder(target.parent, f"{target.name}.{_OLD}")
                        os.replace(target, old)  # onto an empty folder of ours
                    try:
                        os.rename(stage, target)
                        swapped = True
                    except OSError:
                        if old is not None:
                            os.rename(old, target)
                            old = None
                        raise
                except OSError as exc:
                    raise _refused(
                        f"{self.flag} {self.out}: could not move the new outputs into place "
                        f"({why(target, exc)}); they are left in {stage}",
                        self.out,
                    ) from exc
        finally:
            if swapped and old is not None:
                shutil.rmtree(old, ignore_errors=True)


def _jsonable(value: Any) -> Any:
    if isinstance(value, Path):
        return str(value)
    if value is None or isinstance(value, bool | int | str):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else str(value)
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    return repr(value)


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
