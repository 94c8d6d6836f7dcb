"""The plant: the true arm of eq. 2 that a controller drives, behind one protocol.

:class:`Plant` follows dm_control's ``Physics``: ``reset(q0, dq0)``, ``step(t, tau, dt)``
(one integration step of ``dt`` with the torque held) and the ``state`` ``[q; q̇]``. The
simulator owns the sub-steps and knows nothing else of the plant, so a second physics engine
is one new module implementing it.

:class:`UncertainPlant` is ours: a true :class:`~afbdsc_nlink.model.NominalModel`
integrated by :class:`~afbdsc_nlink.sim.integrators.RK4`, plus an external disturbance.
Two kinds of model error:

* **scaled nominal** (the paper's): ``ΔM = δM·M0`` and ``Δh = δh·h0``, the model
  :class:`~afbdsc_nlink.model.ScaledModel`; with ``δM = δh = δ`` it is the same arm with every
  inertia scaled by ``1 + δ`` and the forward dynamics is one ABA call;
* **any true model**, e.g. ``robot.perturbed(inertia_scale=1.3, payload=Payload(2.0))``.

The disturbance is at the acceleration level as in the paper (``d(t)``, so ``f = M0(q) d``
with the *nominal* ``M0``, evaluated at every RK4 stage), or a torque ``f(t)`` [N·m]; the
joints may have viscous and Coulomb friction (:class:`~afbdsc_nlink.sim.uncertainty.Friction`).
"""

from __future__ import annotations

from typing import Any, Literal, Protocol, runtime_checkable

import numpy as np

from .._validate import choice, vector
from ..errors import InvalidInputError
from ..model import NominalModel, ScaledModel
from .disturbance import CheckedDisturbance, Disturbance, RememberLast, SineDisturbance
from .integrators import RK4
from .uncertainty import Friction, friction_parts

__all__ = ["Plant", "UncertainPlant"]


@runtime_checkable
class Plant(Protocol):
    """A simulated arm with ``n`` joints that a controller's torque drives."""

    @property
    def n(self) -> int:
        """Number of joints."""
        ...

    @property
    def state(self) -> np.ndarray:
        """``[q; q̇]`` ``(2n,)`` [rad, rad/s]; a new array after every step (callers may keep it)."""
        ...

    def reset(self, q0: np.ndarray, dq0: np.ndarray) -> None:
        """Put the arm at ``q0``, ``q̇0`` ``(n,)``."""
        ...

    def step(self, t: float, tau: np.ndarray, dt: float) -> None:
        """Advance from ``t`` to ``t + dt`` [s] with the torque ``tau`` ``(n,)`` [N·m] held."""
        ...


