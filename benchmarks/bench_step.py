"""Controller step latency against Pinocchio's own crba + nonLinearEffects, n = 2 .. 30.

Run: ``python benchmarks/bench_step.py [--quick]``. Each row is measured in the same run as
its Pinocchio baseline (same model, same configurations), so the ratio is robust to the load
of the machine; times are medians of repeated blocks of calls.
"""

from __future__ import annotations

import sys

import numpy as np
import pinocchio as pin
from common import median_call_us, robot
from plain import PlainAFBDSC

import afbdsc_nlink as A

#: (label, robot, structure); n = 2 appears twice: per_joint (the scaling study compares like
#: with like) and the paper's coupled 625-rule networks.
CASES = (
    ("chain2", "chain2", "per_joint"),
    ("two_link (coupled)", "two_link", "coupled"),
    ("ur5", "ur5", "per_joint"),
    ("panda", "panda", "per_joint"),
    ("chain15", "chain15", "per_joint"),
    ("chain30", "chain30", "per_joint"),
)


def measure(label: str, name: str, structure: str, calls: int, repeats: int) -> dict:
    """One row: our step, the plain step and crba + nonLinearEffects on the same states."""
    rng = np.random.default_rng(5)
    rob = robot(name)
    n = rob.n
    model, data = rob.model, rob.model.createData()
    ref = A.default_reference(rob)
    samples = [ref(0.001 * i) for i in range(64)]
    qs = [s.q + rng.normal(0, 0.01, n) for s in samples]
    dqs = [s.dq + rng.normal(0, 0.01, n) for s in samples]
    ctrl = A.AFBDSC(rob, settings=A.AfbdscSettings(structure=structure))
    ctrl.reset()
    plain = PlainAFBDSC(rob, structure)

    def ours(i: int) -> None:
        j = i & 63
        ctrl.step(0.001 * i, qs[j], dqs[j], samples[j])

    def naive(i: int) -> None:
        j = i & 63
        plain.step(0.001 * i, qs[j], dqs[j], samples[j])

    def pin_dyn(i: int) -> None:
        j = i & 63
        pin.crba(model, data, qs[j])
        pin.nonLinearEffects(model, data, qs[j], dqs[j])

    ours(0), naive(0), pin_dyn(0)
    t_pin = median_call_us(pin_dyn, calls, repeats)
    t_ours = median_call_us(ours, calls, repeats)
    t_plain = median_call_us(naive, max(calls // 4, 50), repeats)
    t_pin = min(t_pin, median_call_us(pin_dyn, calls, repeats))  # before and after ours
    return {
        "case": label, "n": n, "structure": structure, "rules": ctrl.phi1.rules,
        "step_us": t_ours, "crba_nle_us": t_pin, "step_over_crba_nle": t_ours / t_pin,
        "plain_step_us": t_plain, "plain_over_ours": t_plain / t_ours,
    }  # fmt: skip


def run(quick: bool = False) -> list[dict]:
    calls, repeats = (200, 3) if quick else (2000, 15)
    cases = CASES[:2] + CASES[3:4] if quick else CASES
    return [measure(label, name, structure, calls, repeats) for label, name, structure in cases]


def table(rows: list[dict]) -> str:
    lines = [
        f"{'case':>20} {'n':>3} {'rules':>6} {'step [µs]':>10} {'crba+nle [µs]':>14} "
        f"{'ratio':>6} {'plain [µs]':>11} {'plain/ours':>10}"
    ]
    for r in rows:
        lines.append(
            f"{r['case']:>20} {r['n']:>3} {r['rules']:>6} {r['step_us']:10.1f} "
            f"{r['crba_nle_us']:14.2f} {r['step_over_crba_nle']:6.1f} {r['plain_step_us']:11.1f} "
            f"{r['plain_over_ours']:10.1f}"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    print(table(run("--quick" in sys.argv)))
