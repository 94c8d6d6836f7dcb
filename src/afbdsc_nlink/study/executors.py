"""Where a study's batches run: here, in worker processes, on any executor or on Dask.

:func:`execute` yields each :class:`~afbdsc_nlink.study.batches.BatchTask` with its columns as
it finishes; a batch's numbers depend only on the task, so the table is the same bits
wherever it ran.
"""

from __future__ import annotations

import concurrent.futures as cf
import os
import pickle
import uuid
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from .._validate import integer
from ..errors import InvalidInputError
from .batches import BatchTask, run_batch
from .study import require_sweep_extra
from .workers import local_pool

__all__ = ["check_executor", "execute"]


def check_executor(executor: Any) -> None:
    """Refuse an executor of the wrong kind before anything is written."""
    if executor is None or isinstance(executor, cf.Executor) or _is_dask_client(executor):
        return
    if isinstance(executor, str):
        if "://" not in executor:
            raise InvalidInputError(
                f"executor {executor!r} is not a scheduler address (tcp://host:8786)"
            )
        return
    raise InvalidInputError(
        "executor must be None, a concurrent.futures.Executor, a dask.distributed Client or a "
        f"scheduler address, got {type(executor).__name__}"
    )


def execute(
    tasks: Sequence[BatchTask], executor: Any, workers: int | None
) -> Iterator[tuple[BatchTask, dict[str, np.ndarray]]]:
    """Yield each task with its columns as it finishes."""
    if not tasks:
        return
    if isinstance(executor, str):
        yield from _on_dask_address(tasks, executor)
        return
    if _is_dask_client(executor):
        yield from _on_dask(tasks, executor)
        return
    if executor is not None:
        if not isinstance(executor, cf.Executor):
            raise InvalidInputError(
                "executor must be None, a concurrent.futures.Executor, a dask.distributed "
                f"Client or a scheduler address, got {type(executor).__name__}"
            )
        yield from _on_executor(tasks, executor)
        return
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


def _is_dask_client(obj: Any) -> bool:
    return type(obj).__module__.startswith("distributed") and hasattr(obj, "submit")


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


def _on_dask_address(
    tasks: Sequence[BatchTask], address: str
) -> Iterator[tuple[BatchTask, dict[str, np.ndarray]]]:
    try:
        from distributed import Client
    except ImportError:
        require_sweep_extra()
        raise
    try:
        client = Client(address, timeout=30)
    except (OSError, ValueError, TimeoutError) as exc:
        raise InvalidInputError(f"Cannot reach the Dask scheduler at {address!r}: {exc}") from exc
    with client:
        yield from _on_dask(tasks, client)
