"""The uncertain plant of eq. 2: a true arm that differs from the nominal model, plus d(t).

Two kinds of model error:

* **scaled nominal** (the paper's): ``ΔM = δM·M0`` and ``Δh = δh·h0``, so the true plant is
  ``(1 + δM) M0 q̈ + (1 + δh) h0 = τ + f``. With ``δM = δh = δ`` it is the same arm with every
  inertia scaled by ``1 + δ`` and the forward dynamics is one ABA call.
* **perturbed URDF**: any other :class:`NominalModel` as the truth, e.g.
  ``robot.perturbed(inertia_scale=1.3, payload=Payload(2.0))``.

The external disturbance is either at the acceleration level, as in the paper
(``d(t)``, so ``f = M0(q) d``, evaluated inside the integrator at every RK4 stage), or a
torque ``f(t)`` [N·m].
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from typing import Literal

import numpy as np
import pinocchio as pin

from .errors import InvalidInputError
from .robot import NominalModel, Robot

__all__ = ["SineDisturbance", "UncertainPlant"]

Disturbance = Callable[[float], np.ndarray]


def _direct_calls(
    model: NominalModel,
) -> tuple[Callable[..., np.ndarray], Callable[[np.ndarray], np.ndarray]]:
    """``(forward_dynamics, mass_matrix)`` of a model, as direct Pinocchio calls if possible.

    For a :class:`Robot` the wrappers' Python frames are skipped: ABA is called on the robot's
    own ``pin.Data``, and ``M0(q)`` is CRBA's matrix as returned, when this Pinocchio already
    returns it symmetric (probed once by ``Robot``; then it equals ``Robot.mass_matrix``
    bit for bit). Any other model keeps its methods.
    """
    if not isinstance(model, Robot):
        return model.forward_dynamics, model.mass_matrix
    fd = functools.partial(pin.aba, model.model, model.data)
    crba = functools.partial(pin.crba, model.model, model.data)
    return fd, (crba if model._crba_symmetric else model.mass_matrix)


def _remember_last(fn: Disturbance) -> Disturbance:
    """``fn(t)``, evaluated once per distinct ``t`` in a row.

    RK4 asks for ``d`` twice at ``t + h/2``, and at ``t + h`` where the next step starts; for a
    pure function of time (our :class:`SineDisturbance`) the repeat calls are skipped. The
    array returned is shared between those calls and must not be modified.
    """
    last_t = [math.nan]
    last_d: list[np.ndarray] = []

    def remembered(t: float) -> np.ndarray:
        if t != last_t[0]:
            last_d[:] = [fn(t)]
            last_t[0] = t
        return last_d[0]

    return remembered


class SineDisturbance:
    """``d_i(t) = amplitude_i sin(ω t + phase_i)``; the paper's: ``SineDisturbance(0.5, 2.0, n=2)``.

    Parameters
    ----------
    amplitude : float or (n,)
        Amplitude per joint [rad/s² at the acceleration level, N·m at the torque level].
    frequency : float
        Angular frequency ω [rad/s].
    phase : float or (n,)
        Phase per joint [rad].
    n : int
        Number of joints.
    """

    def __init__(
        self,
        amplitude: float | Sequence[float],
        frequency: float = 2.0,
        phase: float | Sequence[float] = 0.0,
        n: int | None = None,
    ) -> None:
        amp = np.atleast_1d(np.asarray(amplitude, dtype=float))
        ph = np.atleast_1d(np.asarray(phase, dtype=float))
        size = n if n is not None else max(amp.size, ph.size)
        if amp.size not in (1, size) or ph.size not in (1, size):
            raise InvalidInputError(
                f"disturbance amplitude and phase must have 1 or {size} values, got "
                f"{amp.size} and {ph.size}"
            )
        if not (np.all(np.isfinite(amp)) and np.all(np.isfinite(ph)) and math.isfinite(frequency)):
            raise InvalidInputError("disturbance amplitude, phase and frequency must be finite")
        self.n = int(size)
        self.amplitude = np.broadcast_to(amp, (size,)).copy()
        self.phase = np.broadcast_to(ph, (size,)).copy()
        self.frequency = float(frequency)

    def __call__(self, t: float) -> np.ndarray:
        """Return ``d(t)``, ``(n,)``."""
        return self.amplitude * np.sin(self.frequency * t + self.phase)

    def __repr__(self) -> str:
        return f"SineDisturbance(amplitude={self.amplitude}, frequency={self.frequency})"


class UncertainPlant:
    """The true arm of eq. 2, integrated by the simulator.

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
    """

    def __init__(
        self,
        nominal: NominalModel,
        delta_m: float = 0.0,
        delta_h: float = 0.0,
        true_model: NominalModel | None = None,
        disturbance: Disturbance | None = None,
        disturbance_level: Literal["acceleration", "torque"] = "acceleration",
    ) -> None:
        for label, value in (("delta_m", delta_m), ("delta_h", delta_h)):
            if not (math.isfinite(value) and value > -1.0):
                raise InvalidInputError(f"{label} must be finite and > -1, got {value}")
        if disturbance_level not in ("acceleration", "torque"):
            raise InvalidInputError(
                f"disturbance_level must be 'acceleration' or 'torque', got {disturbance_level!r}"
            )
        if disturbance is not None and not callable(disturbance):
            raise InvalidInputError(
                f"disturbance must be a callable t -> (n,), got {type(disturbance).__name__}"
            )
        self.nominal = nominal
        self.n = int(nominal.n)
        if true_model is not None and int(true_model.n) != self.n:
            raise InvalidInputError(
                f"true_model has n = {true_model.n} joints, the nominal model has {self.n}"
            )
        self.delta_m = float(delta_m)
        self.delta_h = float(delta_h)
        self.true_model = true_model
        self.disturbance = disturbance
        self.disturbance_level = disturbance_level
        if disturbance is not None:
            d0 = np.asarray(disturbance(0.0), dtype=float)
            if d0.shape != (self.n,):
                raise InvalidInputError(
                    f"disturbance(t) must return shape ({self.n},), got {d0.shape}"
                )
        self.acceleration = self._build()

    def _build(self) -> Callable[[float, np.ndarray, np.ndarray, np.ndarray], np.ndarray]:
        """Specialise ``acceleration(t, q, q̇, τ) -> q̈`` to the configuration (no branches)."""
        nominal = self.nominal
        fd, mass = _direct_calls(nominal)
        dist = self.disturbance
        if isinstance(dist, SineDisturbance):  # pure in t; a user's callable may not be
            dist = _remember_last(dist)
        torque_level = self.disturbance_level == "torque"
        true = self.true_model
        if true is not None:
            fd_true, _ = _direct_calls(true)
            if dist is None:
                return lambda t, q, dq, tau: fd_true(q, dq, tau)
            if torque_level:
                return lambda t, q, dq, tau: fd_true(q, dq, tau + dist(t))
            return lambda t, q, dq, tau: fd_true(q, dq, tau + mass(q) @ dist(t))

        c = 1.0 / (1.0 + self.delta_m)
        if self.delta_m == self.delta_h:
            # (1+δ)(M0 q̈ + h0) = τ + f  ⇒  q̈ = ABA(q, q̇, τ/(1+δ)) [+ d/(1+δ)].
            if dist is None:
                if c == 1.0:
                    return lambda t, q, dq, tau: fd(q, dq, tau)
                return lambda t, q, dq, tau: fd(q, dq, c * tau)
            if torque_level:
                return lambda t, q, dq, tau: fd(q, dq, c * (tau + dist(t)))
            return lambda t, q, dq, tau: fd(q, dq, c * tau) + c * dist(t)
        # (1+δM) M0 q̈ + (1+δh) h0 = τ + f
        # ⇒ q̈ = ABA(q, q̇, (τ + f + (δM − δh) h0)/(1+δM)).
        dd = self.delta_m - self.delta_h
        nle = nominal.nonlinear_effects
        if dist is None:
            return lambda t, q, dq, tau: fd(q, dq, c * (tau + dd * nle(q, dq)))
        if torque_level:
            return lambda t, q, dq, tau: fd(q, dq, c * (tau + dist(t) + dd * nle(q, dq)))
        return lambda t, q, dq, tau: fd(q, dq, c * (tau + dd * nle(q, dq))) + c * dist(t)

    def __repr__(self) -> str:
        truth = (
            f"true_model={self.true_model!r}"
            if self.true_model is not None
            else f"delta_m={self.delta_m}, delta_h={self.delta_h}"
        )
        return f"UncertainPlant({truth}, disturbance={self.disturbance!r})"
