"""Closed-loop simulation: a discrete controller on a continuous plant.

At every control sample ``k`` (``t_k = k·dt``) the controller sees ``(q_k, q̇_k)`` and the
reference, and returns ``τ_k``; the torque is held over the period while the plant advances by
``substeps`` steps of ``dt/substeps`` (the paper preset: one RK4 step per period). The loop
knows the plant only through the :class:`~afbdsc_nlink.sim.plant.Plant` protocol and the
controller through :class:`~afbdsc_nlink.control.Controller`.

The metrics are accumulated from every sample (:class:`~afbdsc_nlink.results.MetricsStream`),
whatever ``log_every`` keeps for plots; the reference is evaluated a block of samples at a time.
"""

from __future__ import annotations

import math
import time as _time
import warnings
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from .._validate import integer, number, vector
from ..control import Controller, ReferenceSample
from ..errors import DivergenceError, InvalidInputError, ReferenceAccelerationWarning
from ..results import MetricsStream, TrackingResult
from .plant import Plant
from .reference import CallableReference, Reference, checked_samples

__all__ = ["BLOCK", "plant_substeps", "simulate"]

#: Relative tolerance when checking that the plant step divides the control period.
_RATIO_TOL = 1e-9

#: Control samples per block: the reference is evaluated and the metrics accumulated per block.
BLOCK = 1024


def plant_substeps(control_dt: float, plant_dt: float | None) -> int:
    """Number of plant steps per control period; refuses a ratio that is not whole."""
    if plant_dt is None:
        return 1
    plant_dt = number("plant_dt", plant_dt, minimum=0.0, unit="s")
    ratio = control_dt / plant_dt
    k = round(ratio)
    if k < 1 or abs(ratio - k) > _RATIO_TOL * ratio:
        raise InvalidInputError(
            f"The plant step {plant_dt} s must divide the control period {control_dt} s a whole "
            f"number of times (ratio {ratio:.6g})"
        )
    return int(k)


def _state(
    name: str, value: Sequence[float] | np.ndarray | None, default: np.ndarray, bound: float
) -> np.ndarray:
    """An initial ``q0`` or ``dq0``: given or the reference's, finite and inside ``bound``."""
    arr = (
        np.array(default, dtype=float)
        if value is None
        else vector(name, value, default.shape[0], broadcast=False)
    )
    if np.max(np.abs(arr), initial=0.0) >= bound:
        i = int(np.argmax(np.abs(arr)))
        raise InvalidInputError(
            f"{name}[{i}] = {arr[i]:g} is outside the divergence bound |{name}| < {bound:g}: "
            "the run would be reported as diverged at t = 0 (raise divergence_bound if meant)"
        )
    return arr


#: A finite-difference q̈_d above this [rad/s²] is not a motion an arm makes but a q_d that is
#: not smooth (a jump of 1 mrad differenced with h = 1e-4 s already gives 1e5 rad/s²).
HUGE_ACCELERATION = 1e4


def _warn_huge_acceleration(ddq: np.ndarray, times: np.ndarray) -> bool:
    """Warn (once per run: returns True) if a block's q̈_d exceeds :data:`HUGE_ACCELERATION`."""
    peak = float(np.max(np.abs(ddq)))
    if peak <= HUGE_ACCELERATION:
        return False
    k, i = (int(v) for v in np.unravel_index(np.argmax(np.abs(ddq)), ddq.shape))
    warnings.warn(
        f"q_d's finite-difference acceleration reaches {peak:.3g} rad/s² on joint {i} at "
        f"t = {times[k]:.4g} s: is q_d smooth there? (if it is, give its derivatives: "
        "CallableReference(q, dq, ddq))",
        ReferenceAccelerationWarning,
        stacklevel=4,
    )
    return True


