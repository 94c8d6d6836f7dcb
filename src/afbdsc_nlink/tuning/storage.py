"""A tune's storage, checked before Optuna sees it, and spelt without its password.

:func:`checked_storage` takes what ``tune(storage=...)`` and ``Tuning.load(storage=...)`` are
given: ``None`` (in memory), an Optuna storage object, or a URL whose scheme is ``sqlite``,
``postgresql`` or ``mysql`` (with a driver: ``postgresql+psycopg2://``). A SQLite URL is
checked on disk: its folder exists, the file is a file (not a folder), is a SQLite database
(its header) or empty, and can be written, as can its folder (SQLite writes its journal
beside it). Anything else is refused with an :class:`~afbdsc_nlink.errors.InvalidInputError`
naming the storage and the cause; a plain path is told to be a ``sqlite:///`` URL.

:func:`masked` spells a URL with its password hidden (``postgresql://bob:***@host/db``):
what ``tuning.json``, every log line, error, report and title show. :func:`open_study`
creates or loads the study, one process at a time on a SQLite file (a lock on the file), and
retries the creation race of a shared database, so two tunes started together on one new
storage both succeed.
"""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from ..errors import InvalidInputError

__all__ = [
    "CREATION_ATTEMPTS",
    "SCHEMES",
    "STORAGE_ENV",
    "checked_storage",
    "masked",
    "open_study",
    "storage_of_file",
]

#: The URL schemes (SQLAlchemy back ends) a tune's storage may have.
SCHEMES = ("sqlite", "postgresql", "mysql")

#: The environment variable ``Tuning.load`` reads a storage URL from when ``tuning.json``
#: holds it masked (its password hidden) and the caller gives none.
STORAGE_ENV = "AFBDSC_NLINK_TUNE_STORAGE"

#: Attempts at creating a study on a shared database whose creation raced another process's.
CREATION_ATTEMPTS = 5

#: What every SQLite database file starts with.
_SQLITE_HEADER = b"SQLite format 3\x00"


def masked(storage: Any) -> str | None:
    """``storage`` as text with its password hidden (``***``); None stays None.

    A URL that SQLAlchemy cannot read is shown up to its ``@`` as ``***`` when it has one
    (``scheme://***@host...``); an Optuna storage object by its class name.
    """
    if storage is None:
        return None
    if not isinstance(storage, str):
        return type(storage).__name__
    url = _url(storage)
    if url is not None:
        return str(url.render_as_string(hide_password=True))
    head, at, tail = storage.rpartition("@")
    if at and "://" in head:
        return f"{head.split('://', 1)[0]}://***@{tail}"
    return storage


def scrubbed(text: str, storage: Any) -> str:
    """``text`` with the password of ``storage`` (a URL) replaced by ``***``."""
    url = _url(storage) if isinstance(storage, str) else None
    password = None if url is None else url.password
    if password:
        text = text.replace(str(password), "***")
    if isinstance(storage, str) and storage in text:
        text = text.replace(storage, str(masked(storage)))
    return text


def _url(storage: str) -> Any:
    """SQLAlchemy's URL of ``storage``, or None when it is not one."""
    try:
        from sqlalchemy.engine import make_url
        from sqlalchemy.exc import ArgumentError
    except ImportError:  # the tune extra is missing: said by require_tune_extra
        return None
    try:
        return make_url(storage)
    except (ArgumentError, ValueError, TypeError):
        return None


def checked_storage(storage: Any) -> Any:
    """``storage`` if a tune can use it, else an error naming it and the cause (see module).

    Returns
    -------
    None, str or optuna.storages.BaseStorage
        What to hand Optuna.

    Raises
    ------
    InvalidInputError
        Not a URL, a storage object or None; an unknown scheme; a SQLite file whose folder
        is missing, that is a folder, is not a SQLite database, or cannot be written.
    """
    if storage is None:
        return None
    if not isinstance(storage, str):
        try:
            from optuna.storages import BaseStorage
        except ImportError:  # the tune extra is missing: no storage object is one
            BaseStorage = ()  # type: ignore[assignment,misc]  # noqa: N806
        if isinstance(storage, BaseStorage):
            return storage
        raise InvalidInputError(
            f"storage must be a URL (sqlite:///tune.db, postgresql://..., mysql://...), an "
            f"Optuna storage or None, got {type(storage).__name__} {_short(storage)}"
        )
    shown = masked(storage)
    if "://" not in storage:
        raise InvalidInputError(
            f"storage {shown!r} is not a URL; a SQLite file is 'sqlite:///{storage}' "
            f"(or a PostgreSQL or MySQL URL)"
        )
    url = _url(storage)
    if url is None:
        raise InvalidInputError(f"storage {shown!r} is not a database URL SQLAlchemy can read")
    backend = url.get_backend_name()
    if backend not in SCHEMES:
        raise InvalidInputError(
            f"storage {shown!r} has the scheme {backend!r}; a tune's storage is one of "
            f"{', '.join(s + '://' for s in SCHEMES)}"
        )
    if backend == "sqlite" and url.database not in (None, "", ":memory:"):
        _check_sqlite_file(shown, Path(url.database))
    elif backend != "sqlite":
        _check_driver(shown, url)
    return storage


