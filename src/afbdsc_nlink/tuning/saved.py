"""Reading what :meth:`~afbdsc_nlink.tuning.result.Tuning.save` wrote: ``tuning.json``, its storage.

Each reader refuses a damaged or foreign file with an error naming it: a ``tuning.json`` that
is not a tune's, a storage whose password was masked, a SQLite file gone, a study not there.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from ..errors import InvalidInputError
from .storage import STORAGE_ENV, checked_storage, masked, open_study, storage_of_file

__all__ = ["document_of", "load_study", "storage_for"]

#: The keys every ``tuning.json`` holds (:meth:`Tuning.save`).
_DOCUMENT_KEYS = ("config", "space", "storage", "study_name", "best_point", "best_values",
                  "paper_values")  # fmt: skip


def document_of(path: Path) -> dict[str, Any]:
    """``tuning.json`` read and checked to be a tune's, or an error naming the file."""
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise InvalidInputError(
            f"{path} is not a tune's description (truncated or edited?): {exc}"
        ) from exc
    if not isinstance(doc, dict):
        raise InvalidInputError(
            f"{path} is not a tune's description: a JSON {type(doc).__name__}, expected an object"
        )
    missing = [k for k in _DOCUMENT_KEYS if k not in doc]
    if missing:
        raise InvalidInputError(f"{path} is not a tune's description: it lacks {missing}")
    for key in ("config", "space"):
        if not isinstance(doc[key], dict):
            raise InvalidInputError(
                f"{path} is not a tune's description: its {key!r} is a "
                f"{type(doc[key]).__name__}, expected an object"
            )
    return doc


def storage_for(path: Path, saved: Any, given: str | None) -> str | None:
    """The storage to load the study from: the caller's, the environment's, or the file's."""
    if given is None:
        given = os.environ.get(STORAGE_ENV) or None
    if given is not None:
        checked_storage(given)
        return given
    if saved is None:
        return None
    if not isinstance(saved, str):
        raise InvalidInputError(f"{path}: its storage must be a URL, got {saved!r}")
    if "***" in saved:
        raise InvalidInputError(
            f"{path} holds its storage {saved!r} with the password hidden: pass "
            f"Tuning.load(folder, storage=URL) or set {STORAGE_ENV}"
        )
    return saved


def load_study(path: Path, name: Any, url: str) -> Any:
    """The saved study from its storage, or an error naming ``tuning.json`` and the storage."""
    from .extra import require_tune_extra

    optuna = require_tune_extra()
    shown = masked(url)
    file = storage_of_file(url)
    if file is not None and not file.is_file():
        raise InvalidInputError(
            f"{path}: its storage {shown!r} is gone ({file} does not exist); the trials' table "
            "is in trials.parquet, the study itself is lost"
        )
    checked_storage(url)
    if not isinstance(name, str):
        raise InvalidInputError(f"{path}: its study_name must be text, got {name!r}")

    def create(where: Any) -> Any:
        return optuna.load_study(study_name=name, storage=where)

    try:
        return open_study(optuna, url, create, lambda study: None)
    except KeyError:  # Optuna: no study of that name in the storage
        raise InvalidInputError(f"{path}: its storage {shown!r} holds no study {name!r}") from None
