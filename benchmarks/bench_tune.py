"""A short tune's speed against the same runs as plain sweeps, measured in the same run.

Run: ``python benchmarks/bench_tune.py [--quick]`` (needs the ``tune`` extra). Panda,
AFBDSC, 1 kHz, torque clipped at the URDF's effort, the plants of
``Uncertainty(inertia_scale=(0.7, 1.3), payload=(0, 1), disturbance=(0, 1))``. Rows:

* ``sweeps``: the baseline, ``trials`` sweeps of ``runs`` plants with the paper's gains, one
  after the other, in this process;
* ``tune``: ``tune(trials=..., runs=..., prune=False)`` in this process (the same runs, plus
  Optuna's sampling, storage and the trials' bookkeeping).

``tune_over_sweeps`` is the tune's wall time over the baseline's: Optuna's overhead per trial.
A 100-trial, 64-plant, 5-s tune of Panda is about ``100 x`` one trial's wall time without
pruning (see docs/design.md for the measured numbers).
"""

from __future__ import annotations

import sys
import time

import afbdsc_nlink as A

ROBOT = "panda"
UNCERTAINTY = {"inertia_scale": (0.7, 1.3), "payload": (0.0, 1.0), "disturbance": (0.0, 1.0)}


def run(quick: bool = False) -> list[dict]:
    from afbdsc_nlink.tuning import tune

    trials, runs, duration = (2, 2, 0.1) if quick else (3, 8, 1.0)
    t_settle = min(0.5, duration / 2)
    uncertainty = A.Uncertainty(**UNCERTAINTY)
    started = time.perf_counter()
    for _ in range(trials):
        A.sweep(ROBOT, None, duration, runs=runs, seed=0, controllers=("afbdsc",),
                uncertainty=uncertainty, torque_limit="urdf", workers=1, progress=False,
                t_settle=t_settle)  # fmt: skip
    baseline = time.perf_counter() - started
    started = time.perf_counter()
    tune(ROBOT, None, duration, uncertainty=uncertainty, runs=runs, trials=trials, workers=1,
         torque_limit="urdf", prune=False, progress=False, t_settle=t_settle)  # fmt: skip
    wall = time.perf_counter() - started
    steps = trials * runs * round(duration / 1e-3)
    return [
        {"case": f"sweeps {trials} x {runs} plants", "trials": trials, "runs": runs,
         "wall_s": baseline, "run_steps_per_s": steps / baseline, "tune_over_sweeps": 1.0},
        {"case": f"tune {trials} x {runs} plants", "trials": trials, "runs": runs,
         "wall_s": wall, "run_steps_per_s": steps / wall, "tune_over_sweeps": wall / baseline},
    ]  # fmt: skip


def table(rows: list[dict]) -> str:
    lines = [f"{'case':>26} {'wall [s]':>9} {'run-steps/s':>12} {'÷ sweeps':>9}"]
    for r in rows:
        lines.append(
            f"{r['case']:>26} {r['wall_s']:9.2f} {r['run_steps_per_s']:12.0f} "
            f"{r['tune_over_sweeps']:9.2f}"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    print(table(run("--quick" in sys.argv)))
