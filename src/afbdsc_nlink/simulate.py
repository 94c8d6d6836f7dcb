"""Closed-loop simulation: a discrete controller on a continuous plant.

At every control sample ``k`` (``t_k = k·dt``) the controller sees ``(q_k, q̇_k)`` and the
reference, and returns ``τ_k``; the torque is held over the period while the plant advances by
``substeps`` classic RK4 steps of ``dt/substeps`` (SPEC section 3: one step per period).
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from .controllers import Controller
from .errors import DivergenceError, InvalidInputError
from .plant import UncertainPlant
from .reference import Reference
from .result import TrackingResult

__all__ = ["plant_substeps", "simulate"]

#: Relative tolerance when checking that the plant step divides the control period.
_RATIO_TOL = 1e-9


def plant_substeps(control_dt: float, plant_dt: float | None) -> int:
    """Number of plant RK4 steps per control period; refuses a ratio that is not whole."""
    if plant_dt is None:
        return 1
    if not (math.isfinite(plant_dt) and plant_dt > 0):
        raise InvalidInputError(f"plant_dt must be a finite number > 0 s, got {plant_dt}")
    ratio = control_dt / plant_dt
    k = round(ratio)
    if k < 1 or abs(ratio - k) > _RATIO_TOL * ratio:
        raise InvalidInputError(
            f"The plant step {plant_dt} s must divide the control period {control_dt} s a whole "
            f"number of times (ratio {ratio:.6g})"
        )
    return int(k)


def _state(
    name: str, value: Sequence[float] | np.ndarray | None, default: np.ndarray
) -> np.ndarray:
    if value is None:
        return np.array(default, dtype=float)
    arr = np.asarray(value, dtype=float)
    if arr.shape != default.shape:
        raise InvalidInputError(f"{name} must have shape {default.shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{name} must be finite, got {arr}")
    return arr.copy()


def simulate(
    plant: UncertainPlant,
    controller: Controller,
    reference: Reference,
    duration: float,
    *,
    q0: Sequence[float] | np.ndarray | None = None,
    dq0: Sequence[float] | np.ndarray | None = None,
    plant_dt: float | None = None,
    torque_limit: Sequence[float] | np.ndarray | None = None,
    log_every: int = 1,
    divergence_bound: float = 1e4,
    progress: Callable[[float], None] | None = None,
    info: dict[str, Any] | None = None,
) -> TrackingResult:
    """Run the closed loop for ``duration`` seconds and log it.

    Parameters
    ----------
    plant : UncertainPlant
        The true arm.
    controller : Controller
        Stepped once per ``controller.dt``; reset first.
    reference : Reference
        ``q_d(t)`` with derivatives.
    duration : float
        Horizon [s]; samples ``k = 0 .. round(duration/dt)`` are computed.
    q0, dq0 : (n,), optional
        Initial state; default ``q_d(0)`` and ``q̇_d(0)``.
    plant_dt : float, optional
        Plant RK4 step [s]; must divide ``dt``. Default: one step per control period.
    torque_limit : (n,), optional
        Symmetric actuator limits [N·m]; the torque is clipped and the clipping logged.
    log_every : int
        Keep every ``log_every``-th sample (the last is always kept).
    divergence_bound : float
        Largest ``|q|`` [rad] or ``|q̇|`` [rad/s] considered sane.
    progress : callable(fraction), optional
        Called about 50 times with the fraction done.
    info : dict, optional
        Merged into ``result.info``.

    Returns
    -------
    TrackingResult

    Raises
    ------
    DivergenceError
        The state became non-finite or left ``divergence_bound``; ``.result`` holds the
        samples up to the last sane one.
    """
    n = plant.n
    dt = controller.dt
    if controller.n != n:
        raise InvalidInputError(f"controller has n = {controller.n} joints, the plant has {n}")
    if reference.n != n:
        raise InvalidInputError(f"reference has n = {reference.n} joints, the plant has {n}")
    if not (isinstance(duration, int | float) and math.isfinite(duration) and duration > 0):
        raise InvalidInputError(f"duration must be a finite number > 0 s, got {duration!r}")
    if not (isinstance(log_every, int) and log_every >= 1):
        raise InvalidInputError(f"log_every must be an integer >= 1, got {log_every!r}")
    if not (math.isfinite(divergence_bound) and divergence_bound > 0):
        raise InvalidInputError(f"divergence_bound must be > 0, got {divergence_bound}")
    sub = plant_substeps(dt, plant_dt)
    h = dt / sub
    limit = None
    if torque_limit is not None:
        limit = np.asarray(torque_limit, dtype=float)
        if limit.shape == ():
            limit = np.full(n, float(limit))
        if limit.shape != (n,) or not np.all(limit > 0):
            raise InvalidInputError(
                f"torque_limit must be {n} values > 0 N·m, got {np.asarray(torque_limit)}"
            )

    steps = int(round(duration / dt))
    if steps < 1:
        raise InvalidInputError(f"duration {duration} s is shorter than one period dt = {dt} s")
    r0 = reference(0.0)
    q = _state("q0", q0, np.asarray(r0.q, dtype=float))
    dq = _state("dq0", dq0, np.asarray(r0.dq, dtype=float))

    kept = np.arange(0, steps + 1, log_every)
    if kept[-1] != steps:
        kept = np.append(kept, steps)
    size = kept.size
    T = kept * dt
    Q = np.empty((size, n))
    DQ = np.empty((size, n))
    QD = np.empty((size, n))
    DQD = np.empty((size, n))
    TAU = np.empty((size, n))
    TH = np.empty(size)
    SAT = np.zeros((size, n), dtype=bool) if limit is not None else None

    meta: dict[str, Any] = {
        "controller": controller.name,
        "dt": dt,
        "plant_dt": h,
        "duration": steps * dt,
        "log_every": log_every,
        "plant": repr(plant),
        "torque_limit": None if limit is None else limit.tolist(),
    }
    if info:
        meta.update(info)

    accel = plant.acceleration
    controller.reset()
    started = _time.perf_counter()
    every_progress = max(1, steps // 50)
    row = 0
    next_log = 0
    half = 0.5 * h
    sixth = h / 6.0
    bound = divergence_bound
    # The state x = [q; q̇] (2n,) is a new array every period (the controller may keep q and
    # q̇). The RK4 stage states x2..x4 and slopes k1..k4 = [q̇; q̈] live in buffers, with
    # their position and velocity halves as views made once.
    x = np.concatenate((q, dq))
    x2, x3, x4 = np.empty((3, 2 * n))
    k1, k2, k3, k4 = np.empty((4, 2 * n))
    tmp = np.empty(2 * n)
    q2, q3, q4 = x2[:n], x3[:n], x4[:n]
    v2, v3, v4 = x2[n:], x3[n:], x4[n:]
    k1v, k2v, k3v, k4v = k1[:n], k2[:n], k3[:n], k4[:n]
    k1a, k2a, k3a, k4a = k1[n:], k2[n:], k3[n:], k4[n:]
    zeros = np.zeros(n)
    for k in range(steps + 1):
        t = k * dt
        ref = reference(t)
        q = x[:n]
        dq = x[n:]
        sane = np.maximum.reduce(np.abs(x)) < bound  # False for NaN too
        if sane:
            tau = controller.step(t, q, dq, ref)
            sane = not math.isnan(tau.dot(zeros))  # 0·τ_i is NaN iff τ_i is not finite
        if not sane:
            meta["diverged_at"] = t
            raise DivergenceError(
                f"The closed loop diverged at t = {t:.4f} s ({controller.name}): |q| or |dq| "
                f"exceeded {bound:g} or became non-finite; the partial result holds "
                f"{row} samples up to t = {T[row - 1] if row else 0.0:.4f} s",
                TrackingResult(T, Q, DQ, QD, DQD, TAU, TH, SAT, meta).truncated(row),
                t,
            )
        if limit is not None:
            clipped = np.clip(tau, -limit, limit)
            sat_k = clipped != tau
            tau = clipped
        if k == next_log:
            Q[row] = q
            DQ[row] = dq
            QD[row] = ref.q
            DQD[row] = ref.dq
            TAU[row] = tau
            TH[row] = controller.theta_norm()
            if SAT is not None:
                SAT[row] = sat_k
            row += 1
            if row < size:
                next_log = kept[row]
        if k == steps:
            break
        # Classic RK4 with τ held over the period (nq == nv: q integrates by addition):
        # K1 = f(x), K2 = f(x + h/2 K1), K3 = f(x + h/2 K2), K4 = f(x + h K3),
        # x ← x + h/6 (K1 + 2 (K2 + K3) + K4), with f(q, q̇) = [q̇; q̈(q, q̇, τ)].
        for j in range(sub):
            ts = t + j * h
            if j:
                q, dq = x[:n], x[n:]
            k1v[:] = dq
            k1a[:] = accel(ts, q, dq, tau)
            np.add(x, np.multiply(half, k1, out=tmp), out=x2)
            k2v[:] = v2
            k2a[:] = accel(ts + half, q2, v2, tau)
            np.add(x, np.multiply(half, k2, out=tmp), out=x3)
            k3v[:] = v3
            k3a[:] = accel(ts + half, q3, v3, tau)
            np.add(x, np.multiply(h, k3, out=tmp), out=x4)
            k4v[:] = v4
            k4a[:] = accel(ts + h, q4, v4, tau)
            x = x + sixth * (k1 + 2.0 * (k2 + k3) + k4)
        if progress is not None and k % every_progress == 0:
            progress(k / steps)
    meta["wall_time_s"] = _time.perf_counter() - started
    if progress is not None:
        progress(1.0)
    return TrackingResult(T, Q, DQ, QD, DQD, TAU, TH, SAT, meta)
