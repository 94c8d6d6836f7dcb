"""SIGTERM ends a command as Ctrl-C does: its hidden staging folder is deleted, status 143."""

import signal
import subprocess
import sys
import time

import pytest

from afbdsc_nlink.cli.run_folder import RunFolder


def staging(parent) -> list[str]:
    return [p.name for p in parent.iterdir() if "afbdsc-new" in p.name or "afbdsc-old" in p.name]


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_sigterm_during_a_run_leaves_no_staging_folder(tmp_path):
    out = tmp_path / "run"
    argv = [sys.executable, "-m", "afbdsc_nlink", "track", "--robot", "two_link",
            "--duration", "600", "--controllers", "pd_gravity", "--out", str(out)]  # fmt: skip
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 240
        while not staging(tmp_path):  # the run has started writing aside
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "the staging folder never appeared"
            time.sleep(0.05)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert "afbdsc-nlink track: terminated" in err
    assert staging(tmp_path) == [] and not out.exists()


def test_a_run_folder_that_raises_deletes_its_stage(tmp_path):
    folder = RunFolder(tmp_path / "run", "track")
    with pytest.raises(RuntimeError), folder as stage:
        (stage / "x").write_text("half")
        raise RuntimeError("stopped")
    assert staging(tmp_path) == []


def test_sigterm_keeps_its_default_action_outside_a_run_folder(tmp_path):
    assert signal.getsignal(signal.SIGTERM) == signal.SIG_DFL
    with RunFolder(tmp_path / "run", "track"):
        assert signal.getsignal(signal.SIGTERM) != signal.SIG_DFL
    assert signal.getsignal(signal.SIGTERM) == signal.SIG_DFL


def test_a_handler_of_the_callers_is_left_alone(tmp_path):
    def mine(signum, frame):
        pass

    previous = signal.signal(signal.SIGTERM, mine)
    try:
        with RunFolder(tmp_path / "run", "track"):
            assert signal.getsignal(signal.SIGTERM) is mine
    finally:
        signal.signal(signal.SIGTERM, previous)
