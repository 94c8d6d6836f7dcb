"""Ctrl-C to a sweep's whole process group: the workers ignore it, the parent ends them.

A terminal sends SIGINT to every process of its foreground group, the workers too. A worker
waiting for its next batch then raised ``KeyboardInterrupt`` in its queue's read and printed
the traceback under the parent's one-line message. The test starts the command line's sweep
in a group of its own, waits until a batch has come back (a file the parked parent writes)
and every process it started waits in ``read`` or on the queue's lock
(``/proc/PID/syscall``: the workers are idle, the case that printed), sends SIGINT to the
group, and checks the message, the status and that every process the sweep started is gone.
Nothing is timed: a failure is a deadline passed.
"""

import os
import signal
import subprocess
import sys
import time

import pytest

from afbdsc_nlink.study.workers import local_pool
from test_worker_lifetime import (
    DEADLINE_S,
    descendants,
    parked_cli_sweep,
    reap,
    wait_for,
    wait_gone,
)

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")

#: The command line's sweep on two workers; the parent parks once the first batch is stored.
CLI_SWEEP = parked_cli_sweep(2)


#: ``read`` and ``futex`` in ``/proc/PID/syscall`` (x86-64, arm64): an idle worker reads its
#: queue's pipe, or waits for the queue's lock while the other one reads.
READ_SYSCALL = {"x86_64": ("0", "202"), "aarch64": ("63", "98")}.get(os.uname().machine)


def waiting_in_read(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/syscall") as f:
            return f.read().split()[0] in (READ_SYSCALL or ())
    except (FileNotFoundError, PermissionError, IndexError):
        return False


@pytest.mark.skipif(READ_SYSCALL is None, reason="read's number on this machine")
def test_ctrl_c_to_the_process_group_prints_no_worker_traceback(tmp_path):
    ready = tmp_path / "ready"
    proc = subprocess.Popen(
        [sys.executable, "-c", CLI_SWEEP, str(ready), str(tmp_path / "store"),
         str(tmp_path / "out")],
        stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        start_new_session=True,  # its own process group, as a terminal's foreground job
    )  # fmt: skip
    started: list[tuple[int, str]] = []
    try:
        wait_for(ready, proc)
        started = descendants(proc.pid)
        assert len(started) >= 2, "the sweep started no workers"
        deadline = time.monotonic() + DEADLINE_S
        while not all(waiting_in_read(pid) for pid, _ in started):  # the workers are idle
            assert time.monotonic() < deadline, "the workers never waited for work"
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGINT)  # what Ctrl-C in a terminal does
        try:
            _, err = proc.communicate(timeout=DEADLINE_S)
        except subprocess.TimeoutExpired:  # say where it hangs: every thread's stack
            os.kill(proc.pid, signal.SIGUSR1)
            time.sleep(2)
            proc.kill()
            stack = proc.communicate()[1].decode()
            pytest.fail(f"the sweep did not end after Ctrl-C; its threads:\n{stack}")
        wait_gone(started)
    finally:
        reap(proc, started)
    text = err.decode()
    assert proc.returncode == 130, text
    assert "Traceback" not in text and "KeyboardInterrupt" not in text, text
    assert (tmp_path / "store" / "study.json").is_file()  # what was computed stays stored


def _sigint_handler() -> object:
    return signal.getsignal(signal.SIGINT)


def test_a_local_worker_ignores_sigint():
    with local_pool(2) as pool:
        assert pool.submit(_sigint_handler).result() == signal.SIG_IGN


def _forever() -> None:
    import threading

    threading.Event().wait()


def test_a_pool_left_by_an_exception_ends_its_busy_workers():
    with pytest.raises(KeyboardInterrupt), local_pool(2) as pool:  # noqa: PT012
        futures = [pool.submit(_forever) for _ in range(2)]
        started = [p for p in pool._processes.values()]
        raise KeyboardInterrupt
    for process in started:
        assert not process.is_alive()
    assert all(f.done() for f in futures)
