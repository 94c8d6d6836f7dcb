"""The closed loop of ``B`` runs: a discrete controller on continuous plants, one sample at a time.

At every control sample ``k`` (``t_k = k·dt``) the controller sees every run's ``(q_k, q̇_k)``
``(R, n)`` and the reference, and returns ``τ_k`` ``(R, n)``; the torque is held over the
period while the plants advance by ``substeps`` steps of ``dt/substeps``. One run is ``B = 1``
(:func:`~afbdsc_nlink.sim.simulate.simulate`); a study's batch is ``B`` runs of one robot,
controller and reference (:mod:`afbdsc_nlink.study`). The loop knows the plants through four
members (``x``, ``reset``, ``step``, ``keep``) and the controller through
:class:`~afbdsc_nlink.control.batch.BatchController`.

A run whose true state leaves ``divergence_bound`` (or is not finite), whose true error
leaves ``error_bound``, or whose commanded torque is not finite or leaves ``torque_bound``, is
dropped at that sample: its metrics and log so far are kept, with the time; the others go on.

With a :class:`~afbdsc_nlink.sim.sensing.Sensing` the controller sees the measured state, with
an :class:`~afbdsc_nlink.sim.actuation.Actuation` the joints get what the actuator makes of the
command; the log's ``q``, ``tau`` and every metric stay the truth, with what was seen and
commanded logged beside (the torque-rate metrics are of the command). The metrics, and a task
reference's (:class:`~afbdsc_nlink.results.task_metrics.TaskMetricsStream`), use every sample,
whatever the log keeps, a block of samples at a time; an adaptive controller's ``θ̂`` can be
logged beside ``q``.
"""

from __future__ import annotations

import math
import time as _time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from ..control.batch import BatchController
from ..errors import ReferenceAccelerationWarning
from ..results.metrics import MetricsStream
from ..results.task_metrics import TaskMetricsStream
from .actuation import Actuation, Actuators
from .reference import CallableReference, Reference
from .reference_input import checked_samples
from .sensing import Sensing, Sensors

__all__ = [
    "BLOCK", "DIVERGENCE_BOUND", "HUGE_ACCELERATION", "LoopLog", "LoopResult", "Plants",
    "closed_loop",
]  # fmt: skip

#: Control samples per block: the reference is evaluated and the metrics accumulated per block.
BLOCK = 1024

#: A finite-difference q̈_d above this [rad/s²] is not a motion an arm makes but a q_d that is
#: not smooth (a jump of 1 mrad differenced with h = 1e-4 s already gives 1e5 rad/s²).
HUGE_ACCELERATION = 1e4

#: The default divergence bound: a run whose ``|q|`` [rad] or ``|q̇|`` [rad/s] reaches it (or is
#: not finite) has diverged. The one definition: ``simulate``, a study's batches and a tune's
#: trials take it from here.
DIVERGENCE_BOUND = 1e4


class Plants(Protocol):
    """``R`` plants stepped together: the state ``x`` ``(2, R, n)`` (``[q; q̇]``)."""

    @property
    def x(self) -> np.ndarray:
        """``[q; q̇]`` of the runs still going, ``(2, R, n)`` [rad, rad/s]."""
        ...

    def reset(self, q0: np.ndarray, dq0: np.ndarray) -> None:
        """Put every plant at ``q0``, ``q̇0`` ``(B, n)``."""
        ...

    def step(self, t: float, tau: np.ndarray, h: float) -> None:
        """Advance every plant from ``t`` by ``h`` [s] with ``tau`` ``(R, n)`` [N·m] held."""
        ...

    def keep(self, rows: np.ndarray) -> None:
        """Keep only the plants at ``rows`` (indices into the current ones)."""
        ...


@dataclass
class LoopLog:
    """The decimated log of ``B`` runs at the ``K`` kept samples (NaN after a run stopped).

    ``t`` ``(K,)``; ``q``, ``tau`` ``(K, B, n)``; with ``full``: ``dq`` ``(K, B, n)``,
    ``q_d``, ``dq_d`` ``(K, n)``, ``theta_norm`` ``(K, B)`` and, with a torque limit,
    ``saturated`` ``(K, B, n)``; with a sensing, ``q_measured`` and ``dq_measured``, with an
    actuation ``tau_commanded`` ``(K, B, n)``, with a ``parameters`` callable ``theta_hat``
    ``(K, B, p)``. ``rows`` ``(B,)``: how many samples each run logged.
    """

    t: np.ndarray
    q: np.ndarray
    tau: np.ndarray
    rows: np.ndarray
    dq: np.ndarray | None = None
    q_d: np.ndarray | None = None
    dq_d: np.ndarray | None = None
    theta_norm: np.ndarray | None = None
    saturated: np.ndarray | None = None
    q_measured: np.ndarray | None = None
    dq_measured: np.ndarray | None = None
    tau_commanded: np.ndarray | None = None
    theta_hat: np.ndarray | None = None


