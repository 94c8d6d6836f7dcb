"""``track --certify`` refuses what it cannot certify before any run, so no work is lost."""

import subprocess
import sys

#: Seconds the command may take on a loaded machine (a deadline, never a duration).
DEADLINE_S = 300.0


def test_certify_with_the_filter_bypass_is_refused_before_any_run(tmp_path):
    out = tmp_path / "run"
    argv = [sys.executable, "-m", "afbdsc_nlink", "track", "--robot", "two_link",
            "--duration", "600", "--certify", "--anti-windup", "bypass",
            "--torque-limit", "urdf", "--out", str(out)]  # fmt: skip
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=DEADLINE_S)
    assert proc.returncode == 2, proc.stderr
    assert "--anti-windup bypass replaces" in proc.stderr and "Traceback" not in proc.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []  # nothing was run or written
