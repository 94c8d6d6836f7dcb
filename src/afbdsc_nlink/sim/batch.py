"""``B`` closed-loop runs of one robot stepped together: the batched plant and loop of a sweep.

Every run of a batch has the same robot, controller (law and gains), reference, periods and
horizon; they differ in their plant, a :class:`PlantDraw` each (inertia scale, payload,
disturbance amplitude, friction, initial error). The state is two ``(B, n)`` arrays; one
control sample computes every run's torque with the batched controller
(:func:`~afbdsc_nlink.control.batch.batched`) and advances every plant by RK4 with
Pinocchio's batched ABA. The numbers of each run are those of
:func:`~afbdsc_nlink.runs.run` on :meth:`PlantDraw.run_changes`, up to rounding.

How each uncertainty enters the true arm, exactly:

* **inertia scale** ``c`` (every link's mass and rotational inertia × c): ``M = c M0`` and
  ``h = c h0``, so ``q̈ = ABA0(q, q̇, τ/c)``, one batched ABA of the nominal model;
* **payload** ``m`` [kg] at the flange: the true arm is ``c (M0 + (m/c) P)``, the nominal
  model carrying ``m/c`` at the flange, scaled by ``c``. Such a run has a model of its own, so
  it is stepped with its own ABA call (Pinocchio's pool gives every thread the same model);
  runs without a payload share the batched call;
* **disturbance** ``a`` (the paper's ``d = a sin 2t`` on every joint, acceleration level:
  ``f = M0(q) d``): ``+ d/c`` without a payload, ``M0 d`` by a batched RNEA with one;
* **friction** ``−b q̇ − f_c sgn(q̇)``, added to ``τ`` at every RK4 stage;
* **initial error**: ``q(0) = q_d(0) + e0`` on every joint.

A run whose state leaves ``divergence_bound`` or whose torque is not finite is dropped from
the batch at that sample (its metrics so far are kept, with the time); the others go on.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from .._validate import number
from ..control import Controller
from ..control.batch import BatchController, batched
from ..errors import InvalidInputError
from ..model import Payload, Robot
from ..model.batch import BatchDynamics
from ..results.metrics import BatchMetricsStream
from .reference import Reference, checked_samples
from .simulate import BLOCK

__all__ = ["DRAW_FIELDS", "BatchPlant", "BatchResult", "PlantDraw", "simulate_batch"]

#: Angular frequency of the paper's disturbance ``a sin 2t`` [rad/s].
DISTURBANCE_FREQUENCY = 2.0

#: The fields of a :class:`PlantDraw`, in table order: (name, default, lower bound or None,
#: whether the bound is strict, unit).
DRAW_FIELDS: tuple[tuple[str, float, float | None, bool, str], ...] = (
    ("inertia_scale", 1.0, 0.0, True, "×"),
    ("payload", 0.0, 0.0, False, "kg"),
    ("disturbance", 0.0, None, False, "rad/s²"),
    ("viscous_friction", 0.0, 0.0, False, "N·m·s/rad"),
    ("coulomb_friction", 0.0, 0.0, False, "N·m"),
    ("q0_error", 0.0, None, False, "rad"),
)


@dataclass(frozen=True)
class PlantDraw:
    """One sampled plant: how it differs from the nominal robot.

    Attributes
    ----------
    inertia_scale : float
        Every link's mass and rotational inertia × this (> 0).
    payload : float
        Point mass at the flange [kg] (>= 0).
    disturbance : float
        Amplitude of the paper's ``d = a sin 2t`` on every joint [rad/s²].
    viscous_friction, coulomb_friction : float
        ``b`` [N·m·s/rad] and ``f_c`` [N·m] of every joint (>= 0).
    q0_error : float
        Initial error on every joint [rad]: ``q(0) = q_d(0) + q0_error``.
    """

    inertia_scale: float = 1.0
    payload: float = 0.0
    disturbance: float = 0.0
    viscous_friction: float = 0.0
    coulomb_friction: float = 0.0
    q0_error: float = 0.0

    def __post_init__(self) -> None:
        for name, _, low, strict, unit in DRAW_FIELDS:
            number(name, getattr(self, name), minimum=low, strict=strict, unit=unit)

    def run_changes(self, robot: Robot, q_d0: np.ndarray) -> dict[str, Any]:
        """The :class:`~afbdsc_nlink.runs.RunSpec` fields of this plant, for ``run`` / ``track``.

        ``q_d0`` is the reference at ``t = 0`` ``(n,)``.
        """
        c, m = float(self.inertia_scale), float(self.payload)
        if m > 0.0:
            model_error: Any = robot.perturbed(c, Payload(m))
        else:
            model_error = None if c == 1.0 else c - 1.0  # M = c M0, h = c h0
        friction = (
            None
            if self.viscous_friction == 0.0 == self.coulomb_friction
            else (self.viscous_friction, self.coulomb_friction)
        )
        return {
            "model_error": model_error,
            "disturbance": None if self.disturbance == 0.0 else float(self.disturbance),
            "friction": friction,
            "q0": None if self.q0_error == 0.0 else np.asarray(q_d0, float) + self.q0_error,
        }


class BatchPlant:
    """``B`` true arms (one :class:`PlantDraw` each) of one robot, integrated by RK4 together.

    The state is ``q``, ``q̇`` ``(R, n)`` for the ``R`` runs still going; :meth:`keep` drops
    runs.
    """

    def __init__(self, robot: Robot, draws: Sequence[PlantDraw], dynamics: BatchDynamics) -> None:
        self.n = robot.n
        self.dynamics = dynamics
        c = np.array([d.inertia_scale for d in draws], dtype=float)
        self._inv_c = (1.0 / c)[:, None]
        self._amp = np.array([d.disturbance for d in draws], dtype=float)[:, None]
        self._b = np.array([d.viscous_friction for d in draws], dtype=float)[:, None]
        self._fc = np.array([d.coulomb_friction for d in draws], dtype=float)[:, None]
        self._disturbed = bool(np.any(self._amp))
        self._friction = bool(np.any(self._b) or np.any(self._fc))
        # Runs with a payload: the nominal arm carrying m/c at the flange, their own ABA.
        # They differ only in one body's inertia, so they share one Data (scratch space of
        # the same structure): fewer cache misses than a Data each (measured 2.6 vs 2.8 µs).
        self._own: list[tuple[pin.Model, pin.Data] | None] = []
        shared = None
        for d in draws:
            if d.payload > 0.0:
                model = robot.perturbed(1.0, Payload(d.payload / d.inertia_scale)).model
                shared = model.createData() if shared is None else shared
                self._own.append((model, shared))
            else:
                self._own.append(None)
        self._continuous = robot.nq != robot.n
        self._configuration = robot.configuration
        self._index()
        self.q = np.zeros((len(draws), self.n))
        self.dq = np.zeros((len(draws), self.n))

    def _index(self) -> None:
        self._loaded = np.array([o is not None for o in self._own], dtype=bool)
        self._free = ~self._loaded
        self._all_free = bool(self._free.all())
        self._all_loaded = bool(self._loaded.all())
        self._models = [o[0] if o is not None else None for o in self._own]
        self._datas = [o[1] if o is not None else None for o in self._own]

    def reset(self, q0: np.ndarray, dq0: np.ndarray) -> None:
        """Put every arm at ``q0``, ``dq0`` ``(B, n)``."""
        self.q = np.array(q0, dtype=float)
        self.dq = np.array(dq0, dtype=float)

    def keep(self, rows: np.ndarray) -> None:
        """Keep the runs at ``rows`` only."""
        self._inv_c = self._inv_c[rows]
        self._amp = self._amp[rows]
        self._b = self._b[rows]
        self._fc = self._fc[rows]
        self._own = [self._own[i] for i in rows]
        self._index()
        self.q = self.q[rows]
        self.dq = self.dq[rows]

    def acceleration(self, t: float, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """``q̈`` of every true arm ``(R, n)`` at ``(q, q̇)`` under ``τ``, at time ``t``."""
        if self._friction:
            tau = tau - self._b * dq - self._fc * np.sign(dq)
        d = self._amp * math.sin(DISTURBANCE_FREQUENCY * t) if self._disturbed else None
        dyn = self.dynamics
        if self._all_free:
            a = dyn.forward_dynamics(q, dq, self._inv_c * tau)
            if d is not None:
                a += self._inv_c * d
            return a
        if self._all_loaded:
            return self._loaded_acceleration(q, dq, tau, d)
        a = np.empty(q.shape)
        free, loaded = self._free, self._loaded
        a[free] = dyn.forward_dynamics(
            np.ascontiguousarray(q[free]), np.ascontiguousarray(dq[free]),
            self._inv_c[free] * tau[free],
        )  # fmt: skip
        if d is not None:
            a[free] += self._inv_c[free] * d[free]
        a[loaded] = self._loaded_acceleration(
            np.ascontiguousarray(q[loaded]), np.ascontiguousarray(dq[loaded]), tau[loaded],
            None if d is None else d[loaded], rows=loaded,
        )  # fmt: skip
        return a

    def _loaded_acceleration(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        tau: np.ndarray,
        d: np.ndarray | None,
        rows: np.ndarray | None = None,
    ) -> np.ndarray:
        """Runs with a payload: each its own ABA, of ``(τ + M0 d) / c`` (see the module)."""
        inv_c = self._inv_c if rows is None else self._inv_c[rows]
        models, datas = (self._models, self._datas) if rows is None else self._subset(rows)
        if d is not None:  # f = M0(q) d with the nominal M0, by one batched RNEA
            tau = tau + self.dynamics.mass_times(
                q, np.ascontiguousarray(np.broadcast_to(d, q.shape))
            )
        force = inv_c * tau
        if self._continuous:
            q = self._configuration(q)
        return np.array(list(map(pin.aba, models, datas, q, dq, force)))

    def _subset(self, rows: np.ndarray) -> tuple[list[Any], list[Any]]:
        index = np.flatnonzero(rows)
        return [self._models[i] for i in index], [self._datas[i] for i in index]

    def step(self, t: float, tau: np.ndarray, h: float) -> None:
        """One RK4 step of ``h`` from ``t``, ``tau`` ``(R, n)`` held (the formulas of ``RK4``)."""
        half = 0.5 * h
        q, v = self.q, self.dq
        a1 = self.acceleration(t, q, v, tau)
        q2 = q + half * v
        v2 = v + half * a1
        a2 = self.acceleration(t + half, q2, v2, tau)
        q3 = q + half * v2
        v3 = v + half * a2
        a3 = self.acceleration(t + half, q3, v3, tau)
        q4 = q + h * v3
        v4 = v + h * a3
        a4 = self.acceleration(t + h, q4, v4, tau)
        sixth = h / 6.0
        self.q = q + sixth * (v + 2.0 * (v2 + v3) + v4)
        self.dq = v + sixth * (a1 + 2.0 * (a2 + a3) + a4)


@dataclass
class BatchResult:
    """What a batch of runs leaves: per-run metrics, divergence times and (optionally) a log.

    Attributes
    ----------
    metrics : dict
        Per-joint metrics ``(B, n)`` and ``theta_norm_final`` ``(B,)`` (as
        :class:`~afbdsc_nlink.results.MetricsStream`); a diverged run's are over its samples
        before it diverged (NaN if none fell in the window).
    diverged_at : (B,)
        Time of divergence [s], NaN for a run that did not diverge.
    wall_time_s : float
        Wall time of the whole batch [s].
    t, q, tau : arrays or None
        The decimated log when asked for: ``t`` ``(K,)``, ``q`` and ``tau`` ``(B, K, n)``
        (NaN after a run diverged).
    """

    metrics: dict[str, np.ndarray]
    diverged_at: np.ndarray
    wall_time_s: float
    t: np.ndarray | None = None
    q: np.ndarray | None = None
    tau: np.ndarray | None = None


def simulate_batch(
    robot: Robot,
    controller: Controller,
    reference: Reference,
    duration: float,
    draws: Sequence[PlantDraw],
    *,
    t_settle: float = 1.0,
    divergence_bound: float = 1e4,
    log_every: int | None = None,
    torque_limit: np.ndarray | None = None,
    progress: Callable[[int], None] | None = None,
) -> BatchResult:
    """Run ``len(draws)`` closed loops of ``controller`` on their plants together.

    Parameters
    ----------
    robot : Robot
        The nominal model (the controller's) and the base of every plant.
    controller : Controller
        One of the four, built on ``robot`` (its gains and period are the batch's).
    reference : Reference
        ``q_d`` of every run.
    duration : float
        Horizon [s], a whole number of periods.
    draws : sequence of PlantDraw
        One plant per run.
    t_settle, divergence_bound : float
        As :func:`~afbdsc_nlink.sim.simulate`.
    log_every : int, optional
        Keep every ``log_every``-th sample of ``q`` and ``τ`` (default: no log, only metrics).
    torque_limit : (n,), optional
        Symmetric actuator limits [N·m]: the torque is clipped, and ``saturated_fraction``
        (per joint, the fraction of samples clipped) joins the metrics, as in ``simulate``.
    progress : callable(samples), optional
        Called with the number of control samples done, about 20 times.

    Returns
    -------
    BatchResult
    """
    if not draws:
        raise InvalidInputError("simulate_batch needs at least one PlantDraw")
    n, dt = robot.n, controller.dt
    if controller.n != n or reference.n != n:
        raise InvalidInputError(
            f"controller (n = {controller.n}) and reference (n = {reference.n}) must match the "
            f"robot's n = {n}"
        )
    steps = int(round(number("duration", duration, minimum=0.0, unit="s") / dt))
    if steps < 1:
        raise InvalidInputError(f"duration {duration} s is shorter than one period dt = {dt} s")
    bound = number("divergence_bound", divergence_bound, minimum=0.0)
    limit = None
    if torque_limit is not None:
        limit = np.asarray(torque_limit, dtype=float)
        if limit.shape != (n,) or not np.all(limit > 0):
            raise InvalidInputError(
                f"torque_limit must be {n} values > 0 N·m, got {np.asarray(torque_limit)}"
            )
    B = len(draws)
    dynamics = BatchDynamics(robot)
    ctrl: BatchController = batched(controller, dynamics)
    plant = BatchPlant(robot, draws, dynamics)
    r0 = reference(0.0)
    q0 = np.asarray(r0.q, dtype=float) + np.array([d.q0_error for d in draws])[:, None]
    dq0 = np.broadcast_to(np.asarray(r0.dq, dtype=float), (B, n))
    if not np.all(np.abs(q0) < bound):
        raise InvalidInputError(f"an initial state is outside the divergence bound {bound:g}")
    plant.reset(q0, dq0)
    ctrl.reset(B)

    stream = BatchMetricsStream(B, n, dt, t_settle, saturation=limit is not None)
    diverged_at = np.full(B, np.nan)
    theta_final = np.zeros(B)
    active = np.arange(B)
    log_t = log_q = log_tau = None
    if log_every is not None:
        kept = np.arange(0, steps + 1, int(log_every))
        if kept[-1] != steps:
            kept = np.append(kept, steps)
        log_t = kept * dt
        log_q = np.full((B, kept.size, n), np.nan)
        log_tau = np.full((B, kept.size, n), np.nan)
        log_row = {int(k): i for i, k in enumerate(kept)}
    every = max(1, steps // 20)
    started = _time.perf_counter()
    for k0 in range(0, steps + 1, BLOCK):
        count = min(BLOCK, steps + 1 - k0)
        times = np.arange(k0, k0 + count) * dt
        QDb, DQDb, DDQDb = checked_samples(reference, times, n)
        E = np.empty((count, active.size, n))
        TAU = np.empty((count, active.size, n))
        SAT = np.zeros((count, active.size, n), dtype=bool) if limit is not None else None
        first = 0  # first sample of the current chunk in this block

        def drop(ok: np.ndarray, j: int, t: float, k0: int = k0) -> None:
            nonlocal active, E, TAU, SAT, first
            sat = None if SAT is None else SAT[first:j]
            stream.add(k0 + first, E[first:j], TAU[first:j], active, sat)
            gone = active[~ok]
            diverged_at[gone] = t
            theta = ctrl.theta_norm()[~ok]
            theta_final[gone] = np.where(np.isfinite(theta), theta, np.nan)
            rows = np.flatnonzero(ok)
            ctrl.keep(rows)
            plant.keep(rows)
            active = active[rows]
            E = np.ascontiguousarray(E[:, rows])
            TAU = np.ascontiguousarray(TAU[:, rows])
            if SAT is not None:
                SAT = np.ascontiguousarray(SAT[:, rows])
            first = j

        for j in range(count):
            k = k0 + j
            t = k * dt
            if active.size == 0:
                break
            q, dq = plant.q, plant.dq
            sane = np.maximum(np.max(np.abs(q), axis=1), np.max(np.abs(dq), axis=1)) < bound
            if not sane.all():
                drop(sane, j, t)
                if active.size == 0:
                    break
                q, dq = plant.q, plant.dq
            qd = QDb[j]
            tau = ctrl.torque(q, dq, qd, DQDb[j], DDQDb[j])
            finite = np.isfinite(np.einsum("ij,ij->i", tau, tau))
            if not finite.all():
                drop(finite, j, t)
                tau = tau[finite]
                if active.size == 0:
                    break
                q, dq = plant.q, plant.dq
            if limit is not None:
                clipped = np.clip(tau, -limit, limit)
                SAT[j] = clipped != tau  # type: ignore[index]
                tau = clipped
            np.subtract(q, qd, out=E[j])
            TAU[j] = tau
            if log_q is not None and k in log_row:
                log_q[active, log_row[k]] = q
                log_tau[active, log_row[k]] = tau  # type: ignore[index]
            if k == steps:
                break
            plant.step(t, tau, dt)
            if progress is not None and k and k % every == 0:
                progress(k)
        stream.add(k0 + first, E[first:count], TAU[first:count], active,
                   None if SAT is None else SAT[first:count])  # fmt: skip
        if active.size == 0:
            break
    theta_final[active] = ctrl.theta_norm()
    if progress is not None:
        progress(steps)
    return BatchResult(
        metrics=stream.result(theta_final),
        diverged_at=diverged_at,
        wall_time_s=_time.perf_counter() - started,
        t=log_t,
        q=log_q,
        tau=log_tau,
    )
