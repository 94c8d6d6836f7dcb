"""Where a tune's batches run: one executor for the whole tune, and the robot it carries."""

from __future__ import annotations

import concurrent.futures as cf
import os
from collections.abc import Callable
from typing import Any

from .._validate import integer
from ..errors import InvalidInputError
from ..model import Robot
from ..study.sweep import study_robot
from ..study.workers import local_pool

__all__ = ["BatchExecutor", "robot_of"]


class BatchExecutor:
    """``(executor for execute, worker count)``: a pool for the whole tune, closed after."""

    def __init__(self, executor: Any, workers: int | None) -> None:
        self.executor, self.workers = executor, workers
        self.close: Callable[[], None] = lambda: None

    def __enter__(self) -> tuple[Any, int]:
        executor = self.executor
        if isinstance(executor, str):
            from distributed import Client

            try:
                client = Client(executor, timeout=30)
            except (OSError, ValueError, TimeoutError) as exc:
                raise InvalidInputError(
                    f"Cannot reach the Dask scheduler at {executor!r}: {exc}"
                ) from exc
            self.close = client.close
            executor = client
        if executor is not None and not isinstance(executor, cf.Executor):  # a Dask client
            count = max(1, sum(executor.nthreads().values()))
            return executor, count
        if executor is not None:
            return executor, max(
                1, int(getattr(executor, "_max_workers", 0) or os.cpu_count() or 1)
            )
        count = (
            (os.cpu_count() or 1)
            if self.workers is None
            else integer("workers", self.workers, minimum=1)
        )
        if count == 1:
            return None, 1
        pool = local_pool(count)  # workers that end with this process however it ends
        self.close = lambda: pool.shutdown(cancel_futures=True)
        return pool, count

    def __exit__(self, *exc: object) -> None:
        self.close()


def robot_of(robot: Any) -> tuple[Robot, str | Robot]:
    """The robot here, and what a task carries: the sweep's rule, named for ``tune``."""
    return study_robot(robot, "tune")
