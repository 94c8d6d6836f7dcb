"""The baselines behind the same interface: computed torque and PD + gravity, nominal model."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from .._validate import per_joint
from ..model import NominalModel
from .base import Controller, check_dt, check_model, torque_limit_of
from .gains import GainValue, gain_tuple

__all__ = ["ComputedTorque", "PDGravity"]


class ComputedTorque(Controller):
    """Computed torque with the nominal model: ``τ = M0 (q̈_d − kd ė − kp e) + h0``.

    Parameters
    ----------
    model : NominalModel
    kp, kd : float or (n,)
        Gains [1/s², 1/s]; the defaults ``ω_n = 10 rad/s``, critically damped.
    dt : float
        Control period [s].
    torque_limit : None, "urdf" or (n,)
        The actuators' symmetric limits [N·m]: the torque is clipped to them.
    """

    name: ClassVar[str] = "computed_torque"
    batch_axis: ClassVar[bool] = True

    def __init__(
        self,
        model: NominalModel,
        kp: GainValue = 100.0,
        kd: GainValue = 20.0,
        dt: float = 1e-3,
        torque_limit: object = None,
    ) -> None:
        self.model = check_model(self.name, model)
        self.n = int(model.n)
        self.dt = check_dt(dt)
        self.torque_limit = torque_limit_of(model, torque_limit)
        self.kp = per_joint("kp", gain_tuple("kp", kp, allow_zero=False), self.n)
        self.kd = per_joint("kd", gain_tuple("kd", kd, allow_zero=True), self.n)

    def reset(self) -> None:
        """Nothing to forget."""

    def describe(self) -> dict[str, Any]:
        """Controller and gains."""
        return {"controller": self.name, "kp": self.kp.tolist(), "kd": self.kd.tolist()}

    def torque(
        self,
        t: float,
        q: np.ndarray,
        dq: np.ndarray,
        q_d: np.ndarray,
        dq_d: np.ndarray,
        ddq_d: np.ndarray,
    ) -> np.ndarray:
        """``τ = rnea(q, q̇, q̈_d − kd ė − kp e)``, ``(n,)`` [N·m], clipped to the limits."""
        a = ddq_d - self.kd * (dq - dq_d) - self.kp * (q - q_d)
        tau = self.model.inverse_dynamics(q, dq, a)
        limit = self.torque_limit
        return tau if limit is None else np.clip(tau, -limit, limit)


class PDGravity(Controller):
    """PD plus nominal gravity compensation: ``τ = −Kp e − Kd ė + G0(q)``.

    Parameters
    ----------
    model : NominalModel
    kp, kd : float, (n,) or None
        Gains [N·m/rad, N·m·s/rad]. ``None`` (default) scales them with the robot at the
        first sample: ``Kp = ω² diag M0(q0)``, ``Kd = 2 ω diag M0(q0)`` with ``ω = 10 rad/s``,
        i.e. the computed-torque gains in torque units, so that PD + G is comparable on
        any arm without hand-tuning.
    dt : float
        Control period [s].
    torque_limit : None, "urdf" or (n,)
        The actuators' symmetric limits [N·m]: the torque is clipped to them.
    """

    name: ClassVar[str] = "pd_gravity"
    batch_axis: ClassVar[bool] = True
    omega = 10.0
    #: Attributes holding one row per run in a batch (gains scaled at each first sample).
    batch_state: ClassVar[tuple[str, ...]] = ("kp", "kd")

    def __init__(
        self,
        model: NominalModel,
        kp: GainValue | None = None,
        kd: GainValue | None = None,
        dt: float = 1e-3,
        torque_limit: object = None,
    ) -> None:
        self.model = check_model(self.name, model)
        self._nominal = model  # diag M0(q0) by CRBA, also when a batch replaces ``model``
        self.n = int(model.n)
        self.dt = check_dt(dt)
        self.torque_limit = torque_limit_of(model, torque_limit)
        self._kp_given = (
            None if kp is None else per_joint("kp", gain_tuple("kp", kp, allow_zero=False), self.n)
        )
        self._kd_given = (
            None if kd is None else per_joint("kd", gain_tuple("kd", kd, allow_zero=True), self.n)
        )
        self._zeros = np.zeros(self.n)
        self._zeros.setflags(write=False)
        self.reset()

    def reset(self) -> None:
        """Forget the gains scaled at the last first sample."""
        self.kp: np.ndarray | None = self._kp_given
        self.kd: np.ndarray | None = self._kd_given

    def describe(self) -> dict[str, Any]:
        """Controller and gains (``None``: scaled at the first sample)."""
        return {
            "controller": self.name,
            "kp": None if self._kp_given is None else self._kp_given.tolist(),
            "kd": None if self._kd_given is None else self._kd_given.tolist(),
            "omega": self.omega,
        }

    def scaled_gains(self, mass_diagonal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(Kp, Kd)``: the given gains, or ``ω² m`` and ``2 ω m`` of ``m = diag M0(q0)``.

        ``mass_diagonal`` is ``(..., n)`` [kg·m²] (a batch of runs gives a batch of gains).
        """
        kp = self.omega**2 * mass_diagonal if self._kp_given is None else self._kp_given
        kd = 2.0 * self.omega * mass_diagonal if self._kd_given is None else self._kd_given
        return kp, kd

    def torque(
        self,
        t: float,
        q: np.ndarray,
        dq: np.ndarray,
        q_d: np.ndarray,
        dq_d: np.ndarray,
        ddq_d: np.ndarray,
    ) -> np.ndarray:
        """``τ = −Kp e − Kd ė + G0(q)``, ``(..., n)`` [N·m] (B runs: ``(B, n)``), clipped."""
        kp, kd = self.kp, self.kd
        if kp is None or kd is None:
            m = (
                np.diag(self._nominal.mass_matrix(q))
                if q.ndim == 1
                else np.array([np.diag(self._nominal.mass_matrix(row)) for row in q])
            )
            kp, kd = self.kp, self.kd = self.scaled_gains(m)
        zero = self._zeros if q.ndim == 1 else np.zeros(q.shape)
        g = self.model.inverse_dynamics(q, zero, zero)  # G0(q) = h0(q, 0)
        tau = g - kp * (q - q_d) - kd * (dq - dq_d)
        limit = self.torque_limit
        return tau if limit is None else np.clip(tau, -limit, limit)
