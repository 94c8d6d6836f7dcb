"""Where a study's batches run: here, in worker processes, on any executor or on Dask.

:func:`execute` yields each :class:`~afbdsc_nlink.study.batches.BatchTask` with its columns as
it finishes; a batch's numbers depend only on the task, so the table is the same bits
wherever it ran.
"""

from __future__ import annotations

import concurrent.futures as cf
import os
import pickle
import socket
import urllib.parse
import uuid
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from .._validate import integer, is_dask_client
from ..errors import InvalidInputError, MissingExtraError
from .batches import BatchTask, run_batch
from .study import require_sweep_extra
from .workers import local_pool

__all__ = ["check_executor", "connect_scheduler", "execute", "is_dask_client", "probe_scheduler"]


#: Seconds a scheduler address may take to accept a TCP connection before it is refused.
PROBE_TIMEOUT_S = 5.0

#: Seconds the Dask client may take to greet a scheduler that accepted the connection.
CONNECT_TIMEOUT_S = 30.0

_KINDS = (
    "None, a concurrent.futures.Executor (a Dask client's get_executor() too), a "
    "dask.distributed Client or a scheduler address (tcp://host:8786)"
)


def check_executor(executor: Any) -> None:
    """Refuse an executor of the wrong kind, or an address where nothing listens, at once.

    Called before anything is written; an address is probed with a TCP connection that
    must succeed within :data:`PROBE_TIMEOUT_S`.
    """
    if executor is None or isinstance(executor, cf.Executor) or is_dask_client(executor):
        return
    if isinstance(executor, str):
        probe_scheduler(executor)
        return
    raise InvalidInputError(f"executor must be {_KINDS}, got {type(executor).__name__}")


def probe_scheduler(address: str) -> None:
    """Refuse an address that is not ``scheme://host[:port]``, or where nothing listens.

    A ``tcp://`` or ``tls://`` address must accept a TCP connection within
    :data:`PROBE_TIMEOUT_S` (the Dask client alone would retry for its whole timeout);
    another scheme (``inproc://``, ``ucx://``) is left to Dask.
    """
    parts = urllib.parse.urlsplit(address)
    if not parts.scheme or "://" not in address:
        raise InvalidInputError(
            f"executor {address!r} is not a scheduler address (tcp://host:8786)"
        )
    if parts.scheme not in ("tcp", "tls"):
        return
    try:
        host, port = parts.hostname, parts.port or 8786
    except ValueError as exc:  # a port that is not a number
        raise InvalidInputError(
            f"executor {address!r} is not a scheduler address (tcp://host:8786): {exc}"
        ) from exc
    if not host:
        raise InvalidInputError(f"executor {address!r} names no host (tcp://host:8786)")
    try:
        socket.create_connection((host, port), timeout=PROBE_TIMEOUT_S).close()
    except OSError as exc:
        reason = exc.strerror or str(exc) or type(exc).__name__
        raise InvalidInputError(
            f"Cannot reach the Dask scheduler at {address!r}: nothing accepted a connection "
            f"at {host}:{port} within {PROBE_TIMEOUT_S:g} s ({reason})"
        ) from exc


def connect_scheduler(address: str) -> Any:
    """A ``dask.distributed.Client`` connected to ``address`` (probed first)."""
    try:
        from distributed import Client
    except ImportError:
        require_sweep_extra()
        raise MissingExtraError(
            'a scheduler address needs dask[distributed]: pip install "afbdsc-nlink[sweep]"'
        ) from None
    probe_scheduler(address)
    try:
        return Client(address, timeout=CONNECT_TIMEOUT_S)
    except (OSError, ValueError, TimeoutError) as exc:
        raise InvalidInputError(f"Cannot reach the Dask scheduler at {address!r}: {exc}") from exc


def execute(
    tasks: Sequence[BatchTask], executor: Any, workers: int | None
) -> Iterator[tuple[BatchTask, dict[str, np.ndarray]]]:
    """Yield each task with its columns as it finishes."""
    if not tasks:
        return
    if isinstance(executor, cf.Executor):  # Dask's get_executor() too: a plain Executor
        yield from _on_executor(tasks, executor)
        return
    if isinstance(executor, str):
        with connect_scheduler(executor) as client:
            yield from _on_dask(tasks, client)
        return
    if is_dask_client(executor):
        yield from _on_dask(tasks, executor)
        return
    if executor is not None:
        raise InvalidInputError(f"executor must be {_KINDS}, got {type(executor).__name__}")
    count = (os.cpu_count() or 1) if workers is None else integer("workers", workers, minimum=1)
    count = min(count, len(tasks))
    if count == 1:
        for task in tasks:
            yield task, run_batch(task)
        return
    with local_pool(count) as pool:  # workers that end with this process however it ends
        yield from _on_executor(tasks, pool)


def _dumps(task: BatchTask) -> bytes:
    """The task for a process: cloudpickle if present (a lambda q_d crosses), else pickle."""
    try:
        import cloudpickle
    except ImportError:
        return pickle.dumps(task)
    return bytes(cloudpickle.dumps(task))


def _run_pickled(payload: bytes) -> dict[str, np.ndarray]:
    return run_batch(pickle.loads(payload))


def _on_executor(
    tasks: Sequence[BatchTask], executor: cf.Executor
) -> Iterator[tuple[BatchTask, dict[str, np.ndarray]]]:
    futures = {executor.submit(_run_pickled, _dumps(t)): t for t in tasks}
    try:
        for future in cf.as_completed(futures):
            yield futures[future], future.result()
    finally:
        for future in futures:
            future.cancel()


def _on_dask(
    tasks: Sequence[BatchTask], client: Any
) -> Iterator[tuple[BatchTask, dict[str, np.ndarray]]]:
    from distributed import as_completed

    futures = {}
    token = uuid.uuid4().hex[:12]  # two studies on one scheduler never share a task
    for task in tasks:
        future = client.submit(run_batch, task, pure=False, key=f"afbdsc-{token}-{task.batch}")
        futures[future.key] = (future, task)
    try:
        for future in as_completed([f for f, _ in futures.values()]):
            yield futures[future.key][1], future.result()
    finally:
        for future, _ in futures.values():
            future.cancel()
