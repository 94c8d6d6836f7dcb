"""Worker processes on this machine that end with the process that started them.

A :class:`concurrent.futures.ProcessPoolExecutor` worker blocks on its call queue, whose pipe
it holds both ends of: when the parent dies without shutting the pool down (SIGTERM, SIGKILL,
an ``os._exit``), nothing tells the worker, which then lives for good, and so does
multiprocessing's resource tracker, which ends only when every process holding its pipe has.
Both hold the parent's stdout and stderr, so a caller reading them waits for ever.

:func:`local_pool` gives each worker a watchdog, as the meshcat server has: a daemon thread
that ends the worker within :data:`WATCH_PERIOD_S` once its parent is gone (its parent
process id changes when it is re-parented). The resource tracker then sees its pipe close and
ends too. Each worker also shows its warnings as the process that started it does: the
parent's ``warnings.showwarning``, when it pickles (the command line's one-line display does),
is put in place in the worker.

Ctrl-C in a terminal sends SIGINT to the whole process group, the workers too. A worker
ignores it (its initializer sets ``SIG_IGN``): the parent alone is interrupted, and the pool
(:class:`LocalPool`), left by an exception, ends its workers itself (SIGTERM, then
``shutdown``) instead of waiting for their batches. Before, each worker raised its own
``KeyboardInterrupt`` and sometimes printed its traceback under the parent's one-line message.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import pickle
import signal
import threading
import time
import warnings
from typing import Any, Literal

from .._validate import integer

__all__ = ["WATCH_PERIOD_S", "LocalPool", "local_pool", "watch_parent"]

#: Seconds between two looks of a worker's watchdog at its parent.
WATCH_PERIOD_S = 0.5


def _watch(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(WATCH_PERIOD_S)
    os._exit(1)  # no cleanup: the parent that would have collected anything is gone


def watch_parent(parent: int) -> None:
    """End this process within :data:`WATCH_PERIOD_S` of process ``parent`` ending.

    Called in a worker (a pool's ``initializer``) with the process id of the process that
    started it; a daemon thread watches ``os.getppid()``.
    """
    threading.Thread(target=_watch, args=(parent,), name="parent-watchdog", daemon=True).start()


def _start_worker(parent: int, show: Any) -> None:
    """A worker's initializer: ignore Ctrl-C, watch ``parent``, show warnings with ``show``."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent is interrupted and ends us
    watch_parent(parent)
    if show is not None:
        warnings.showwarning = show


def _display_of_warnings() -> Any:
    """The ``warnings.showwarning`` in place if not Python's own and it pickles, else None."""
    show = warnings.showwarning
    if show is getattr(warnings, "_showwarning_orig", None):
        return None
    try:
        pickle.dumps(show)
    except Exception:  # a closure, a bound method of something that does not pickle: any
        return None
    return show


class LocalPool(cf.ProcessPoolExecutor):
    """A process pool that ends its workers when left by an exception (Ctrl-C among them).

    ``with pool:`` left normally shuts down as any pool does (waiting for the work); left by
    an exception it calls :meth:`terminate`, so an interrupted study does not wait for the
    batches in flight.
    """

    def terminate(self) -> None:
        """End every worker now (SIGTERM), cancel what is queued, and reap them."""
        processes = list((getattr(self, "_processes", None) or {}).values())
        for process in processes:
            if process.is_alive():
                process.terminate()
        self.shutdown(wait=True, cancel_futures=True)
        for process in processes:
            process.join()

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> Literal[False]:
        if exc_type is None:
            self.shutdown(wait=True)
        else:
            self.terminate()
        return False


def local_pool(workers: int) -> LocalPool:
    """A pool of ``workers`` spawned processes, each ending with this process however it ends.

    Spawned, not forked: a fork of a process holding threads (a progress bar, a Dask client)
    can deadlock. The workers show their warnings as this process does when its
    ``warnings.showwarning`` pickles, and ignore SIGINT (see the module).
    """
    count = integer("workers", workers, minimum=1)
    return LocalPool(
        max_workers=count,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_start_worker,
        initargs=(os.getpid(), _display_of_warnings()),
    )
