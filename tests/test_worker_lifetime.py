"""Worker processes end with their parent, however it ends (SIGTERM, SIGKILL).

Each test starts a Python process, waits for it to say (by a file) that its workers are up and
that it is now parked, records the processes it started (from /proc), kills that one process
and then waits, with a generous deadline, for every process it had started to be gone and for
its stdout and stderr to reach their end (no one left holding them). Nothing is timed: a
failure is a deadline passed, never a race lost.
"""

import ast
import os
import signal
import subprocess
import sys
import textwrap
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

import afbdsc_nlink as A
from afbdsc_nlink.study import workers
from afbdsc_nlink.tuning import pool as tuning_pool

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")

#: Seconds any step may take on a loaded machine (a deadline, never a duration).
DEADLINE_S = 300.0

#: Park the process for good, once it has written the readiness file named by argv[1].
PARK = textwrap.dedent(
    """
    import faulthandler, signal, sys, threading
    from pathlib import Path

    faulthandler.register(signal.SIGUSR1, all_threads=True)  # a test's view of a hang
    # Ctrl-C as a terminal's foreground job has it: a test run started in the background
    # (no job control) hands its children SIGINT ignored, and Python keeps it ignored.
    signal.signal(signal.SIGINT, signal.default_int_handler)

    def park():
        Path(sys.argv[1]).write_text("parked")
        threading.Event().wait()
    """
)

SWEEP = PARK + textwrap.dedent(
    """
    from afbdsc_nlink.study import sweep

    def progress(done, total):
        if done:  # a batch came back from a worker: the pool is up
            park()

    if __name__ == "__main__":
        sweep("two_link", None, 0.5, runs=6, batch_size=1, workers=2, progress=progress,
              t_settle=0.1)
    """
)


def parked_cli_sweep(runs: int) -> str:
    """The command line's sweep of ``runs`` runs on two workers, parked once a batch is stored.

    ``python -c SCRIPT READY STORE OUT``; it exits with the command's status.
    """
    return PARK + textwrap.dedent(
        f"""
        import importlib
        from afbdsc_nlink.cli import main

        sweep_module = importlib.import_module("afbdsc_nlink.study.sweep")
        real_store_batch = sweep_module.store_batch

        def store_then_park(*args, **kwargs):
            real_store_batch(*args, **kwargs)
            park()

        sweep_module.store_batch = store_then_park
        if __name__ == "__main__":
            sys.exit(main(["sweep", "--robot", "two_link", "--duration", "0.5",
                           "--t-settle", "0.1", "--runs", "{runs}", "--batch-size", "1",
                           "--workers", "2", "--quiet", "--store", sys.argv[2],
                           "--out", sys.argv[3]]))
        """
    )


CLI_SWEEP = parked_cli_sweep(6)

POOL = PARK + textwrap.dedent(
    """
    import os
    from afbdsc_nlink.study.workers import local_pool

    if __name__ == "__main__":
        pool = local_pool(2)
        [f.result() for f in [pool.submit(os.getpid) for _ in range(4)]]
        park()
    """
)


