"""The four controllers for ``B`` runs at once, on ``(B, n)`` arrays.

:func:`batched` turns a controller object (built by
:func:`~afbdsc_nlink.control.make_controller` exactly as for one run) into a
:class:`BatchController` of the same law and parameters. The AFBDSC, BAFC and computed torque
run their own ``torque`` on ``(B, n)`` arrays (the law's functions of
:mod:`~afbdsc_nlink.control.law` have a batch axis), and so does PD + gravity (its gains
scaled per run). :class:`SingleController` is a controller object as a batch of one: the
simulation loop steps one run or many the same way.
The nominal dynamics come from a batched model (``M0 q̈ + h0`` for ``B`` states, e.g.
:class:`~afbdsc_nlink.model.batch.BatchDynamics`). Every run of a batch sees the same
reference and starts at the same time; a run that diverges is dropped with :meth:`keep`.
"""

from __future__ import annotations

import copy
import math
from abc import ABC, abstractmethod
from typing import Any, Protocol

import numpy as np

from ..errors import InvalidInputError
from .afbdsc import AFBDSC
from .base import Controller, ReferenceSample
from .law import LawState

__all__ = ["BatchController", "BatchModel", "SingleController", "batched"]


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
        t: float,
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
        t: float,
        q: np.ndarray,
        dq: np.ndarray,
        q_d: np.ndarray,
        dq_d: np.ndarray,
        ddq_d: np.ndarray,
    ) -> np.ndarray:
        return self._law.torque(t, q, dq, q_d, dq_d, ddq_d)  # eqs. 3, 16–26

    def keep(self, rows: np.ndarray) -> None:
        self._law.state.keep(rows)
        self._batch = len(rows)

    def theta_norm(self) -> np.ndarray:
        theta = self._law.state.theta.reshape(self._law.state.theta.shape[0], -1)
        # One dot product per run, as AFBDSC.theta_norm: the same bits as the run alone.
        return np.array([math.sqrt(float(np.vdot(row, row))) for row in theta])


class _BatchBaseline(BatchController):
    """A ``batch_axis`` controller (computed torque, PD + gravity): its own ``torque`` on B runs.

    Per-run state (PD + gravity's gains scaled at each run's first sample) lives in the
    attributes the class names in ``batch_state``, ``(B, n)`` once set.
    """

    def __init__(self, controller: Controller, model: BatchModel) -> None:
        self.name, self.n, self.dt = controller.name, controller.n, controller.dt
        self._single: Any = _on_batches(controller, model)
        self._rows = type(controller).batch_state

    def reset(self, batch: int) -> None:
        self._batch = batch
        self._single.reset()

    def torque(
        self,
        t: float,
        q: np.ndarray,
        dq: np.ndarray,
        q_d: np.ndarray,
        dq_d: np.ndarray,
        ddq_d: np.ndarray,
    ) -> np.ndarray:
        return self._single.torque(t, q, dq, q_d, dq_d, ddq_d)

    def keep(self, rows: np.ndarray) -> None:
        self._batch = len(rows)
        for name in self._rows:
            value = getattr(self._single, name)
            if isinstance(value, np.ndarray) and value.ndim == 2:
                setattr(self._single, name, value[rows])

    def theta_norm(self) -> np.ndarray:
        """``‖θ‖`` of every run: the class's ``theta_norms()`` if it adapts, else zeros."""
        norms = getattr(self._single, "theta_norms", None)
        return np.zeros(self._batch) if norms is None else np.asarray(norms())


class SingleController(BatchController):
    """One controller object as a batch of one: how a single run enters the loop.

    Its own ``torque`` runs on the ``(n,)`` state (``step``, with its checks, if a subclass
    overrides it), so after the run the object holds the run's final state, as on a real
    arm. The first torque is checked once: a float ``(n,)`` array.
    """

    def __init__(self, controller: Controller) -> None:
        self.controller = controller
        self.name, self.n, self.dt = controller.name, controller.n, controller.dt
        # Ours are "check, then torque()": the loop checks its state and reference in bulk.
        self._law = controller.torque if type(controller).step is Controller.step else None
        self._checked = False
        self._theta = np.zeros(1)

    def reset(self, batch: int) -> None:
        """Reset the controller object (one run)."""
        if batch != 1:
            raise InvalidInputError(f"a controller object steps one run, not {batch}")
        self._batch = 1
        self._checked = False
        self.controller.reset()

    def torque(
        self,
        t: float,
        q: np.ndarray,
        dq: np.ndarray,
        q_d: np.ndarray,
        dq_d: np.ndarray,
        ddq_d: np.ndarray,
    ) -> np.ndarray:
        """The object's torque of the one run, ``(1, n)``."""
        if self._law is not None:
            tau = self._law(t, q[0], dq[0], q_d, dq_d, ddq_d)
        else:
            tau = self.controller.step(t, q[0], dq[0], ReferenceSample(q_d, dq_d, ddq_d))
        if not self._checked:
            n = self.n
            if not (isinstance(tau, np.ndarray) and tau.shape == (n,) and tau.dtype.kind == "f"):
                raise InvalidInputError(
                    f"{type(self.controller).__name__}.torque must return a float array of "
                    f"shape ({n},), got {type(tau).__name__} {getattr(tau, 'shape', '')}"
                )
            self._checked = True
        return tau[None]

    def keep(self, rows: np.ndarray) -> None:
        """Drop the run (``rows`` empty) or keep it."""
        self._batch = len(rows)

    def theta_norm(self) -> np.ndarray:
        """``‖θ‖`` of the object, ``(1,)`` (``(0,)`` once dropped)."""
        if not self._batch:
            return np.zeros(0)
        self._theta[0] = self.controller.theta_norm()  # a buffer: the loop copies it
        return self._theta


def batched(controller: Controller, model: BatchModel) -> BatchController:
    """The batched form of a controller, with its parameters.

    The AFBDSC and BAFC step a law state of ``B`` runs; any controller whose class sets
    ``batch_axis`` (computed torque, PD + gravity, a new one of yours) runs its own ``torque``
    on ``(B, n)`` arrays.

    Parameters
    ----------
    controller : Controller
        Built on the nominal model as for one run (its state is not used).
    model : BatchModel
        The same nominal model, for ``(B, n)`` states.

    Raises
    ------
    InvalidInputError
        For a controller whose class has no batched form (no ``batch_axis``).
    """
    if isinstance(controller, AFBDSC):
        return _BatchLaw(controller, model)
    if type(controller).batch_axis:
        return _BatchBaseline(controller, model)
    raise InvalidInputError(
        f"{type(controller).__name__} has no batched form (its class sets no batch_axis: its "
        "torque does not take (B, n) states); a sweep cannot run it"
    )
