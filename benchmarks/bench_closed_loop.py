"""Closed-loop simulation speed (steps/s, real-time factor) against the plain implementation.

Run: ``python benchmarks/bench_closed_loop.py [--quick]``. The workload is the AFBDSC at 1 kHz
on an uncertain plant (RK4, torque held, d = 0.5 sin 2t): the paper's two-link preset, and
UR5 and Panda with inertias x1.3 and a 2 kg payload. Our time is the loop only
(``result.info["wall_time_s"]``); the plain implementation runs the same loop in the same run.
"""

from __future__ import annotations

import statistics
import sys

import numpy as np
from common import simulate_ours, workload
from plain import closed_loop

ROBOTS = ("two_link", "ur5", "panda")


def run(quick: bool = False) -> list[dict]:
    duration, plain_duration, repeats = (0.3, 0.1, 1) if quick else (5.0, 1.0, 5)
    rows = []
    for name in ROBOTS:
        walls, res = [], None
        for _ in range(repeats):
            res = simulate_ours(name, duration)
            walls.append(res.info["wall_time_s"])
        wall = statistics.median(walls)
        steps = res.t.size - 1
        nominal, true, ref, q0, dq0 = workload(name)
        structure = "coupled" if nominal.n <= 2 else "per_joint"
        plain_walls = []
        for _ in range(max(1, repeats // 2)):
            pw, pt, pq, _ = closed_loop(nominal, true, ref, plain_duration, structure, 0.5, q0, dq0)
            plain_walls.append(pw)
        plain_steps = pt.size - 1
        plain_rate = plain_steps / statistics.median(plain_walls)
        k = pq.shape[0]
        rows.append({
            "robot": name, "n": nominal.n, "structure": structure, "duration_s": duration,
            "steps_per_s": steps / wall, "real_time_factor": duration / wall,
            "plain_steps_per_s": plain_rate, "plain_over_ours": (steps / wall) / plain_rate,
            # Same workload: both trajectories agree (up to the chattering of sgn(s)).
            "plain_max_abs_q_diff": float(np.max(np.abs(pq - res.q[:k]))),
        })  # fmt: skip
    return rows


def table(rows: list[dict]) -> str:
    lines = [
        f"{'robot':>9} {'n':>3} {'structure':>10} {'steps/s':>9} {'× real time':>11} "
        f"{'plain steps/s':>14} {'ours/plain':>10} {'max|Δq| [rad]':>14}"
    ]
    for r in rows:
        lines.append(
            f"{r['robot']:>9} {r['n']:>3} {r['structure']:>10} {r['steps_per_s']:9.0f} "
            f"{r['real_time_factor']:11.1f} {r['plain_steps_per_s']:14.0f} "
            f"{r['plain_over_ours']:10.1f} {r['plain_max_abs_q_diff']:14.1e}"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    print(table(run("--quick" in sys.argv)))
