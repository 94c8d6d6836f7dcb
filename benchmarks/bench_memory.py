"""Memory of a long run: Panda at 1 kHz, logging every k-th sample; peak RSS in a subprocess.

Run: ``python benchmarks/bench_memory.py [--quick]`` (600 s simulated, or 6 s with --quick).
Each run is a fresh interpreter, so its peak resident memory above the baseline measured just
before the loop is the run's own (the logged arrays are preallocated at their final size).
"""

from __future__ import annotations

import json
import resource
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _child(duration: float, log_every: int) -> None:
    sys.path.insert(0, str(HERE))
    from common import simulate_ours

    simulate_ours("panda", 0.01)  # warm up: imports, robot, first allocations
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    res = simulate_ours("panda", duration, log_every=log_every)
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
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
    for log_every in (1, 100) if quick else (10,):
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
