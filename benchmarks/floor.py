"""The 256-run Panda study with payloads against the floor of its Pinocchio calls, one process.

Run: ``python benchmarks/floor.py [--quick] [--rounds 2]`` (needs the ``sweep`` extra). The
floor is what a run-step cannot do without: one RNEA (the controller's ``M0 q̈ + h0``) and
four ABA (RK4's stages), each on ``B = 256`` states at once through Pinocchio's batched
``pin.rneaInParallel`` / ``pin.abaInParallel`` on a ``pin.ModelPool`` of the nominal Panda.
Measured on one thread, it is the floor of one core; the floor of the machine is that times
its cores (what a study's worker processes, one per core, could at best do together). The
same calls with OpenMP threads on every core, in this one process, are measured beside it
(a study parallelises over processes instead). The study is
``sweep("panda", ...)`` of 256 runs of 2 s (1 kHz, AFBDSC, inertia 0.8-1.5, payload 0-3 kg,
d 0-1, seed 0), its default executor (worker processes, one per core), the whole call timed.
Each round times the floor, then the study, then the floor again, so a load that changes
during the session moves both; the table gives each round and the ratio study ÷ floor
(the one-core floor of a round: the mean of its two measurements, times the cores).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
import warnings

import numpy as np
import pinocchio as pin

import afbdsc_nlink as A

#: The study's runs, their duration [s] and the uncertainty of their plants.
RUNS, DURATION = 256, 2.0
UNCERTAINTY = {"inertia_scale": (0.8, 1.5), "payload": (0.0, 3.0), "disturbance": (0.0, 1.0)}
#: Run-steps of the floor per measurement: B states x this many steps.
FLOOR_STEPS = 400


def floor_rate(threads: int, states: int = RUNS, steps: int = FLOOR_STEPS) -> float:
    """Run-steps/s of 1 RNEA + 4 ABA per run-step on ``states`` Panda states at once."""
    robot = A.load_robot("panda")
    model = robot.model
    pool = pin.ModelPool(model, threads)
    rng = np.random.default_rng(0)
    q = np.asfortranarray(rng.uniform(-1.0, 1.0, (model.nq, states)))
    dq = np.asfortranarray(rng.uniform(-1.0, 1.0, (model.nv, states)))
    tau = np.asfortranarray(rng.uniform(-10.0, 10.0, (model.nv, states)))
    out = np.empty((model.nv, states), order="F")
    for _ in range(5):  # warm-up: the pool's Data, the OpenMP team
        pin.abaInParallel(threads, pool, q, dq, tau, out)
    started = time.perf_counter()
    for _ in range(steps):
        pin.rneaInParallel(threads, pool, q, dq, tau, out)
        for _ in range(4):
            pin.abaInParallel(threads, pool, q, dq, tau, out)
    return states * steps / (time.perf_counter() - started)


def study_rate(runs: int = RUNS, duration: float = DURATION) -> float:
    """Run-steps/s of the study, the whole ``sweep`` call (worker processes' start included)."""
    started = time.perf_counter()
    with warnings.catch_warnings():  # some sampled plants ask more than Panda's 87 N·m
        warnings.simplefilter("ignore", A.TorqueLimitWarning)
        A.sweep("panda", None, duration, runs=runs, seed=0, controllers=("afbdsc",),
                uncertainty=A.Uncertainty(**UNCERTAINTY), progress=False,
                t_settle=min(1.0, duration / 2))  # fmt: skip
    return runs * round(duration / 1e-3) / (time.perf_counter() - started)


def run(rounds: int = 2, quick: bool = False) -> list[dict]:
    """Each round: the floor on every core and on one, the study, the floors again."""
    cores = os.cpu_count() or 1
    runs, duration = (16, 0.1) if quick else (RUNS, DURATION)
    rows = []
    for r in range(rounds):
        before = floor_rate(cores), floor_rate(1)
        study = study_rate(runs, duration)
        after = floor_rate(cores), floor_rate(1)
        every = statistics.mean((before[0], after[0]))
        one = statistics.mean((before[1], after[1]))
        rows.append({
            "round": r, "cores": cores, "study_run_steps_per_s": study,
            "floor_every_core": every, "floor_one_core": one,
            "floor_one_core_spread": (min(before[1], after[1]), max(before[1], after[1])),
            "floor": cores * one, "study_over_floor": study / (cores * one),
            "load": os.getloadavg(),
        })  # fmt: skip
    return rows


def table(rows: list[dict]) -> str:
    """The rounds as a Markdown table."""
    lines = [
        "| round | load (1, 5, 15 min) | study [run-steps/s] | floor, one core | "
        "floor, cores × one core | OpenMP on every core | study ÷ floor |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        load = ", ".join(f"{v:.1f}" for v in r["load"])
        lo, hi = r["floor_one_core_spread"]
        lines.append(
            f"| {r['round']} | {load} | {r['study_run_steps_per_s']:,.0f} | "
            f"{r['floor_one_core']:,.0f} ({lo:,.0f}-{hi:,.0f}) | {r['floor']:,.0f} | "
            f"{r['floor_every_core']:,.0f} | {r['study_over_floor']:.2f} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--quick", action="store_true", help="16 runs of 0.1 s (a smoke test)")
    args = parser.parse_args(argv)
    print(table(run(args.rounds, args.quick)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
