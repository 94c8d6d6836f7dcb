"""τ*, the torque a perfect controller needs: the forward model of a BatchPlant inverted.

:class:`InverseDynamics` is a part of :class:`~afbdsc_nlink.sim.batch_plant.BatchPlant` (it
reads the arms as the forward model holds them); its docstring says how each uncertainty
enters, and each term here is that term inverted (``docs/design.md``, "Feasibility").
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from ..model import NominalModel, ScaledModel
from ..model.batch import BatchDynamics
from .uncertainty import PlantDraw

__all__ = ["InverseDynamics"]


class InverseDynamics:
    """``required_torque`` of ``R`` arms: the exact inverse of ``BatchPlant.acceleration``."""

    # What the forward model holds (BatchPlant sets them; see its module).
    n: int
    nominal: NominalModel
    draws: tuple[PlantDraw, ...]
    truths: tuple[NominalModel | None, ...]
    _own: list[Any]
    _pooled: np.ndarray
    _any_pooled: bool
    _inv_c: np.ndarray
    _amp: np.ndarray
    _b: np.ndarray
    _fc: np.ndarray
    _friction: bool
    _disturbed: bool
    _torque_level: bool
    _unit: Any
    _kept: np.ndarray | None
    _continuous: bool
    _dynamics: BatchDynamics | None
    _pools: dict[int, Any]
    x: np.ndarray

    def required_torque(
        self, t: float, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray
    ) -> np.ndarray:
        """``τ*`` ``(R, n)`` [N·m]: the torque with which arm ``r`` has ``q̈ = ddq[r]`` at ``t``.

        The exact inverse of ``BatchPlant.acceleration`` (to rounding): at ``(q, q̇)`` ``(R, n)``,

        ``τ* = ID(q, q̇, q̈) − f(t, q) + b q̇ + f_c sgn(q̇)``,

        ``ID`` the arm's true inverse dynamics (``c·RNEA0`` of a scaled arm, ``c·RNEA`` of
        the nominal arm carrying ``m/c`` with a payload, ``truth.inverse_dynamics`` of a true
        model of its own), ``f`` the disturbance as the forward model adds it
        (``a d(t)`` at the torque level, ``M0(q) a d(t)`` with the nominal ``M0`` at the
        acceleration level) and the friction's sign that of ``acceleration``
        (``sgn(0) = 0``).
        """
        q, dq, ddq = (np.ascontiguousarray(v, dtype=float) for v in (q, dq, ddq))
        out = np.empty(q.shape)
        pooled = self._pooled
        if self._any_pooled:
            out[pooled] = self._pooled_inverse(q[pooled], dq[pooled], ddq[pooled])
        for i in np.flatnonzero(~pooled).tolist():
            out[i] = self._row_inverse(i, q[i : i + 1], dq[i : i + 1], ddq[i : i + 1])[0]
        if self._disturbed:
            d = self._amp * self._unit(t)  # (R, n)
            out -= d if self._torque_level else self._mass_times(q, d)
        return self._add_friction(out, dq)

    def required_torque_along(
        self, times: np.ndarray, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray
    ) -> np.ndarray:
        """``τ*`` ``(K, R, n)`` [N·m] of every arm along one trajectory ``(K, n)`` at ``times``.

        :meth:`required_torque` at each time with every arm at the same state, computed
        once per sample for what the arms share: one batched RNEA of the nominal model for
        every scaled arm (``τ*`` is ``c`` times it) and ``M0(q) a d(t)`` once per amplitude
        ``a``; an arm with a model of its own takes its own inverse dynamics. An arm's
        numbers are those of the same arm alone (a study's row is its run's, to the bit).
        """
        q, dq, ddq = (np.ascontiguousarray(v, dtype=float) for v in (q, dq, ddq))
        times = np.asarray(times, dtype=float)
        R = self.x.shape[1]
        out = np.empty((q.shape[0], R, self.n))
        if self._any_pooled:
            base = self._pooled_inverse(q, dq, ddq, np.ones((1, 1)))  # (K, n), c = 1
            out[:, self._pooled] = base[:, None, :] / self._inv_c[self._pooled][None]
        for own in np.flatnonzero(~self._pooled).tolist():
            out[:, own] = self._row_inverse(own, q, dq, ddq)
        if self._disturbed:
            unit = np.array([self._unit(float(t)) for t in times])  # (K, n)
            forces: dict[bytes, np.ndarray] = {}  # arms with the same amplitude share f
            for i in range(R):
                amp = self._amp[i]
                if not np.any(amp):
                    continue
                f = forces.get(amp.tobytes())
                if f is None:  # M0 (a d) as acceleration computes it: a row's bits are a run's
                    d = amp * unit
                    f = d if self._torque_level else self._mass_times(q, d)
                    forces[amp.tobytes()] = f
                out[:, i] -= f
        return self._add_friction(out, dq[:, None, :])

    def _pooled_inverse(
        self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray, inv_c: np.ndarray | None = None
    ) -> np.ndarray:
        """Scaled nominal arms: ``c·RNEA0(q, q̇, q̈)`` (``ABA0(τ/c)`` inverted), one batched call."""
        dyn = self._dynamics
        assert dyn is not None
        inv_c = self._inv_c[self._pooled] if inv_c is None else inv_c
        return dyn.inverse_dynamics(q, dq, ddq) / inv_c

    def _row_inverse(self, i: int, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """Arm ``i``'s own inverse dynamics at ``S`` states ``(S, n)`` (no ``f``, no friction)."""
        own = self._own[i]
        if isinstance(own, tuple):  # a payload: c·RNEA of the nominal arm carrying m/c
            model, data = own
            dyn = self._dynamics
            assert dyn is not None
            qc = dyn.robot.configuration(q) if self._continuous else q
            if q.shape[0] == 1:
                tau = pin.rnea(model, data, qc[0], dq[0], ddq[0])[None]
            else:  # a trajectory: one parallel loop over its states (a pool of this model)
                pool = self._pools.get(id(model))
                if pool is None:
                    pool = self._pools[id(model)] = pin.ModelPool(model, 1)
                tau = np.empty(q.shape)
                qc = np.ascontiguousarray(qc)
                pin.rneaInParallel(1, pool, qc.T, dq.T, ddq.T, tau.T)
            return tau / self._inv_c[i]
        truth = self._truth_of(i)
        return np.array([truth.inverse_dynamics(*s) for s in zip(q, dq, ddq, strict=True)])

    def _truth_of(self, i: int) -> NominalModel:
        """The true model of arm ``i`` that has a row function (its own, or the scaled nominal)."""
        row = i if self._kept is None else int(self._kept[i])
        truth = self.truths[row]
        if truth is not None:
            return truth
        c = self.draws[row].inertia_scale
        return self.nominal if c == 1.0 else ScaledModel(self.nominal, c - 1.0, c - 1.0)

    def _mass_times(self, q: np.ndarray, a: np.ndarray) -> np.ndarray:
        """``M0(q) a`` with the nominal ``M0`` (the acceleration-level disturbance), ``(S, n)``."""
        if self._dynamics is not None:
            return self._dynamics.mass_times(q, np.ascontiguousarray(np.broadcast_to(a, q.shape)))
        a = np.broadcast_to(a, q.shape)
        return np.array([self.nominal.mass_matrix(qi) @ ai for qi, ai in zip(q, a, strict=True)])

    def _add_friction(self, tau: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """``τ + b q̇ + f_c sgn(q̇)``: what the joints' friction takes away (``acceleration``)."""
        if self._friction:
            tau = tau + self._b * dq + self._fc * np.sign(dq)
        return tau
