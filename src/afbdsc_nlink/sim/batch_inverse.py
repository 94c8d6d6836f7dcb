"""τ*, the torque a perfect controller needs: the forward model of a BatchPlant inverted.

:class:`InverseDynamics` is a part of :class:`~afbdsc_nlink.sim.batch_plant.BatchPlant` (it
reads the arms as the forward model holds them); its docstring says how each uncertainty
enters, and each term here is that term inverted (``docs/design.md``, "Feasibility").
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from ..model import NominalModel, Payload, ScaledModel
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
    _payload_pool: Any
    _shape: Any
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

        :meth:`required_torque` at each time with every arm at the same state (to rounding),
        with what the arms share computed once per sample, so that the cost hardly grows
        with ``R``: ``RNEA0`` (a scaled arm's ``τ*`` is ``c`` times it); the torque ``P`` of
        a 1 kg payload alone (RNEA is linear in the inertias: the arm carrying ``m/c`` is
        ``RNEA0 + (m/c) P``); ``M0(q) s(t)``, ``s`` the disturbance's shape (each arm's
        force is its amplitude ``a`` times it). An arm with a true model of its own takes
        its own inverse dynamics. An arm's numbers depend on it alone: a study's row is
        its run's, to the bit.
        """
        q, dq, ddq = (np.ascontiguousarray(v, dtype=float) for v in (q, dq, ddq))
        times = np.asarray(times, dtype=float)
        R = self.x.shape[1]
        out = np.empty((q.shape[0], R, self.n))
        loaded = [i for i, own in enumerate(self._own) if isinstance(own, tuple)]
        if self._any_pooled or loaded:
            dyn = self._dynamics
            assert dyn is not None
            base = dyn.inverse_dynamics(q, dq, ddq)  # RNEA0, (K, n)
            if self._any_pooled:
                out[:, self._pooled] = base[:, None, :] / self._inv_c[self._pooled][None]
            if loaded:
                unit = self._payload_torque(q, dq, ddq) - base  # P: 1 kg at the flange
                for i in loaded:
                    draw = self.draws[self._row(i)]
                    carried = draw.payload / draw.inertia_scale
                    out[:, i] = (base + carried * unit) / self._inv_c[i]
        for i in np.flatnonzero(~self._pooled).tolist():
            if i not in loaded:
                out[:, i] = self._row_inverse(i, q, dq, ddq)
        if self._disturbed:
            shape = np.array([self._shape(float(t)) for t in times])  # s(t), (K, n)
            force = shape if self._torque_level else self._mass_times(q, shape)
            amp = np.array([self.draws[self._row(i)].disturbance for i in range(R)])
            out -= amp[None, :, None] * force[:, None, :]
        return self._add_friction(out, dq[:, None, :])

    def _payload_torque(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """RNEA of the nominal arm carrying 1 kg at the flange, ``(K, n)``, one parallel loop."""
        dyn = self._dynamics
        assert dyn is not None
        if self._payload_pool is None:
            one = dyn.robot.perturbed(1.0, Payload(1.0)).model
            self._payload_pool = pin.ModelPool(one, 1)
        qc = np.ascontiguousarray(dyn.robot.configuration(q)) if self._continuous else q
        out = np.empty(q.shape)
        pin.rneaInParallel(1, self._payload_pool, qc.T, dq.T, ddq.T, out.T)
        return out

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
            tau = np.array([pin.rnea(model, data, *s) for s in zip(qc, dq, ddq, strict=True)])
            return tau / self._inv_c[i]
        truth = self._truth_of(i)
        return np.array([truth.inverse_dynamics(*s) for s in zip(q, dq, ddq, strict=True)])

    def _row(self, i: int) -> int:
        """The index into ``draws`` of the current arm ``i``."""
        return i if self._kept is None else int(self._kept[i])

    def _truth_of(self, i: int) -> NominalModel:
        """The true model of arm ``i`` that has a row function (its own, or the scaled nominal)."""
        row = self._row(i)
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