def _first_torque(tau: object, n: int, controller: Controller) -> np.ndarray:
    """The first torque of a run, checked once: a float ``(n,)`` array."""
    if not (isinstance(tau, np.ndarray) and tau.shape == (n,) and tau.dtype.kind == "f"):
        raise InvalidInputError(
            f"{type(controller).__name__}.torque must return a float array of shape ({n},), got "
            f"{type(tau).__name__} {getattr(tau, 'shape', '')}"
        )
    return tau


def simulate(
    plant: Plant,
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
    t_settle: float = 1.0,
) -> TrackingResult:
    """Run the closed loop for ``duration`` seconds; return the log and the metrics.

    Parameters
    ----------
    plant : Plant
        The true arm (:class:`~afbdsc_nlink.sim.plant.UncertainPlant` or another engine).
    controller : Controller
        Stepped once per ``controller.dt``; reset first.
    reference : Reference
        ``q_d(t)`` with derivatives.
    duration : float
        Horizon [s]; samples ``k = 0 .. round(duration/dt)`` are computed.
    q0, dq0 : (n,), optional
        Initial state; default ``q_d(0)`` and ``q̇_d(0)``.
    plant_dt : float, optional
        Plant step [s]; must divide ``dt``. Default: one step per control period.
    torque_limit : (n,), optional
        Symmetric actuator limits [N·m]; the torque is clipped and the clipping logged.
    log_every : int
        Keep every ``log_every``-th sample in the log (the last is always kept); the
        metrics use every sample regardless.
    divergence_bound : float
        Largest ``|q|`` [rad] or ``|q̇|`` [rad/s] considered sane.
    progress : callable(fraction), optional
        Called about 50 times with the fraction done.
    info : dict, optional
        Merged into ``result.info``.
    t_settle : float
        Start of the metrics window [s] (default 1 s, the protocol's).

    Returns
    -------
    TrackingResult

    Raises
    ------
    DivergenceError
        The state became non-finite or left ``divergence_bound``; ``.result`` holds the
        samples up to the last sane one, and their metrics.
    """
    n = plant.n
    dt = controller.dt
    if controller.n != n:
        raise InvalidInputError(f"controller has n = {controller.n} joints, the plant has {n}")
    if reference.n != n:
        raise InvalidInputError(f"reference has n = {reference.n} joints, the plant has {n}")
    duration = number("duration", duration, minimum=0.0, unit="s")
    log_every = integer("log_every", log_every, minimum=1)
    bound = number("divergence_bound", divergence_bound, minimum=0.0)
    sub = plant_substeps(dt, plant_dt)
    h = dt / sub
    limit = None
    if torque_limit is not None:
        limit = vector("torque_limit", torque_limit, n)
        if not np.all(limit > 0):
            raise InvalidInputError(
                f"torque_limit must be {n} values > 0 N·m, got {np.asarray(torque_limit)}"
            )

    steps = int(round(duration / dt))
    if steps < 1:
        raise InvalidInputError(f"duration {duration} s is shorter than one period dt = {dt} s")
    if progress is not None:
        if not callable(progress):
            raise InvalidInputError(
                f"progress must be a callable f(fraction), got {type(progress).__name__}"
            )
        try:
            progress(0.0)
        except TypeError as exc:
            raise InvalidInputError(
                f"progress must be a function of one argument, the fraction done: {exc}"
            ) from exc
    r0 = reference(0.0)
    q = _state("q0", q0, np.asarray(r0.q, dtype=float), bound)
    dq = _state("dq0", dq0, np.asarray(r0.dq, dtype=float), bound)

    kept = np.arange(0, steps + 1, log_every)
    if kept[-1] != steps:
        kept = np.append(kept, steps)
    size = kept.size
    T = kept * dt
    Q, DQ, QD, DQD, TAU = np.empty((5, size, n))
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

    t_settle = number("t_settle", t_settle, minimum=0.0, strict=False, unit="s")
    stream = MetricsStream(n, dt, t_settle, saturation=limit is not None)
    Q_blk, TAU_blk = np.empty((2, BLOCK, n))
    SAT_blk = np.zeros((BLOCK, n), dtype=bool)
    controller.reset()
    plant.reset(q, dq)
    x0 = plant.state
    if not (isinstance(x0, np.ndarray) and x0.shape == (2 * n,) and x0.dtype == np.float64):
        raise InvalidInputError(
            f"{type(plant).__name__}.state must be [q; dq], a float array of shape ({2 * n},), "
            f"got {type(x0).__name__} {getattr(x0, 'shape', '')}"
        )
    fd_reference = isinstance(reference, CallableReference) and reference.finite_difference
    warned_acceleration = False
    # Our controllers' step() is "check, then torque()": the loop checks in bulk instead.
    law = controller.torque if type(controller).step is Controller.step else None
    started = _time.perf_counter()
    every_progress = max(1, steps // 50)
    row = 0
    next_log = 0
    sat_k = None
    for k0 in range(0, steps + 1, BLOCK):
        count = min(BLOCK, steps + 1 - k0)
        times = np.arange(k0, k0 + count) * dt
        QDb, DQDb, DDQDb = checked_samples(reference, times, n)
        if fd_reference and not warned_acceleration:
            warned_acceleration = _warn_huge_acceleration(DDQDb, times)
        for j in range(count):
            k = k0 + j
            t = k * dt
            qd_j = QDb[j]
            x = plant.state
            q = x[:n]
            dq = x[n:]
            sane = np.maximum.reduce(np.abs(x)) < bound  # False for NaN too
            if sane:  # the state is finite and the block of references was checked
                if law is not None:
                    tau = law(t, q, dq, qd_j, DQDb[j], DDQDb[j])
                else:
                    tau = controller.step(t, q, dq, ReferenceSample(qd_j, DQDb[j], DDQDb[j]))
                if k == 0:
                    tau = _first_torque(tau, n, controller)
                # τ·τ is inf or NaN iff a τ_i is (no FP warning); a finite overflow (|τ| >
                # 1e154) counts as divergence too.
                sane = math.isfinite(tau.dot(tau))
            if not sane:
                stream.add(k0, Q_blk[:j] - QDb[:j], TAU_blk[:j], SAT_blk[:j])
                meta["diverged_at"] = t
                meta["wall_time_s"] = _time.perf_counter() - started
                partial = TrackingResult(T, Q, DQ, QD, DQD, TAU, TH, SAT, meta)
                # A bad τ's sample has already adapted θ: then the last logged ‖θ‖.
                theta = controller.theta_norm()
                if not math.isfinite(theta):
                    theta = float(TH[row - 1]) if row else 0.0
                summary = stream.result(theta) if stream.samples else None
                raise DivergenceError(
                    f"The closed loop diverged at t = {t:.4f} s ({controller.name}): |q| or "
                    f"|dq| exceeded {bound:g} or became non-finite; the partial result holds "
                    f"{row} samples up to t = {T[row - 1] if row else 0.0:.4f} s",
                    partial.truncated(row, summary),
                    t,
                )
            if limit is not None:
                clipped = np.clip(tau, -limit, limit)
                sat_k = clipped != tau
                SAT_blk[j] = sat_k
                tau = clipped
            Q_blk[j] = q
            TAU_blk[j] = tau
            if k == next_log:
                Q[row] = q
                DQ[row] = dq
                QD[row] = qd_j
                DQD[row] = DQDb[j]
                TAU[row] = tau
                TH[row] = controller.theta_norm()
                if SAT is not None:
                    SAT[row] = sat_k
                row += 1
                if row < size:
                    next_log = kept[row]
            if k == steps:
                break
            for i in range(sub):
                plant.step(t + i * h, tau, h)
            if progress is not None and k and k % every_progress == 0:
                progress(k / steps)
        stream.add(k0, Q_blk[:count] - QDb[:count], TAU_blk[:count], SAT_blk[:count])
    meta["wall_time_s"] = _time.perf_counter() - started
    if progress is not None:
        progress(1.0)
    summary = stream.result(controller.theta_norm())
    return TrackingResult(T, Q, DQ, QD, DQD, TAU, TH, SAT, meta, summary=summary)
