"""A stored batch: its rows and its logs on disk, written atomically and checked when read.

A finished batch is ``batch-NNNNN.parquet`` (its table rows) and, when the study keeps logs
(``log_every``), ``batch-NNNNN.logs.npz`` (``t``, ``q``, ``tau``), written first: the Parquet
file is the batch's commit. The Parquet file's metadata describes the batch: the study's key,
the batch number, its row count, and a SHA-256 digest of its rows and of its logs.

:func:`read_batch` checks everything it reads against the batch it should be (the study, the
number, the columns and their types, the rows, the runs, the controller, both digests); a file
that fails any check is damaged: a :class:`~afbdsc_nlink.errors.StoreWarning` names it and
why, and the batch is computed again (its new files replace the damaged ones). A batch is
never half-read: it is used whole or recomputed whole.
"""

from __future__ import annotations

import hashlib
import json
import os
import secrets
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import StoreWarning
from ..results.metrics import metric_names
from ..sim.uncertainty import DRAW_FIELDS
from .batches import RATE_COLUMNS, BatchTask

__all__ = [
    "BatchLogs",
    "batch_columns",
    "batch_frame",
    "batch_logs",
    "batch_path",
    "read_batch",
    "write_batch",
]

#: ``(t (K,), q (runs, K, n), tau (runs, K, n))`` of a batch's runs, or None without a log.
BatchLogs = tuple[np.ndarray, np.ndarray, np.ndarray] | None

#: The key of a batch's description in its Parquet file's metadata.
_META_KEY = b"afbdsc_nlink.batch"

_LOG_NAMES = ("t", "q", "tau")


def batch_path(folder: Path, batch: int) -> Path:
    """Where batch ``batch``'s rows are stored."""
    return folder / f"batch-{batch:05d}.parquet"


def logs_path(folder: Path, batch: int) -> Path:
    """Where batch ``batch``'s logs are stored (with ``log_every``)."""
    return folder / f"batch-{batch:05d}.logs.npz"


def batch_columns(task: BatchTask) -> list[str]:
    """The table's columns of a batch's rows, in order."""
    saturation = [] if task.torque_limit is None else ["saturated_fraction"]
    return [
        "run", "controller", *(f[0] for f in DRAW_FIELDS), *metric_names(),
        *saturation, "effort_ratio", "required_effort", *RATE_COLUMNS, "theta_norm_final",
        "diverged",
        "diverged_at_s", "wall_time_s",
    ]  # fmt: skip


def _kind(name: str) -> str:
    """The numpy kind of a column: ``i`` (run), ``O`` (controller), ``b`` (diverged), ``f``."""
    return {"run": "i", "controller": "O", "diverged": "b"}.get(name, "f")


def batch_frame(task: BatchTask, columns: dict[str, np.ndarray], pd: Any) -> tuple[Any, BatchLogs]:
    """The table rows of a finished batch (from :func:`run_batch`'s columns) and its logs."""
    logs: BatchLogs = None
    if "log_q" in columns:
        logs = (columns["log_t"], columns["log_q"], columns["log_tau"])
    data = {k: columns[k] for k in batch_columns(task) if k != "controller"}
    frame = pd.DataFrame(data)
    frame.insert(1, "controller", task.controller.key)
    return frame, logs


