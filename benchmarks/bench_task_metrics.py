"""The cost of a study's task-space columns: a batch with and without them.

Run: ``python benchmarks/bench_task_metrics.py``. Eight UR5 runs of 3 s (1 kHz, ``afbdsc``,
inertias ×1 to ×1.35) track a 5 cm line of the tool; the batch is timed with the task metrics
accumulated in the loop (:class:`~afbdsc_nlink.results.task_metrics.TaskMetricsStream`) and
with the same joint reference not seen as a task reference (no task columns). Best of three.
"""

from __future__ import annotations

import time
import warnings

import afbdsc_nlink as A
from afbdsc_nlink.sim.uncertainty import PlantDraw
from afbdsc_nlink.study import batches

RUNS, DURATION, REPEATS = 8, 3.0, 3


class _NotTask:
    """A class nothing is an instance of: the batch then adds no task metrics."""


def main() -> None:
    warnings.simplefilter("ignore")
    ur5 = A.load_robot("ur5")
    p0 = A.frame_position(ur5)
    line = A.task_reference(ur5, A.TaskPath.line(p0, p0 + [0.0, 0.05, 0.0], 0.1))
    draws = [PlantDraw(inertia_scale=1 + 0.05 * i) for i in range(RUNS)]
    task_class = batches.TaskReference
    best = {}
    try:
        for label, cls in (("with task metrics", task_class), ("without", _NotTask)):
            batches.TaskReference = cls  # type: ignore[misc]
            times = []
            for _ in range(REPEATS):
                ctrl = A.make_controller("afbdsc", ur5)
                start = time.perf_counter()
                batches.simulate_draws(ur5, ctrl, line, DURATION, draws)
                times.append(time.perf_counter() - start)
            best[label] = min(times)
    finally:
        batches.TaskReference = task_class  # type: ignore[misc]
    window = RUNS * round((DURATION - 1.0) * 1e3)  # forward kinematics evaluated
    extra = best["with task metrics"] - best["without"]
    for label, value in best.items():
        print(f"{label:>18}: {value:.3f} s")
    print(f"forward kinematics: {1e6 * extra / window:.1f} µs per run and sample in the window")


if __name__ == "__main__":
    main()
