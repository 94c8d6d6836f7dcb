"""A study's store: each finished batch on disk at once, read back when the same study reruns.

The key of a store is a digest of what the study computes (:func:`study_key`), never of where
or how fast: a folder holding another study is refused, so batches of two studies are never
mixed. Every file is written atomically (a temporary file of the writing process, then a
rename); each batch file is checked when read (:mod:`~afbdsc_nlink.study.batch_files`), and a
damaged one is computed again. A process deletes only its own temporary files: one that a kill
left behind stays, ignored (see docs/reliability.md).
"""

from __future__ import annotations

import hashlib
import json
import os
import pickle
import secrets
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InvalidInputError
from ..model import Robot
from .batch_files import BatchLogs, batch_path, read_batch, write_batch
from .batches import BatchTask

__all__ = ["batch_path", "open_store", "store_batch", "stored_batches", "study_key"]

_STORE_FILE = "study.json"

#: The layout of a stored batch; part of the store's key, so that batches written by a
#: release with other columns are never mixed into this one's table (4: ``required_effort``;
#: 5: each batch file describes itself, with a digest, and its logs are stored beside it;
#: 6: the metric columns no longer name the window, ``max_abs_error`` for
#: ``max_abs_error_after_1s``; a store of an older format is refused, naming its format).
_STORE_FORMAT = 6


def study_key(
    info: Mapping[str, Any],
    tasks: Sequence[BatchTask],
    model: Robot,
    samples: tuple[np.ndarray, np.ndarray, np.ndarray],
    parameters: tuple[Any, ...],
) -> str:
    """A digest of what the study computes, not of where or how fast.

    The scalar description, the robot's dynamic parameters (every inertia, joint placement,
    limit and the gravity, exact bits), every reference sample the runs see, the controllers'
    parameters (pickled) and every sampled plant (exact float reprs).
    """
    digest = hashlib.sha256()
    described = {k: v for k, v in info.items() if k not in ("version", "reference")}
    digest.update(json.dumps({"format": _STORE_FORMAT, **described}, sort_keys=True,
                             default=repr).encode())  # fmt: skip
    digest.update(model_bytes(model))
    for array in samples:
        digest.update(np.ascontiguousarray(array, dtype=float).tobytes())
    try:
        import cloudpickle  # a lambda disturbance is hashed by its code

        dumped = bytes(cloudpickle.dumps(parameters, protocol=4))
    except ImportError:
        dumped = pickle.dumps(parameters, protocol=4)
    digest.update(dumped)
    digest.update(repr([(t.controller.key, t.runs, t.draws) for t in tasks]).encode())
    return digest.hexdigest()[:20]


def model_bytes(model: Robot) -> bytes:
    pm = model.model
    parts = [
        np.asarray(v, dtype=float)
        for v in (model.gravity, pm.effortLimit, pm.lowerPositionLimit, pm.upperPositionLimit)
    ]
    for i in range(1, pm.njoints):
        inertia = pm.inertias[i]
        parts += [
            np.array([inertia.mass]),
            np.asarray(inertia.lever, dtype=float),
            np.asarray(inertia.inertia, dtype=float),
            np.asarray(pm.jointPlacements[i].homogeneous, dtype=float),
        ]
    text = f"{model.name}|{list(model.joint_names)}|{pm.nq}|{pm.nv}|{model.flange}".encode()
    return text + b"".join(np.ascontiguousarray(p).tobytes() for p in parts)


def open_store(store: str | os.PathLike[str], info: Mapping[str, Any], key: str) -> Path:
    """The store's folder: made new, or checked to hold this study (``key``)."""
    folder = Path(store)
    marker = folder / _STORE_FILE
    if folder.exists() and not folder.is_dir():
        raise InvalidInputError(f"store {folder} is a file; name a folder")
    if marker.is_file():
        try:
            saved = json.loads(marker.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise InvalidInputError(f"store {folder}: cannot read {marker.name}: {exc}") from exc
        if not isinstance(saved, dict):
            raise InvalidInputError(
                f"store {folder}: its {marker.name} is a JSON {type(saved).__name__}, expected "
                "an object (a study's description); use another folder or delete it"
            )
        if saved.get("format", 3) != _STORE_FORMAT:  # format 3 did not record its own
            raise InvalidInputError(
                f"store {folder} holds batches of store format {saved.get('format', 3)}, from "
                f"another release; this one writes format {_STORE_FORMAT} (other columns): use "
                "another folder or delete it: batches of two formats are never mixed"
            )
        if saved.get("key") != key:
            raise InvalidInputError(
                f"store {folder} holds another study (robot {saved.get('robot')!r}, runs "
                f"{saved.get('runs')}, seed {saved.get('seed')}); use another folder or delete "
                "it: batches of two studies are never mixed"
            )
        return folder
    if folder.is_dir() and any(not _is_temporary(p) for p in folder.iterdir()):
        raise InvalidInputError(
            f"store {folder} is a folder with files but no {_STORE_FILE}: not a study's store; "
            "name an empty or new folder"
        )
    folder.mkdir(parents=True, exist_ok=True)
    text = json.dumps({"key": key, "format": _STORE_FORMAT, **info}, indent=2, default=repr)
    # Own temporary name: two processes opening one new store never write the same file.
    tmp = marker.with_name(f".{marker.name}.{os.getpid()}-{secrets.token_hex(4)}.tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, marker)
    finally:
        tmp.unlink(missing_ok=True)
    return folder


def _is_temporary(path: Path) -> bool:
    """A temporary file of a write in progress (or one a kill interrupted)."""
    return path.name.startswith(".") and path.name.endswith(".tmp") and path.is_file()


def stored_batches(
    folder: Path, tasks: Sequence[BatchTask], key: str, pd: Any
) -> dict[int, tuple[Any, BatchLogs]]:
    """The finished batches of ``tasks`` found whole in the store: ``batch -> (rows, logs)``.

    A damaged batch file is left out with a :class:`~afbdsc_nlink.errors.StoreWarning`: the
    study computes it again.
    """
    done = {}
    for task in tasks:
        found = read_batch(folder, key, task, pd)
        if found is not None:
            done[task.batch] = found
    return done


def store_batch(folder: Path, key: str, task: BatchTask, frame: Any, logs: BatchLogs) -> None:
    """Write a finished batch's rows and logs, atomically."""
    write_batch(folder, key, task, frame, logs)