def batch_logs(
    task: BatchTask, logs: BatchLogs
) -> dict[tuple[str, int], tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """A study's ``logs`` entries of a batch: ``(controller, run) -> (t, q, tau)``."""
    if logs is None:
        return {}
    t, q, tau = logs
    return {(task.controller.key, int(r)): (t, q[i], tau[i]) for i, r in enumerate(task.runs)}


def _frame_digest(frame: Any) -> str:
    digest = hashlib.sha256()
    for name in frame.columns:
        column = frame[name]
        digest.update(f"{name}\0{len(column)}\0".encode())
        if _kind(name) == "O":
            digest.update("\0".join(str(v) for v in column).encode())
        else:
            values = column.to_numpy()
            digest.update(values.dtype.str.encode())
            digest.update(np.ascontiguousarray(values).tobytes())
    return digest.hexdigest()


def _logs_digest(logs: BatchLogs) -> str | None:
    if logs is None:
        return None
    digest = hashlib.sha256()
    for name, array in zip(_LOG_NAMES, logs, strict=True):
        array = np.ascontiguousarray(array, dtype=float)
        digest.update(f"{name}\0{array.shape}\0".encode())
        digest.update(array.tobytes())
    return digest.hexdigest()


def _replace_atomically(path: Path, write: Callable[[Path], None]) -> None:
    """``write`` a temporary file of this process beside ``path``, then rename it into place.

    The temporary file is deleted if anything fails; no other file is touched.
    """
    tmp = path.with_name(f".{path.name}.{os.getpid()}-{secrets.token_hex(4)}.tmp")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_batch(folder: Path, key: str, task: BatchTask, frame: Any, logs: BatchLogs) -> None:
    """Write a finished batch: its logs, then its rows with their description (atomically)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    if logs is not None:

        def write_logs(tmp: Path) -> None:
            with open(tmp, "wb") as f:
                t, q, tau = logs
                np.savez(f, t=t, q=q, tau=tau)

        _replace_atomically(logs_path(folder, task.batch), write_logs)
    description = {
        "study": key,
        "batch": task.batch,
        "rows": len(frame),
        "digest": _frame_digest(frame),
        "logs": _logs_digest(logs),
    }
    table = pa.Table.from_pandas(frame, preserve_index=False)
    meta = dict(table.schema.metadata or {})
    meta[_META_KEY] = json.dumps(description).encode()
    table = table.replace_schema_metadata(meta)
    _replace_atomically(batch_path(folder, task.batch), lambda tmp: pq.write_table(table, tmp))


def read_batch(folder: Path, key: str, task: BatchTask, pd: Any) -> tuple[Any, BatchLogs] | None:
    """A stored batch's ``(rows, logs)``; None if it is not stored, or damaged (a warning)."""
    path = batch_path(folder, task.batch)
    if not path.is_file():
        return None
    found, problem = _checked(folder, key, task, pd)
    if problem is not None:
        warnings.warn(
            f"store {folder}: {path.name} {problem}; batch {task.batch} is computed again",
            StoreWarning,
            stacklevel=3,
        )
        return None
    return found


def _checked(
    folder: Path, key: str, task: BatchTask, pd: Any
) -> tuple[tuple[Any, BatchLogs] | None, str | None]:
    """``((rows, logs), None)``, or ``(None, what is wrong)``."""
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(batch_path(folder, task.batch))
    except Exception as exc:  # pyarrow raises ArrowInvalid, OSError, ...
        return None, f"cannot be read ({' '.join(str(exc).split()) or type(exc).__name__})"
    raw = (table.schema.metadata or {}).get(_META_KEY)
    if raw is None:
        return None, "has no batch description"
    try:
        meta = json.loads(raw)
    except ValueError:
        meta = None
    if not isinstance(meta, dict):
        return None, "has a batch description that is not a JSON object"
    if meta.get("study") != key:
        return None, "belongs to another study"
    if meta.get("batch") != task.batch:
        return None, f"holds batch {meta.get('batch')!r}"
    expected = batch_columns(task)
    if table.column_names != expected:
        missing = [c for c in expected if c not in table.column_names]
        extra = [c for c in table.column_names if c not in expected]
        return None, f"has other columns (missing {missing}, unexpected {extra})"
    frame = table.to_pandas()
    for name in expected:
        if frame[name].dtype.kind != _kind(name):
            return None, f"has column {name} of type {frame[name].dtype}"
    if len(frame) != len(task.runs) or meta.get("rows") != len(task.runs):
        return None, f"has {len(frame)} rows, not the batch's {len(task.runs)}"
    if list(frame["run"]) != list(task.runs) or set(frame["controller"]) != {task.controller.key}:
        return None, "holds other runs than its batch's"
    if meta.get("digest") != _frame_digest(frame):
        return None, "does not match its digest (its rows changed after it was written)"
    logs, problem = _read_logs(folder, task, meta.get("logs"))
    if problem is not None:
        return None, problem
    return (frame, logs), None


def _read_logs(folder: Path, task: BatchTask, digest: Any) -> tuple[BatchLogs, str | None]:
    if task.log_every is None:
        return None, None
    path = logs_path(folder, task.batch)
    if digest is None:
        return None, "has no logs, which this study keeps"
    try:
        with open(path, "rb") as f, np.load(f, allow_pickle=False) as data:
            logs: BatchLogs = (data["t"], data["q"], data["tau"])
    except FileNotFoundError:
        return None, f"has no logs file {path.name}"
    except Exception as exc:  # zipfile, numpy and OS errors of a damaged archive
        return None, f"has a logs file {path.name} that cannot be read ({exc})"
    if _logs_digest(logs) != digest:
        return None, f"has a logs file {path.name} that does not match its digest"
    return logs, None
