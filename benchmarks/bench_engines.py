"""The closed loop on our RK4 plant (Pinocchio) against MuJoCo's RK4 plant: steps/s.

Run: ``python benchmarks/bench_engines.py [--quick]`` (needs the ``mujoco`` extra). Panda,
AFBDSC, 1 kHz, inertias x1.3 + 2 kg payload + d = 0.5 sin 2t (the closed-loop workload of
``bench_closed_loop.py``), simulated once on :class:`~afbdsc_nlink.UncertainPlant` and once on
:class:`~afbdsc_nlink.sim.mujoco_plant.MujocoPlant` built from the same URDF. The time is the
loop only (``result.info["wall_time_s"]``), the best of the repeats; the controller is the
same, so the difference is the plant's step.
"""

from __future__ import annotations

import sys

import numpy as np
from common import workload

import afbdsc_nlink as A

ROBOT = "panda"


def _best(plant, nominal, ref, duration: float, repeats: int) -> tuple[float, A.TrackingResult]:
    walls, res = [], None
    for _ in range(repeats):
        ctrl = A.make_controller("afbdsc", nominal)
        res = A.simulate(plant, ctrl, ref, duration)
        walls.append(res.info["wall_time_s"])
    return (res.t.size - 1) / min(walls), res


def run(quick: bool = False) -> list[dict]:
    from afbdsc_nlink.sim.mujoco_plant import MujocoPlant  # MissingExtraError without it

    duration, repeats = (0.3, 1) if quick else (5.0, 3)
    nominal, true, ref, _, _ = workload(ROBOT)
    dist = A.SineDisturbance(0.5, 2.0, n=nominal.n)
    plants = {
        "pinocchio": A.UncertainPlant(nominal, true_model=true, disturbance=dist),
        "mujoco": MujocoPlant(nominal, true, disturbance=dist),
    }
    rates, results = {}, {}
    for engine, plant in plants.items():
        rates[engine], results[engine] = _best(plant, nominal, ref, duration, repeats)
    q_pin, q_mj = results["pinocchio"].q, results["mujoco"].q
    return [{
        "robot": ROBOT, "controller": "afbdsc", "duration_s": duration, "repeats": repeats,
        "pinocchio_steps_per_s": rates["pinocchio"], "mujoco_steps_per_s": rates["mujoco"],
        "mujoco_over_pinocchio": rates["mujoco"] / rates["pinocchio"],
        # The same arm; d held over the step in MuJoCo, and the chattering of sgn(s).
        "max_abs_q_diff": float(np.max(np.abs(q_mj - q_pin))),
    }]  # fmt: skip


def table(rows: list[dict]) -> str:
    lines = [
        f"{'robot':>9} {'pinocchio steps/s':>18} {'mujoco steps/s':>15} {'ratio':>6} "
        f"{'max|Δq| [rad]':>14}"
    ]
    for r in rows:
        lines.append(
            f"{r['robot']:>9} {r['pinocchio_steps_per_s']:18.0f} {r['mujoco_steps_per_s']:15.0f} "
            f"{r['mujoco_over_pinocchio']:6.2f} {r['max_abs_q_diff']:14.1e}"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    print(table(run("--quick" in sys.argv)))
