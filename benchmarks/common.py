"""Shared pieces of the benchmarks: the robots of the study and a median-of-repeats timer."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import numpy as np

import afbdsc_nlink as A


def median_call_us(fn: Callable[[int], object], calls: int, repeats: int) -> float:
    """Median over ``repeats`` blocks of the mean time of one call [µs]; ``fn(i)`` is call i."""
    blocks = []
    for _ in range(repeats):
        start = time.perf_counter()
        for i in range(calls):
            fn(i)
        blocks.append((time.perf_counter() - start) / calls * 1e6)
    return statistics.median(blocks)


def robot(name: str) -> A.Robot:
    """``two_link``, ``ur5``, ``panda`` or ``chain<n>`` (the generated n-link chain)."""
    if name.startswith("chain"):
        return A.load_chain(int(name[5:]))
    return A.load_robot(name)


def workload(name: str):
    """(nominal, true model, reference, q0, dq0) of the closed-loop benchmarks.

    The two-link arm runs the paper's preset (every inertia x1.2, q(0) = q̇(0) = 0); the
    other arms the showcase's (inertias x1.3 and a 2 kg payload at the flange). All carry
    the paper's d = 0.5 sin 2t on every joint.
    """
    nominal = robot(name)
    if name == "two_link":
        ref = A.SineReference([0.3, 0.5], 1.0)
        return nominal, nominal.perturbed(1.2), ref, np.zeros(2), np.zeros(2)
    true = nominal.perturbed(1.3, A.Payload(2.0))
    return nominal, true, A.default_reference(nominal), None, None


def prepare(name: str, controller: str = "afbdsc") -> Callable[..., A.TrackingResult]:
    """Build a closed loop; the returned ``run(duration, log_every=1)`` only simulates it."""
    nominal, true, ref, q0, dq0 = workload(name)
    dist = A.SineDisturbance(0.5, 2.0, n=nominal.n)
    plant = A.UncertainPlant(nominal, true_model=true, disturbance=dist)
    ctrl = A.make_controller(controller, nominal)

    def run(duration: float, log_every: int = 1) -> A.TrackingResult:
        return A.simulate(plant, ctrl, ref, duration, q0=q0, dq0=dq0, log_every=log_every)

    return run


def simulate_ours(name: str, duration: float, controller: str = "afbdsc", log_every: int = 1):
    """One closed loop through the library; returns the TrackingResult (wall time in info)."""
    return prepare(name, controller)(duration, log_every)
