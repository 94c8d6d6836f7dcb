"""The four controllers for ``B`` runs at once, on ``(B, n)`` arrays.

:func:`batched` turns a controller object (built by
:func:`~afbdsc_nlink.control.make_controller` exactly as for one run) into a
:class:`BatchController` of the same law and parameters. The AFBDSC, BAFC and computed torque
run their own ``torque`` on ``(B, n)`` arrays (the law's functions of
:mod:`~afbdsc_nlink.control.law` have a batch axis); PD + gravity scales its gains per run.
The nominal dynamics come from a batched model (``M0 q̈ + h0`` for ``B`` states, e.g.
:class:`~afbdsc_nlink.model.batch.BatchDynamics`). Every run of a batch sees the same
reference and starts at the same time; a run that diverges is dropped with :meth:`keep`.
"""

from __future__ import annotations

import copy
from abc import ABC, abstractmethod
from typing import Any, Protocol

import numpy as np

from ..errors import InvalidInputError
from .afbdsc import AFBDSC
from .base import Controller
from .baselines import ComputedTorque, PDGravity
from .law import LawState

__all__ = ["BatchController", "BatchModel", "batched"]


class BatchModel(Protocol):
    """The nominal dynamics of ``B`` states at once, ``(B, n)`` arrays."""

    def inverse_dynamics(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """``M0(q) q̈ + h0(q, q̇)``, ``(B, n)`` [N·m]."""
        ...

    def gravity_torque(self, q: np.ndarray) -> np.ndarray:
        """``G0(q)``, ``(B, n)`` [N·m]."""
        ...


class BatchController(ABC):
    """A controller stepping ``B`` runs together: ``torque`` maps ``(B, n)`` states to torques."""

    name: str
    n: int
    dt: float

    @abstractmethod
    def reset(self, batch: int) -> None:
        """Start ``batch`` runs afresh (θ = 0, filters restarted)."""

    @abstractmethod
    def torque(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        q_d: np.ndarray,
        dq_d: np.ndarray,
        ddq_d: np.ndarray,
    ) -> np.ndarray:
        """Torques ``(B, n)`` [N·m] of states ``q``, ``dq`` ``(B, n)``, the reference ``(n,)``."""

    @abstractmethod
    def keep(self, rows: np.ndarray) -> None:
        """Keep only the runs at ``rows`` (indices into the current batch), in that order."""

    def theta_norm(self) -> np.ndarray:
        """``‖θ‖`` of every run, ``(B,)`` (0 for a controller without weights)."""
        return np.zeros(self._batch)

    _batch: int = 0


def _on_batches(controller: Controller, model: BatchModel) -> Any:
    """A shallow copy of ``controller`` whose nominal model is the batched one.

    Its own ``torque`` then runs on ``(B, n)`` arrays: the same code, the same law, as one run
    (the AFBDSC's equations and the computed torque are array functions of the state).
    """
    single = copy.copy(controller)
    single.model = model  # type: ignore[attr-defined, assignment]
    return single


class _BatchLaw(BatchController):
    """AFBDSC / BAFC: the controller's own ``torque`` with a ``(B, ...)`` law state."""

    def __init__(self, controller: AFBDSC, model: BatchModel) -> None:
        self.name = controller.name
        self.n = controller.n
        self.dt = controller.dt
        self._law: AFBDSC = _on_batches(controller, model)
        self._law.state = LawState.zeros(controller.params, (0,))

    @property
    def state(self) -> LawState:
        """The law's state of every run of the batch."""
        return self._law.state

    def reset(self, batch: int) -> None:
        self._batch = batch
        self._law.state = LawState.zeros(self._law.params, (batch,))

    def torque(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        q_d: np.ndarray,
        dq_d: np.ndarray,
        ddq_d: np.ndarray,
    ) -> np.ndarray:
        return self._law.torque(0.0, q, dq, q_d, dq_d, ddq_d)  # eqs. 3, 16–26 (t unused)

    def keep(self, rows: np.ndarray) -> None:
        st = self._law.state
        st.alpha = st.alpha[rows]
        st.dq_prev = st.dq_prev[rows]
        st.theta = np.ascontiguousarray(st.theta[rows])
        st.s = st.s[rows]
        st.u = st.u[rows]
        self._batch = len(rows)

    def theta_norm(self) -> np.ndarray:
        theta = self._law.state.theta.reshape(self._batch, -1)
        return np.sqrt(np.einsum("ij,ij->i", theta, theta))


class _BatchComputedTorque(BatchController):
    """``τ = M0 (q̈_d − kd ė − kp e) + h0`` for every run: ComputedTorque's own ``torque``."""

    def __init__(self, controller: ComputedTorque, model: BatchModel) -> None:
        self.name, self.n, self.dt = controller.name, controller.n, controller.dt
        self._single: ComputedTorque = _on_batches(controller, model)

    def reset(self, batch: int) -> None:
        self._batch = batch

    def torque(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        q_d: np.ndarray,
        dq_d: np.ndarray,
        ddq_d: np.ndarray,
    ) -> np.ndarray:
        return self._single.torque(0.0, q, dq, q_d, dq_d, ddq_d)

    def keep(self, rows: np.ndarray) -> None:
        self._batch = len(rows)


class _BatchPDGravity(BatchController):
    """``τ = −Kp e − Kd ė + G0(q)``; gains scaled per run at its first sample when not given."""

    def __init__(self, controller: PDGravity, model: BatchModel) -> None:
        self.name, self.n, self.dt = controller.name, controller.n, controller.dt
        self._single = controller
        self.model = model
        self.kp: np.ndarray | None = None
        self.kd: np.ndarray | None = None

    def reset(self, batch: int) -> None:
        self._batch = batch
        self.kp = self.kd = None

    def torque(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        q_d: np.ndarray,
        dq_d: np.ndarray,
        ddq_d: np.ndarray,
    ) -> np.ndarray:
        kp, kd = self.kp, self.kd
        if kp is None or kd is None:  # as PDGravity: diag M0(q0) of each run, by CRBA
            m = np.array([np.diag(self._single.model.mass_matrix(row)) for row in q])
            kp, kd = self.kp, self.kd = self._single.scaled_gains(m)
        return self.model.gravity_torque(q) - kp * (q - q_d) - kd * (dq - dq_d)

    def keep(self, rows: np.ndarray) -> None:
        self._batch = len(rows)
        if self.kp is not None and self.kp.ndim == 2:
            self.kp = self.kp[rows]
        if self.kd is not None and self.kd.ndim == 2:
            self.kd = self.kd[rows]


def batched(controller: Controller, model: BatchModel) -> BatchController:
    """The batched form of one of the four controllers, with its parameters.

    Parameters
    ----------
    controller : AFBDSC, BAFC, ComputedTorque or PDGravity
        Built on the nominal model as for one run (its state is not used).
    model : BatchModel
        The same nominal model, for ``(B, n)`` states.

    Raises
    ------
    InvalidInputError
        For a controller of another class (a user's own has no batched form).
    """
    if isinstance(controller, AFBDSC):
        return _BatchLaw(controller, model)
    if isinstance(controller, ComputedTorque):
        return _BatchComputedTorque(controller, model)
    if isinstance(controller, PDGravity):
        return _BatchPDGravity(controller, model)
    raise InvalidInputError(
        f"{type(controller).__name__} has no batched form; a sweep runs afbdsc, bafc, "
        "computed_torque and pd_gravity"
    )
