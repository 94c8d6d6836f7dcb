"""A robot's dynamics for ``B`` states at once: Pinocchio's ``ModelPool`` and its parallel loops.

:class:`BatchDynamics` evaluates RNEA (``M0 q̈ + h0``), the gravity torque and ABA
(``M0⁻¹ (τ − h0)``) of one :class:`~afbdsc_nlink.model.Robot` on ``(B, n)`` arrays, by
``pin.rneaInParallel`` / ``pin.abaInParallel`` over column batches. Our arrays are
C-ordered ``(B, n)``; their transpose is the F-ordered ``(n, B)`` batch Pinocchio wants, so no
copy is made. One thread by default: a sweep parallelises over processes, which scales on this
kind of machine where OpenMP threads on two cores do not.

Each run's numbers are those of the one-state algorithms bit for bit: RNEA, and ABA in the
convention :data:`ABA_CONVENTION` (Pinocchio's batched ABA works in the world frame; its
one-state ``pin.aba`` defaults to the local one, which rounds differently). One state
(``B = 1``) takes the one-state calls (ABA, and RNEA for ``M0 a``), which cost less than a
parallel loop of one.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from ..errors import InvalidInputError
from .robot import Robot
from .robot_dynamics import ABA_CONVENTION

__all__ = ["ABA_CONVENTION", "BatchDynamics"]


class BatchDynamics:
    """RNEA, gravity and ABA of one robot for ``B`` states at once.

    Parameters
    ----------
    robot : Robot
        The model (its current inertias and gravity are copied into the pool).
    threads : int
        OpenMP threads of Pinocchio's parallel loops (default 1).
    """

    def __init__(self, robot: Robot, threads: int = 1) -> None:
        if not isinstance(robot, Robot):
            raise InvalidInputError(
                f"BatchDynamics needs a Robot (load_robot), got {type(robot).__name__}"
            )
        self.robot = robot
        self.n = robot.n
        self.threads = int(threads)
        self._continuous = robot.model.nq != robot.model.nv
        self._build()

    def _build(self) -> None:
        model = self.robot.model
        self._pool = pin.ModelPool(model, self.threads)
        weightless = pin.Model(model)
        weightless.gravity.linear = np.zeros(3)
        self._pool0 = pin.ModelPool(weightless, self.threads)  # M0 a = rnea(q, 0, a) without g
        self._model, self._data = model, model.createData()
        self._model0, self._data0 = weightless, weightless.createData()
        self._still = np.zeros(model.nv)  # q̇ = 0 of one state
        self._zero_cache: dict[tuple[int, ...], np.ndarray] = {}

    def __getstate__(self) -> dict[str, Any]:
        return {"robot": self.robot, "threads": self.threads}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(state["robot"], state["threads"])  # type: ignore[misc]

    def _q(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio's configurations ``(nq, B)`` of angles ``(B, n)``."""
        if self._continuous:
            return np.ascontiguousarray(self.robot.configuration(q)).T  # type: ignore[attr-defined]
        return q.T

    def inverse_dynamics(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """``M0(q) q̈ + h0(q, q̇)`` by RNEA, ``(B, n)`` [N·m]."""
        out = np.empty(q.shape)
        pin.rneaInParallel(self.threads, self._pool, self._q(q), dq.T, ddq.T, out.T)
        return out

    def _zeros(self, shape: tuple[int, ...]) -> np.ndarray:
        """A read-only array of zeros of ``shape``, made once per shape."""
        zero = self._zero_cache.get(shape)
        if zero is None:
            zero = np.zeros(shape)
            zero.setflags(write=False)
            self._zero_cache[shape] = zero
        return zero

    def gravity_torque(self, q: np.ndarray) -> np.ndarray:
        """``G0(q) = h0(q, 0)``, ``(B, n)`` [N·m]."""
        zero = self._zeros(q.shape)
        out = np.empty(q.shape)
        pin.rneaInParallel(self.threads, self._pool, self._q(q), zero.T, zero.T, out.T)
        return out

    def mass_times(self, q: np.ndarray, a: np.ndarray) -> np.ndarray:
        """``M0(q) a`` (RNEA at zero velocity and gravity), ``(B, n)``."""
        if q.shape[0] == 1:  # one state: pin.rnea (the same bits, less overhead)
            qc = self._q(q).T
            return pin.rnea(self._model0, self._data0, qc[0], self._still, a[0])[None]
        zero = self._zeros(q.shape)
        out = np.empty(q.shape)
        pin.rneaInParallel(self.threads, self._pool0, self._q(q), zero.T, a.T, out.T)
        return out

    def forward_dynamics(self, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """``M0(q)⁻¹ (τ − h0(q, q̇))`` by ABA, ``(B, n)`` [rad/s²]."""
        if q.shape[0] == 1:  # one state: pin.aba (the same bits, less overhead)
            qc = self._q(q).T
            return pin.aba(self._model, self._data, qc[0], dq[0], tau[0], ABA_CONVENTION)[None]
        out = np.empty(q.shape)
        pin.abaInParallel(self.threads, self._pool, self._q(q), dq.T, tau.T, out.T)
        return out
