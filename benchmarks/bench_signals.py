"""What sensing and actuation cost: one run and a batch, perfect against Franka's signals.

Run: ``python benchmarks/bench_signals.py [--quick]``. Panda, computed torque (the cheapest
controller, so the signals' share is the largest), 3 s at 1 kHz, the nominal plant; once with
perfect signals and once with ``Sensing.franka(q_noise=1e-5, dq_noise=1e-3, loss=0.01)`` and
``Actuation.franka(drop=0.01)``: ``simulate`` of one run and ``run_batch`` of 32 plants. The
loop's wall time for the run (``result.info["wall_time_s"]``), the batch's whole call; the
best of ``repeats``.
"""

from __future__ import annotations

import sys
import time
import warnings

import afbdsc_nlink as A
from afbdsc_nlink.control.spec import ControllerSpec
from afbdsc_nlink.sim.actuation import Actuation
from afbdsc_nlink.sim.plant import engine_plants
from afbdsc_nlink.sim.sensing import Sensing
from afbdsc_nlink.sim.simulate import simulate
from afbdsc_nlink.sim.uncertainty import PlantDraw
from afbdsc_nlink.study.batches import BatchTask, run_batch

SIGNALS = {
    "perfect": (None, None),
    "franka + noise": (
        Sensing.franka(q_noise=1e-5, dq_noise=1e-3, loss=0.01),
        Actuation.franka(drop=0.01),
    ),
}


def run(quick: bool = False) -> list[dict]:
    duration, repeats, plants = (0.3, 1, 4) if quick else (3.0, 3, 32)
    robot = A.load_robot("panda")
    ref = A.default_reference(robot)
    spec = ControllerSpec("computed_torque")
    draws = tuple(A.Uncertainty(inertia_scale=(1.0, 1.5)).draws(plants, 0))
    rows = []
    for label, (sensing, actuation) in SIGNALS.items():
        one, many = [], []
        for _ in range(repeats):
            plant = engine_plants("pinocchio")(robot, [PlantDraw()])
            res = simulate(plant, spec.build(robot, 1e-3), ref, duration, sensing=sensing,
                           actuation=actuation)  # fmt: skip
            one.append(res.info["wall_time_s"])
            task = BatchTask(
                batch=0, robot=robot, reference=ref, controller=spec, dt=1e-3,
                duration=duration, t_settle=min(1.0, duration / 2), runs=tuple(range(plants)),
                draws=draws, sensing=sensing, actuation=actuation,
            )  # fmt: skip
            started = time.perf_counter()
            run_batch(task)
            many.append(time.perf_counter() - started)
        samples = round(duration / 1e-3) + 1
        rows.append({
            "signals": label, "run_s": min(one), "run_us_per_sample": 1e6 * min(one) / samples,
            "batch_s": min(many), "batch_us_per_run_sample": 1e6 * min(many) / samples / plants,
        })  # fmt: skip
    return rows


def table(rows: list[dict]) -> str:
    lines = [f"{'signals':>15} {'run [s]':>8} {'µs/sample':>10} {'batch [s]':>10} "
             f"{'µs/run·sample':>14}"]  # fmt: skip
    for r in rows:
        lines.append(
            f"{r['signals']:>15} {r['run_s']:8.3f} {r['run_us_per_sample']:10.1f} "
            f"{r['batch_s']:10.3f} {r['batch_us_per_run_sample']:14.1f}"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", A.TorqueLimitWarning)
        print(table(run("--quick" in sys.argv)))