class UncertainPlant:
    """The true arm of eq. 2, integrated by classic RK4 (a :class:`Plant`).

    Parameters
    ----------
    nominal : NominalModel
        The controller's model ``M0``, ``h0``.
    delta_m, delta_h : float
        Relative model errors ``ΔM = δM M0``, ``Δh = δh h0`` (> −1). Ignored if ``true_model``
        is given.
    true_model : NominalModel, optional
        The true arm (e.g. a perturbed copy of the URDF), replacing the scaled nominal.
    disturbance : callable t -> (n,), optional
        External disturbance.
    disturbance_level : {"acceleration", "torque"}
        ``acceleration``: ``f = M0(q) d(t)`` (the paper's ``d = M0⁻¹ f``); ``torque``: ``f = d(t)``.
    friction : Friction or (viscous, coulomb), optional
        Joint friction ``−b q̇ − f_c sgn(q̇)`` added to the torque at every RK4 stage.
    """

    def __init__(
        self,
        nominal: NominalModel,
        delta_m: float = 0.0,
        delta_h: float = 0.0,
        true_model: NominalModel | None = None,
        disturbance: Disturbance | None = None,
        disturbance_level: Literal["acceleration", "torque"] = "acceleration",
        friction: Friction | tuple[float, float] | None = None,
    ) -> None:
        choice("disturbance_level", disturbance_level, ("acceleration", "torque"))
        if disturbance is not None and not callable(disturbance):
            raise InvalidInputError(
                f"disturbance must be a callable t -> (n,), got {type(disturbance).__name__}"
            )
        self.nominal = nominal
        self._n = int(nominal.n)
        if true_model is not None and int(true_model.n) != self._n:
            raise InvalidInputError(
                f"true_model has n = {true_model.n} joints, the nominal model has {self._n}"
            )
        truth: NominalModel
        if true_model is not None:
            truth = true_model
        else:
            scaled = ScaledModel(nominal, delta_m, delta_h)  # validates δM, δh > −1
            truth = nominal if scaled.delta_m == 0.0 == scaled.delta_h else scaled
        self.delta_m = float(delta_m)
        self.delta_h = float(delta_h)
        self.true_model = true_model
        #: The model integrated: ``true_model``, the scaled nominal, or the nominal itself.
        self.truth = truth
        self.disturbance = disturbance
        self.disturbance_level = disturbance_level
        self.friction = friction
        self._friction = friction_parts(friction, self._n)
        if disturbance is not None:
            CheckedDisturbance(disturbance, self._n)(0.0)  # the shape, type and arity, now
        self._integrator = RK4(self._n)
        self._x = np.zeros(2 * self._n)
        self._bind()

    # --- the acceleration q̈(t, q, q̇, τ) of the true arm ---------------------------------
    def _bind(self) -> None:
        """Pick the acceleration for this configuration once (no branch per call)."""
        dist = self.disturbance
        # Ours is a pure, validated function of t: evaluated once per distinct time. A user's
        # function is checked at every call (shape, type, finite), naming it when it fails.
        self._dist: Any = (
            RememberLast(dist)
            if isinstance(dist, SineDisturbance)
            else (None if dist is None else CheckedDisturbance(dist, self._n))
        )
        truth = self.truth
        if dist is None:
            self._accel = self._free
        elif self.disturbance_level == "torque":
            self._accel = self._torque_disturbed
        elif truth is self.nominal:
            self._c = 1.0  # M⁻¹ M0 = 1: f = M0 d is q̈ += d exactly
            self._accel = self._scaled_disturbed
        elif isinstance(truth, ScaledModel) and truth.base is self.nominal:
            self._c = truth.c  # M = (1 + δM) M0: M⁻¹ f = d / (1 + δM) exactly
            self._accel = self._scaled_disturbed
        else:
            self._accel = self._disturbed  # any true model: f = M0(q) d through its ABA
        if self._friction is not None:
            self._rigid = self._accel
            self._accel = self._with_friction

    def _with_friction(
        self, t: float, q: np.ndarray, dq: np.ndarray, tau: np.ndarray
    ) -> np.ndarray:
        b, fc = self._friction  # type: ignore[misc]
        return self._rigid(t, q, dq, tau - b * dq - fc * np.sign(dq))

    def _free(self, t: float, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        return self.truth.forward_dynamics(q, dq, tau)

    def _torque_disturbed(
        self, t: float, q: np.ndarray, dq: np.ndarray, tau: np.ndarray
    ) -> np.ndarray:
        return self.truth.forward_dynamics(q, dq, tau + self._dist(t))

    def _scaled_disturbed(
        self, t: float, q: np.ndarray, dq: np.ndarray, tau: np.ndarray
    ) -> np.ndarray:
        return self.truth.forward_dynamics(q, dq, tau) + self._c * self._dist(t)

    def _disturbed(self, t: float, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        return self.truth.forward_dynamics(q, dq, tau + self.nominal.mass_matrix(q) @ self._dist(t))

    def acceleration(self, t: float, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """``q̈`` of the true arm at ``(q, q̇)`` under ``τ`` and the disturbance at ``t``."""
        return self._accel(t, q, dq, tau)

    # --- the Plant protocol -----------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of joints."""
        return self._n

    @property
    def state(self) -> np.ndarray:
        """``[q; q̇]`` ``(2n,)``."""
        return self._x

    def reset(self, q0: np.ndarray, dq0: np.ndarray) -> None:
        """Put the arm at ``q0``, ``q̇0``."""
        n = self._n
        self._x = np.concatenate((vector("q0", q0, n, broadcast=False),
                                  vector("dq0", dq0, n, broadcast=False)))  # fmt: skip
        if isinstance(self._dist, RememberLast):
            self._dist = RememberLast(self._dist.fn)

    def step(self, t: float, tau: np.ndarray, dt: float) -> None:
        """One RK4 step of ``dt`` from ``t`` with ``tau`` held."""
        self._x = self._integrator.step(self._accel, t, self._x, dt, tau)

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state.pop("_accel", None)  # bound methods: chosen again on unpickling
        state.pop("_rigid", None)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        dist = self._dist
        self._bind()
        self._dist = dist  # keep the cache as it was

    def __repr__(self) -> str:
        truth = (
            f"true_model={self.true_model!r}"
            if self.true_model is not None
            else f"delta_m={self.delta_m}, delta_h={self.delta_h}"
        )
        extra = "" if self.friction is None else f", friction={self.friction!r}"
        return f"UncertainPlant({truth}, disturbance={self.disturbance!r}{extra})"
