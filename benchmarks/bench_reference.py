"""A user's plain function q_d(t) against a SineReference of the same motion (closed loop).

Run: ``python benchmarks/bench_reference.py [--quick]``. Panda, AFBDSC, 1 kHz, RK4, inertias
x1.3 + 2 kg payload + d = 0.5 sin 2t (the closed-loop workload); the reference is the default
sine per joint, given once as a ``SineReference`` and once as a numpy function of ``t`` whose
derivatives the library takes by central differences. Both runs track the same motion.
"""

from __future__ import annotations

import statistics
import sys

import numpy as np
from common import workload

import afbdsc_nlink as A

ROBOT = "panda"


def _rate(plant, ref, nominal, duration: float, repeats: int) -> float:
    walls, res = [], None
    for _ in range(repeats):
        ctrl = A.make_controller("afbdsc", nominal)
        res = A.simulate(plant, ctrl, ref, duration)
        walls.append(res.info["wall_time_s"])
    return (res.t.size - 1) / statistics.median(walls)


def run(quick: bool = False) -> list[dict]:
    duration, repeats = (0.3, 1) if quick else (3.0, 5)
    nominal, true, sine, _, _ = workload(ROBOT)
    plant = A.UncertainPlant(nominal, true_model=true, disturbance=A.SineDisturbance(0.5, 2.0, n=7))
    a, w, ph, c = sine.amplitude, sine.frequency, sine.phase, sine.offset

    def q_d(t):
        return c + a * np.sin(w * np.asarray(t)[..., None] + ph)

    plain = A.CallableReference(q_d, n=nominal.n)
    rows = []
    rate_sine = _rate(plant, sine, nominal, duration, repeats)
    rate_fn = _rate(plant, plain, nominal, duration, repeats)
    rows.append({
        "robot": ROBOT, "duration_s": duration, "sine_steps_per_s": rate_sine,
        "callable_steps_per_s": rate_fn, "callable_over_sine": rate_fn / rate_sine,
    })  # fmt: skip
    return rows


def table(rows: list[dict]) -> str:
    lines = [f"{'robot':>9} {'SineReference steps/s':>22} {'q_d(t) steps/s':>15} {'ratio':>6}"]
    for r in rows:
        lines.append(
            f"{r['robot']:>9} {r['sine_steps_per_s']:22.0f} {r['callable_steps_per_s']:15.0f} "
            f"{r['callable_over_sine']:6.2f}"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    print(table(run("--quick" in sys.argv)))
