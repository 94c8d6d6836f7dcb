"""Memory of a long run: Panda at 1 kHz, logging every k-th sample; peak RSS in a subprocess.

Run: ``python benchmarks/bench_memory.py [--quick]`` (600 s simulated, or 6 s with --quick).
Each run is a fresh interpreter. On Linux the peak-RSS mark is reset just before the loop
(``/proc/self/clear_refs``), so "increase" is the loop's own peak above what the interpreter,
Pinocchio and the robot already hold; the logged arrays are preallocated at their final size.
"""

from __future__ import annotations

import json
import resource
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _status_kb(key: str) -> float | None:
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith(key + ":"):
                return float(line.split()[1])
    except OSError:
        pass
    return None


def _reset_peak() -> float:
    """Reset the peak-RSS mark if the OS lets us; return the baseline RSS [kB]."""
    try:
        Path("/proc/self/clear_refs").write_text("5")
    except OSError:
        pass
    rss = _status_kb("VmRSS")
    return rss if rss is not None else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


def _peak() -> float:
    hwm = _status_kb("VmHWM")
    return hwm if hwm is not None else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


def _child(duration: float, log_every: int) -> None:
    sys.path.insert(0, str(HERE))
    from common import prepare

    loop = prepare("panda")
    loop(0.01)  # warm up: first allocations of every array the loop uses
    before = _reset_peak()
    res = loop(duration, log_every=log_every)
    after = _peak()
    arrays = ("t", "q", "dq", "q_d", "dq_d", "tau", "theta_norm")
    print(json.dumps({
        "duration_s": duration, "log_every": log_every, "samples": int(res.t.size),
        "result_mb": sum(getattr(res, a).nbytes for a in arrays) / 1e6,
        "peak_rss_mb": after / 1e3, "peak_rss_increase_mb": (after - before) / 1e3,
        "steps_per_s": (res.t[-1] / 1e-3) / res.info["wall_time_s"],
    }))  # fmt: skip


def run(quick: bool = False) -> list[dict]:
    duration = 6.0 if quick else 600.0
    rows = []
    for log_every in (1, 100) if quick else (1, 10):
        out = subprocess.run(
            [sys.executable, __file__, "--child", str(duration), str(log_every)],
            capture_output=True, text=True, check=True,
        )  # fmt: skip
        rows.append(json.loads(out.stdout.strip().splitlines()[-1]))
    return rows


def table(rows: list[dict]) -> str:
    lines = [
        f"{'simulated':>10} {'log_every':>9} {'samples':>9} {'result [MB]':>11} "
        f"{'peak RSS [MB]':>13} {'increase [MB]':>13} {'steps/s':>8}"
    ]
    for r in rows:
        lines.append(
            f"{r['duration_s']:9.0f}s {r['log_every']:9d} {r['samples']:9d} "
            f"{r['result_mb']:11.1f} {r['peak_rss_mb']:13.1f} {r['peak_rss_increase_mb']:13.1f} "
            f"{r['steps_per_s']:8.0f}"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    if "--child" in sys.argv:
        i = sys.argv.index("--child")
        _child(float(sys.argv[i + 1]), int(sys.argv[i + 2]))
    else:
        print(table(run("--quick" in sys.argv)))
