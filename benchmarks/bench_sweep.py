"""A robustness study's speed: run-steps/s of sweep() against the same runs one by one.

Run: ``python benchmarks/bench_sweep.py [--quick]`` (needs the ``sweep`` extra). Panda,
AFBDSC, 1 kHz, RK4, the plants of ``Uncertainty(inertia_scale=(0.8, 1.5), payload=(0, 3),
disturbance=(0, 1))``. Rows:

* ``study``: a 256-run study on this machine's worker processes (one per core), the whole
  call timed (process start included), and the same without payloads;
* ``batch B``: one batch of B runs in this process (how the batched loop scales with B);
* ``one by one``: some of the same runs with ``track()``, one after the other here;
* ``dask w``: the study on a ``distributed.LocalCluster`` of w worker processes (the
  cluster's start is not timed).

A run-step is one control period of one run (the controller and four RK4 stages).
"""

from __future__ import annotations

import sys
import time
import warnings

import afbdsc_nlink as A
from afbdsc_nlink.study.batches import simulate_draws

ROBOT = "panda"
UNCERTAINTY = {"inertia_scale": (0.8, 1.5), "payload": (0.0, 3.0), "disturbance": (0.0, 1.0)}


def _study(runs: int, duration: float, uncertainty: dict, **kwargs) -> tuple[float, float]:
    started = time.perf_counter()
    with warnings.catch_warnings():  # some sampled plants ask more than Panda's 87 N·m
        warnings.simplefilter("ignore", A.TorqueLimitWarning)
        A.sweep(ROBOT, None, duration, runs=runs, seed=0, controllers=("afbdsc",),
                uncertainty=A.Uncertainty(**uncertainty), progress=False,
                t_settle=min(1.0, duration / 2), **kwargs)  # fmt: skip
    wall = time.perf_counter() - started
    return runs * round(duration / 1e-3) / wall, wall


def run(quick: bool = False) -> list[dict]:
    runs, duration, single, sizes = (8, 0.05, 2, (4, 8)) if quick else (256, 2.0, 8, (16, 64, 256))
    steps = round(duration / 1e-3)
    rows: list[dict] = []
    rate, wall = _study(runs, duration, UNCERTAINTY)
    rows.append({"case": f"study {runs} runs", "runs": runs, "run_steps_per_s": rate,
                 "wall_s": wall})  # fmt: skip
    free = {k: v for k, v in UNCERTAINTY.items() if k != "payload"}
    rate, wall = _study(runs, duration, free)
    rows.append({"case": f"study {runs} runs, no payload", "runs": runs,
                 "run_steps_per_s": rate, "wall_s": wall})  # fmt: skip

    robot = A.load_robot(ROBOT)
    ref = A.default_reference(robot)
    draws = A.Uncertainty(**UNCERTAINTY).draws(max(sizes), 0)
    for size in sizes:
        ctrl = A.make_controller("afbdsc", robot)
        started = time.perf_counter()
        simulate_draws(robot, ctrl, ref, duration, draws[:size])
        wall = time.perf_counter() - started
        rows.append({"case": f"batch {size}, 1 process", "runs": size,
                     "run_steps_per_s": size * steps / wall, "wall_s": wall})  # fmt: skip

    started = time.perf_counter()
    for draw in draws[:single]:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", A.TorqueLimitWarning)
            A.track(robot, ref, duration, uncertainty=A.Uncertainty(**vars(draw)))
    wall = time.perf_counter() - started
    rows.append({"case": "one by one, track()", "runs": single,
                 "run_steps_per_s": single * steps / wall, "wall_s": wall})  # fmt: skip

    from distributed import Client, LocalCluster

    for workers in (1, 2):
        with (
            LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                         dashboard_address=None, host="127.0.0.1") as cluster,
            Client(cluster) as client,
        ):  # fmt: skip
            rate, wall = _study(runs, duration, UNCERTAINTY, executor=client)
        rows.append({"case": f"dask {workers} worker(s)", "runs": runs,
                     "run_steps_per_s": rate, "wall_s": wall})  # fmt: skip
    one = rows[len(sizes) + 2]["run_steps_per_s"]
    for row in rows:
        row["over_one_by_one"] = row["run_steps_per_s"] / one
    return rows


def table(rows: list[dict]) -> str:
    lines = [f"{'case':>30} {'runs':>5} {'run-steps/s':>12} {'wall [s]':>9} {'÷ one by one':>13}"]
    for r in rows:
        lines.append(
            f"{r['case']:>30} {r['runs']:5d} {r['run_steps_per_s']:12.0f} {r['wall_s']:9.2f} "
            f"{r['over_one_by_one']:13.2f}"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    print(table(run("--quick" in sys.argv)))