@dataclass
class LoopResult:
    """What ``B`` runs leave: per-run metrics, when each stopped, and the log if kept.

    Attributes
    ----------
    metrics : dict
        Per-joint metrics ``(B, n)`` and ``theta_norm_final`` ``(B,)``
        (:meth:`~afbdsc_nlink.results.MetricsStream.result`); a diverged run's are over its
        samples before it diverged (NaN if none fell in the window).
    diverged_at : (B,)
        Time of divergence [s], NaN for a run that did not diverge.
    samples : (B,)
        Control samples each run computed.
    wall_time_s : float
        Wall time of the loop [s].
    log : LoopLog or None
    """

    metrics: dict[str, np.ndarray]
    diverged_at: np.ndarray
    samples: np.ndarray
    wall_time_s: float
    log: LoopLog | None = None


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
        stacklevel=5,
    )
    return True


def closed_loop(
    plants: Plants,
    controller: BatchController,
    reference: Reference,
    steps: int,
    q0: np.ndarray,
    dq0: np.ndarray,
    *,
    substeps: int = 1,
    torque_limit: np.ndarray | None = None,
    log_every: int | None = None,
    full_log: bool = False,
    divergence_bound: float = DIVERGENCE_BOUND,
    t_settle: float = 1.0,
    progress: Callable[[float], None] | None = None,
    sensing: tuple[Sensing, ...] | None = None,
    actuation: tuple[Actuation, ...] | None = None,
    torque_rate_limit: np.ndarray | None = None,
    error_bound: float | None = None,
    torque_bound: float | None = None,
    task_stream: TaskMetricsStream | None = None,
    parameters: Callable[[], np.ndarray | None] | None = None,
) -> LoopResult:
    """Run ``B`` closed loops for ``steps`` control periods of ``controller.dt``.

    Every argument is checked by the callers (``simulate``, a study's batch); this is the loop
    alone.

    Parameters
    ----------
    plants : Plants
        ``B`` plants (our :class:`~afbdsc_nlink.sim.batch_plant.BatchPlant`, or single-state
        plants through :class:`~afbdsc_nlink.sim.plant.PlantRows`).
    controller : BatchController
        Reset to ``B`` runs first.
    reference : Reference
        ``q_d`` of every run.
    steps : int
        Samples ``k = 0 .. steps`` are computed (``steps`` periods).
    q0, dq0 : (B, n)
        Initial states.
    substeps : int
        Plant steps per control period.
    torque_limit : (n,), optional
        Symmetric actuator limits [N·m]: the torque is clipped (a controller that knows its
        actuators has done so already) and the samples at a limit counted.
    log_every : int, optional
        Keep every ``log_every``-th sample (the last always); None: no log.
    full_log : bool
        Log ``q̇``, the reference, ``‖θ‖`` and the clipping too (what a ``TrackingResult``
        holds), not only ``q`` and ``τ``.
    divergence_bound : float
        Largest ``|q|`` [rad] or ``|q̇|`` [rad/s] of a sane run.
    t_settle : float
        Start of the metrics window [s].
    progress : callable(fraction), optional
        Called about 50 times with the fraction done.
    sensing : tuple of B Sensing, optional
        What each run's controller measures (:mod:`~afbdsc_nlink.sim.sensing`); None: the
        true state. Perfect ones are not applied.
    actuation : tuple of B Actuation, optional
        What each run's actuators make of the command (:mod:`~afbdsc_nlink.sim.actuation`),
        after the clipping at ``torque_limit``; None: the command as it is.
    torque_rate_limit : (n,), optional
        The arm's torque-rate limit [N·m/s]: the metric ``rate_exceeded_fraction`` counts the
        commanded torque's rates above it.
    error_bound : float, optional
        Largest true ``|q − q_d|`` [rad] of a sane run (None: not judged).
    torque_bound : float, optional
        Largest commanded ``|τ|`` [N·m] of a sane run (None: only a non-finite one is not).
    task_stream : TaskMetricsStream, optional
        Fed the true ``q`` of every block (the runs still going); its metrics
        (:data:`~afbdsc_nlink.results.task_metrics.TASK_METRICS`, ``(B,)`` each) join the
        result's.
    parameters : callable () -> (R, p), optional
        The controller's adaptive parameters of the runs still going, logged (with
        ``full_log``) as ``theta_hat`` after each logged sample's torque (the estimate that
        sample produced).
    """
    dt = controller.dt
    B, n = q0.shape
    bound = divergence_bound
    limit = torque_limit
    h = dt / substeps
    stream = MetricsStream(
        B, n, dt, t_settle, saturation=limit is not None, rate_limit=torque_rate_limit
    )
    sensors = None
    if sensing is not None and not all(s.perfect for s in sensing):
        sensors = Sensors(sensing, n, dt)
    actuators = None
    if actuation is not None and not all(a.perfect for a in actuation):
        actuators = Actuators(actuation, n, dt)
    diverged_at = np.full(B, np.nan)
    stopped_at = np.full(B, steps + 1, dtype=np.int64)
    theta_final = np.full(B, np.nan)
    active = np.arange(B)

    log: LoopLog | None = None
    next_log = steps + 1
    kept: list[int] = []
    row = 0
    if log_every is not None:
        samples = np.arange(0, steps + 1, log_every)
        if samples[-1] != steps:
            samples = np.append(samples, steps)
        size = samples.size
        kept = samples.tolist()  # Python ints: compared with k at every sample
        log = LoopLog(
            t=samples * dt,
            q=np.full((size, B, n), np.nan),
            tau=np.full((size, B, n), np.nan),
            rows=np.zeros(B, dtype=np.int64),
        )
        if full_log:
            log.dq = np.full((size, B, n), np.nan)
            log.q_d = np.empty((size, n))
            log.dq_d = np.empty((size, n))
            log.theta_norm = np.full((size, B), np.nan)
            if limit is not None:
                log.saturated = np.zeros((size, B, n), dtype=bool)
            if sensors is not None:
                log.q_measured = np.full((size, B, n), np.nan)
                log.dq_measured = np.full((size, B, n), np.nan)
            if actuators is not None:
                log.tau_commanded = np.full((size, B, n), np.nan)
            if parameters is not None:
                width = np.asarray(parameters()).shape[1]
                log.theta_hat = np.full((size, B, width), np.nan)
        next_log = 0
    LQ = LTAU = LDQ = LQD = LDQD = LTH = LSAT = LQM = LDQM = LTC = LP = None  # the log
    if log is not None:
        LQ, LTAU, LDQ, LQD, LDQD = log.q, log.tau, log.dq, log.q_d, log.dq_d
        LTH, LSAT, LP = log.theta_norm, log.saturated, log.theta_hat
        LQM, LDQM, LTC = log.q_measured, log.dq_measured, log.tau_commanded
    whole = True  # every run still going: the log is written by row, no fancy index

    plants.reset(q0, dq0)
    controller.reset(B)
    if sensors is not None:
        sensors.reset()
    if actuators is not None:
        actuators.reset()
    fd_reference = isinstance(reference, CallableReference) and reference.finite_difference
    warned_acceleration = False
    every_progress = max(1, steps // 50)
    maximum = np.maximum.reduce  # the ufunc itself: no Python wrapper per sample
    started = _time.perf_counter()
    for k0 in range(0, steps + 1, BLOCK):
        count = min(BLOCK, steps + 1 - k0)
        times = np.arange(k0, k0 + count) * dt
        QDb, DQDb, DDQDb = checked_samples(reference, times, n)
        if fd_reference and not warned_acceleration:
            warned_acceleration = _warn_huge_acceleration(DDQDb, times)
        Q = np.empty((count, active.size, n))  # the errors are Q − q_d, per chunk
        TAU = np.empty((count, active.size, n))
        CMD = np.empty((count, active.size, n)) if actuators is not None else None
        SAT = np.zeros((count, active.size, n), dtype=bool) if limit is not None else None
        if sensors is not None:
            sensors.block(count)
        if actuators is not None:
            actuators.block(count)
        first = 0  # first sample of the current chunk of this block (runs change at a drop)

        def drop(
            ok: np.ndarray, j: int, k: int, row: int, k0: int = k0, QDb: np.ndarray = QDb
        ) -> None:
            """Runs ``~ok`` stop at sample ``k`` (the ``j``-th of the block)."""
            nonlocal active, Q, TAU, CMD, SAT, first, whole
            sat = None if SAT is None else SAT[first:j]
            E = Q[first:j] - QDb[first:j, None]
            cmd = None if CMD is None else CMD[first:j]
            stream.add(k0 + first, E, TAU[first:j], active, sat, cmd)
            if task_stream is not None:
                task_stream.add(k0 + first, Q[first:j], active)
            gone = active[~ok]
            diverged_at[gone] = k * dt
            stopped_at[gone] = k
            theta = controller.theta_norm()[~ok]
            if log is not None and log.theta_norm is not None:  # a bad τ has adapted θ: the
                last = log.theta_norm[row - 1, gone] if row else np.zeros(gone.size)  # last log
                theta = np.where(np.isfinite(theta), theta, last)
            theta_final[gone] = np.where(np.isfinite(theta), theta, np.nan)
            if log is not None:
                log.rows[gone] = row
            keep = np.flatnonzero(ok)
            controller.keep(keep)
            plants.keep(keep)
            if sensors is not None:
                sensors.keep(keep)
            if actuators is not None:
                actuators.keep(keep)
            active = active[keep]
            whole = False
            Q = np.ascontiguousarray(Q[:, keep])
            TAU = np.ascontiguousarray(TAU[:, keep])
            if CMD is not None:
                CMD = np.ascontiguousarray(CMD[:, keep])
            if SAT is not None:
                SAT = np.ascontiguousarray(SAT[:, keep])
            first = j

        for j in range(count):
            k = k0 + j
            t = k * dt
            x = plants.x
            if not maximum(np.abs(x), axis=None) < bound:  # False for NaN too
                sane = np.max(np.abs(x), axis=(0, 2)) < bound
                drop(sane, j, k, row)
                if active.size == 0:
                    break
                x = plants.x
            qd = QDb[j]
            if error_bound is not None and not np.max(np.abs(x[0] - qd)) < error_bound:
                drop(np.max(np.abs(x[0] - qd), axis=1) < error_bound, j, k, row)
                if active.size == 0:
                    break
                x = plants.x
            q = x[0]
            dq = x[1]
            qs, dqs = (q, dq) if sensors is None else sensors.measure(j, q, dq)
            tau = controller.torque(t, qs, dqs, qd, DQDb[j], DDQDb[j])
            # τ·τ is inf or NaN iff a τ_i is (no FP warning); a finite overflow (|τ| > 1e154)
            # counts as divergence too.
            flat = tau.reshape(-1)
            huge = torque_bound is not None and not np.max(np.abs(flat)) <= torque_bound
            if huge or not math.isfinite(flat.dot(flat)):  # a τ_i not finite, a sum overflows:
                ok = np.isfinite(np.einsum("ij,ij->i", tau, tau))  # which runs, τ·τ per run
                if torque_bound is not None:
                    ok &= np.max(np.abs(tau), axis=1) <= torque_bound
                if not ok.all():
                    drop(ok, j, k, row)
                    if active.size == 0:
                        break
                    tau = tau[ok]
                    x = plants.x
                    q = x[0]
                    dq = x[1]
                    qs, dqs = qs[ok], dqs[ok]
            sat_k = None
            if limit is not None:  # ours clip already (they know their actuators); others not
                tau = np.clip(tau, -limit, limit)
                sat_k = np.abs(tau) >= limit  # at a limit: asked for that much or more
                SAT[j] = sat_k  # type: ignore[index]
            commanded = tau
            if actuators is not None:
                CMD[j] = tau  # type: ignore[index]
                tau = actuators.apply(j, tau)
            Q[j] = q
            TAU[j] = tau
            if k == next_log:
                at: Any = row if whole else (row, active)
                LQ[at] = q  # type: ignore[index]
                LTAU[at] = tau  # type: ignore[index]
                if full_log:
                    LDQ[at] = dq  # type: ignore[index]
                    LQD[row] = qd  # type: ignore[index]
                    LDQD[row] = DQDb[j]  # type: ignore[index]
                    LTH[at] = controller.theta_norm()  # type: ignore[index]
                    if LSAT is not None:
                        LSAT[at] = sat_k
                    if LQM is not None:
                        LQM[at] = qs
                        LDQM[at] = dqs  # type: ignore[index]
                    if LTC is not None:
                        LTC[at] = commanded
                    if LP is not None:
                        LP[at] = parameters()  # type: ignore[misc]
                row += 1
                next_log = kept[row] if row < len(kept) else steps + 1
            if k == steps:
                break
            for i in range(substeps):
                plants.step(t + i * h, tau, h)
            if progress is not None and k and k % every_progress == 0:
                progress(k / steps)
        stream.add(k0 + first, Q[first:count] - QDb[first:count, None], TAU[first:count],
                   active, None if SAT is None else SAT[first:count],
                   None if CMD is None else CMD[first:count])  # fmt: skip
        if task_stream is not None:
            task_stream.add(k0 + first, Q[first:count], active)
        if active.size == 0:
            break
    if active.size:
        theta_final[active] = controller.theta_norm()
        if log is not None:
            log.rows[active] = row
    if progress is not None:
        progress(1.0)
    metrics = stream.result(theta_final)
    if task_stream is not None:
        metrics.update(task_stream.result())
    return LoopResult(
        metrics=metrics,
        diverged_at=diverged_at,
        samples=np.minimum(stopped_at, steps + 1),
        wall_time_s=_time.perf_counter() - started,
        log=log,
    )