def identity(pid: int) -> tuple[int, str] | None:
    """``(pid, start time)`` of a live process, None if it is gone (or a zombie)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
    except (FileNotFoundError, ProcessLookupError):
        return None
    if fields[0] in ("Z", "X"):  # exited, waiting for its (dead) parent's reaper
        return None
    return pid, fields[19]  # field 22 of stat: the start time


def descendants(pid: int) -> list[tuple[int, str]]:
    """Every live process below ``pid``, with its start time (a pid reused is not it)."""
    found: list[tuple[int, str]] = []
    todo = [pid]
    while todo:
        parent = todo.pop()
        try:
            threads = os.listdir(f"/proc/{parent}/task")
        except FileNotFoundError:
            continue
        for thread in threads:
            try:
                with open(f"/proc/{parent}/task/{thread}/children") as f:
                    kids = [int(p) for p in f.read().split()]
            except FileNotFoundError:
                continue
            for kid in kids:
                ident = identity(kid)
                if ident is not None and ident not in found:
                    found.append(ident)
                    todo.append(kid)
    return found


def alive(processes: list[tuple[int, str]]) -> list[tuple[int, str]]:
    return [p for p in processes if identity(p[0]) == p]


def wait_for(path: Path, proc: subprocess.Popen) -> None:
    deadline = time.monotonic() + DEADLINE_S
    while not path.exists():
        if proc.poll() is not None:
            out, err = proc.communicate()
            pytest.fail(f"the process ended before it parked: {err.decode()[-2000:]}")
        assert time.monotonic() < deadline, f"{path.name} did not appear"
        time.sleep(0.05)


def wait_gone(started: list[tuple[int, str]]) -> None:
    """Wait, to :data:`DEADLINE_S`, until none of the processes ``started`` runs."""
    deadline = time.monotonic() + DEADLINE_S
    while alive(started):
        assert time.monotonic() < deadline, f"still running: {alive(started)}"
        time.sleep(0.05)


def reap(proc: subprocess.Popen, started: list[tuple[int, str]]) -> None:
    """Kill what a test started and still runs (its check failed), then ``proc``; collect it."""
    for pid, _ in alive(started):  # only what this test started
        os.kill(pid, signal.SIGKILL)
    if proc.poll() is None:
        proc.kill()
    proc.communicate()


def kill_and_check(code: str, args: list[str], ready: Path, sig: int) -> None:
    """Start ``code``, wait until it parks, kill it with ``sig``; nothing it started lives."""
    proc = subprocess.Popen(
        [sys.executable, "-c", code, str(ready), *args],
        stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
    )  # fmt: skip
    started: list[tuple[int, str]] = []
    try:
        wait_for(ready, proc)
        started = descendants(proc.pid)
        assert started, "the process started no worker"
        os.kill(proc.pid, sig)
        # Returns once every holder of the pipes has closed them: the workers too.
        proc.communicate(timeout=DEADLINE_S)
        wait_gone(started)
    finally:
        reap(proc, started)


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM], ids=["SIGKILL", "SIGTERM"])
def test_a_killed_sweep_leaves_no_worker_and_no_resource_tracker(tmp_path, sig):
    kill_and_check(SWEEP, [], tmp_path / "ready", sig)


def test_a_command_line_sweep_ended_by_sigterm_releases_the_callers_pipes(tmp_path):
    args = [str(tmp_path / "store"), str(tmp_path / "out")]
    kill_and_check(CLI_SWEEP, args, tmp_path / "ready", signal.SIGTERM)


def test_the_local_pool_ends_with_its_parent_after_sigkill(tmp_path):
    kill_and_check(POOL, [], tmp_path / "ready", signal.SIGKILL)


def test_a_worker_watchdog_ends_its_process_when_the_parent_is_already_gone():
    code = "from afbdsc_nlink.study.workers import watch_parent; watch_parent(1)\n"
    code += "import threading; threading.Event().wait()"
    proc = subprocess.run([sys.executable, "-c", code], timeout=DEADLINE_S, check=False)
    assert proc.returncode == 1  # its parent is not process 1: it ended itself


def test_a_tunes_local_workers_are_the_watched_pool(monkeypatch):
    made: list[int] = []

    def recording_pool(count: int) -> ThreadPoolExecutor:
        made.append(count)
        return ThreadPoolExecutor(count)

    monkeypatch.setattr(tuning_pool, "local_pool", recording_pool)
    with tuning_pool.BatchExecutor(None, 2) as (executor, count):
        assert isinstance(executor, ThreadPoolExecutor) and count == 2
    assert made == [2]


def test_no_module_starts_a_process_pool_but_the_watched_one():
    package = Path(A.__file__).parent
    own = Path(workers.__file__)
    found = []
    for path in package.rglob("*.py"):
        if path == own:
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            name = getattr(node, "attr", None) or getattr(node, "id", None)
            if name in ("ProcessPoolExecutor", "Pool", "get_context"):
                found.append(f"{path.relative_to(package)}:{node.lineno}")
    assert found == []


def test_local_pool_refuses_a_worker_count_that_is_not_a_positive_integer():
    with pytest.raises(A.InvalidInputError, match="workers"):
        workers.local_pool(0)
