"""Wall time of two source trees, old and new, interleaved in alternating fresh processes.

Run: ``python benchmarks/ab.py OLD_SRC NEW_SRC [--rounds 3] [--case NAME ...]``, each
``*_SRC`` a folder holding the ``afbdsc_nlink`` package (e.g. ``git archive`` of a commit
unpacked, then its ``src/``). Every round runs each case once per tree, old then new, each in
a fresh Python with that tree first on ``sys.path``; a process times the best of
:data:`REPEATS` runs after a warm-up. The table gives each side's median over the rounds in
µs per run-step and new ÷ old. On a shared machine the load moves both sides alike within a
round; read the ratio, not the absolute numbers.

Cases: ``panda``, ``ur5``, ``chain30`` (one run each: inertias x1.3, ``d = 0.5 sin 2t``),
``panda_payload`` (one Panda run with inertias x1.3, a 2 kg payload and ``d = 0.5 sin 2t``),
``two_link`` (the paper's preset, coupled networks), ``panda_mujoco`` (Panda on MuJoCo),
``batch128`` and ``batch128_payload`` (128 Panda runs, inertia 0.8-1.5, d 0-1, with payloads
0-3 kg in the second), ``panda_signals`` (``panda`` with ``Sensing.franka()`` and
``Actuation.franka()``).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

#: Timed runs per process (the best is kept), after one warm-up.
REPEATS = 3
#: Seconds simulated: one run, a batch.
ONE_RUN_S, BATCH_S = 1.0, 0.1
CASES = (
    "panda", "panda_payload", "ur5", "chain30", "two_link", "panda_mujoco", "batch128",
    "batch128_payload", "panda_signals",
)  # fmt: skip


def _inside(case: str) -> float:
    """µs per run-step of ``case`` with the ``afbdsc_nlink`` first on ``sys.path``."""
    import warnings

    import afbdsc_nlink as A

    warnings.simplefilter("ignore")
    if case.startswith("batch"):
        from afbdsc_nlink.study.batches import simulate_draws

        robot = A.load_robot("panda")
        ref = A.default_reference(robot)
        spec = {"inertia_scale": (0.8, 1.5), "disturbance": (0.0, 1.0)}
        if case.endswith("payload"):
            spec["payload"] = (0.0, 3.0)
        draws = A.Uncertainty(**spec).draws(128, 0)

        def run(duration: float) -> None:
            ctrl = A.make_controller("afbdsc", robot)
            simulate_draws(robot, ctrl, ref, duration, draws, t_settle=0.0)

        duration, runs = BATCH_S, 128
    else:
        if case == "two_link":
            robot = A.load_robot("two_link")
            extra: dict = {"model_error": 0.2, "disturbance": 0.5}
        else:
            name = case.removesuffix("_mujoco").removesuffix("_payload").removesuffix("_signals")
            robot = A.load_chain(30) if name == "chain30" else A.load_robot(name)
            extra = {"model_error": 0.3, "disturbance": 0.5}
            if case.endswith("_mujoco"):
                extra = {"model_error": 0.3, "engine": "mujoco"}
            if case.endswith("_payload"):  # a true model of its own: the payload arm's path
                extra = {"uncertainty": A.Uncertainty(inertia_scale=1.3, payload=2.0,
                                                      disturbance=0.5)}  # fmt: skip
            if case.endswith("_signals"):
                extra.update(sensing=A.Sensing.franka(), actuation=A.Actuation.franka())
        ref = A.default_reference(robot) if case != "two_link" else None

        def run(duration: float) -> None:
            A.track(robot, ref, duration, t_settle=0.0, **extra)

        duration, runs = ONE_RUN_S, 1
    run(0.02)  # warm-up
    best = float("inf")
    for _ in range(REPEATS):
        started = time.perf_counter()
        run(duration)
        best = min(best, time.perf_counter() - started)
    return best / (runs * round(duration / 1e-3)) * 1e6


def _one(src: str, case: str) -> float:
    env = dict(os.environ, PYTHONPATH=src + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = subprocess.run(
        [sys.executable, __file__, "--inside", case],
        env=env, check=True, capture_output=True, text=True,
    )  # fmt: skip
    return float(out.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", nargs="?")
    parser.add_argument("new", nargs="?")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--case", action="append", choices=CASES)
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--inside", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.inside:
        print(_inside(args.inside))
        return 0
    if not (args.old and args.new):
        parser.error("give OLD_SRC and NEW_SRC")
    cases = tuple(args.case or CASES)
    times: dict[str, dict[str, list[float]]] = {c: {"old": [], "new": []} for c in cases}
    for _ in range(args.rounds):
        for case in cases:
            times[case]["old"].append(_one(args.old, case))
            times[case]["new"].append(_one(args.new, case))
    rows = []
    for case in cases:
        old = statistics.median(times[case]["old"])
        new = statistics.median(times[case]["new"])
        rows.append({"case": case, "old_us": old, "new_us": new, "new_over_old": new / old,
                     "rounds": times[case]})  # fmt: skip
    if args.json:
        print(json.dumps(rows, indent=1))
    else:
        print("| case | old [µs/run-step] | new [µs/run-step] | new ÷ old |\n|---|---|---|---|")
        for r in rows:
            print(f"| {r['case']} | {r['old_us']:.2f} | {r['new_us']:.2f} | "
                  f"{r['new_over_old']:.3f} |")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