def _check_driver(shown: str | None, url: Any) -> None:
    """Refuse a PostgreSQL or MySQL URL whose driver (SQLAlchemy's DBAPI) is not installed."""
    try:
        dialect = url.get_dialect()
        dialect.import_dbapi()
    except ImportError as exc:
        driver = getattr(locals().get("dialect"), "driver", None) or url.get_driver_name()
        raise InvalidInputError(
            f"storage {shown!r} needs the database driver {driver!r}, which is not installed "
            f"({exc}); install it or name another driver in the URL "
            f"({url.get_backend_name()}+DRIVER://...)"
        ) from None
    except Exception as exc:  # SQLAlchemy's NoSuchModuleError: an unknown +driver
        raise InvalidInputError(
            f"storage {shown!r}: SQLAlchemy has no driver {url.get_driver_name()!r} "
            f"({type(exc).__name__})"
        ) from None


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _check_sqlite_file(shown: str | None, path: Path) -> None:
    """The checks of a SQLite database file (see the module)."""
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        cause = "is a file" if folder.exists() else "does not exist"
        raise InvalidInputError(f"storage {shown!r}: its folder {folder} {cause}")
    if path.is_dir():
        raise InvalidInputError(f"storage {shown!r}: {path} is a folder, not a SQLite file")
    if path.exists():
        if not path.is_file():
            raise InvalidInputError(f"storage {shown!r}: {path} is not a regular file")
        try:
            with open(path, "rb") as f:
                head = f.read(len(_SQLITE_HEADER))
        except OSError as exc:
            raise InvalidInputError(
                f"storage {shown!r}: cannot read {path}: {exc.strerror or exc}"
            ) from exc
        if head and head != _SQLITE_HEADER:
            raise InvalidInputError(
                f"storage {shown!r}: {path} is not a SQLite database (it starts with "
                f"{head[:16]!r}); name a new file or a tune's database"
            )
        if not os.access(path, os.W_OK):
            raise InvalidInputError(f"storage {shown!r}: {path} is read-only")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InvalidInputError(
            f"storage {shown!r}: its folder {folder} is read-only (SQLite writes its journal there)"
        )


def storage_of_file(storage: Any) -> Path | None:
    """The file of a SQLite URL (None: another storage, or SQLite in memory)."""
    if not isinstance(storage, str):
        return None
    url = _url(storage)
    if url is None or url.get_backend_name() != "sqlite":
        return None
    return None if url.database in (None, "", ":memory:") else Path(url.database)


@contextlib.contextmanager
def _exclusive(path: Path | None) -> Iterator[None]:
    """Hold an exclusive lock on ``path`` (a SQLite file; created empty if new), or nothing.

    ``flock`` on Linux and macOS is independent of SQLite's own ``fcntl`` locks: it orders
    the processes creating one study, it does not block SQLite.
    """
    try:
        import fcntl
    except ImportError:  # Windows: the retries of open_study are all there is
        yield
        return
    if path is None:
        yield
        return
    with open(path, "ab") as handle:  # an empty file is an empty SQLite database
        fcntl.flock(handle.fileno(), fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle.fileno(), fcntl.LOCK_UN)


def open_study(
    optuna: Any,
    storage: Any,
    create: Callable[[Any], Any],
    setup: Callable[[Any], None],
) -> Any:
    """``create(storage)`` then ``setup(study)``, one process at a time, errors in our words.

    ``create`` is Optuna's ``create_study(..., load_if_exists=True)`` on ``storage``;
    ``setup`` writes the study's description and queues its first trial, or checks them.
    On a SQLite file both run under an exclusive lock of the file; on a shared database the
    creation is tried again (up to :data:`CREATION_ATTEMPTS` times) when another process
    created the same study at the same moment (SQLAlchemy's ``IntegrityError``).

    Raises
    ------
    InvalidInputError
        The storage cannot be opened (the database refuses the connection, the file is
        damaged), naming it with its password hidden.
    """
    try:
        from sqlalchemy.exc import IntegrityError, SQLAlchemyError
    except ImportError:  # pragma: no cover - optuna needs sqlalchemy for a URL
        IntegrityError = SQLAlchemyError = ()  # type: ignore[assignment,misc]  # noqa: N806
    shown = masked(storage)
    for attempt in range(CREATION_ATTEMPTS):
        try:
            with _exclusive(storage_of_file(storage)):
                study = create(storage)
                setup(study)
            return study
        except IntegrityError:
            if attempt == CREATION_ATTEMPTS - 1:
                raise InvalidInputError(
                    f"storage {shown!r}: the study could not be created: another process "
                    f"kept creating it ({CREATION_ATTEMPTS} attempts)"
                ) from None
            time.sleep(0.1 * (attempt + 1))
        except (SQLAlchemyError, OSError, ImportError) as exc:
            raise InvalidInputError(
                f"storage {shown!r} cannot be opened: {scrubbed(_first_line(exc), storage)}"
            ) from None
    raise AssertionError("unreachable")  # pragma: no cover


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}"
