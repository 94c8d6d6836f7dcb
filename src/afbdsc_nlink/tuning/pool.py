"""Where a tune's batches run: one executor for the whole tune, and the robot it carries."""

from __future__ import annotations

import concurrent.futures as cf
import os
from collections.abc import Callable
from typing import Any

from .._validate import integer
from ..model import Robot
from ..study.executors import check_executor, connect_scheduler
from ..study.sweep import study_robot
from ..study.workers import local_pool

__all__ = ["BatchExecutor", "robot_of"]


class BatchExecutor:
    """``(executor for execute, worker count)``: a pool for the whole tune, closed after."""

    def __init__(self, executor: Any, workers: int | None) -> None:
        self.executor, self.workers = executor, workers
        self.close: Callable[..., Any] = lambda *exc: None

    def __enter__(self) -> tuple[Any, int]:
        executor = self.executor
        check_executor(executor)  # the wrong kind, or an address where nothing listens
        if isinstance(executor, cf.Executor):  # Dask's get_executor() too
            return executor, max(
                1, int(getattr(executor, "_max_workers", 0) or os.cpu_count() or 1)
            )
        if isinstance(executor, str):
            client = connect_scheduler(executor)
            self.close = lambda *exc: client.close()
            executor = client
        if executor is not None:  # a Dask client
            count = max(1, sum(executor.nthreads().values()))
            return executor, count
        count = (
            (os.cpu_count() or 1)
            if self.workers is None
            else integer("workers", self.workers, minimum=1)
        )
        if count == 1:
            return None, 1
        pool = local_pool(count)  # workers that end with this process however it ends
        self.close = pool.__exit__  # left by an exception (Ctrl-C): it ends its workers
        return pool, count

    def __exit__(self, *exc: object) -> None:
        self.close(*exc)


def robot_of(robot: Any) -> tuple[Robot, str | Robot]:
    """The robot here, and what a task carries: the sweep's rule, named for ``tune``."""
    return study_robot(robot, "tune")
