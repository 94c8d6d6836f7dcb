"""Sliding-mode control with a boundary layer on the nominal model: a baseline, not the paper.

Per control sample, with ``e = q − q_d`` (Slotine and Li's surface, the same as
:mod:`~afbdsc_nlink.control.slotine_li`):

* ``q̇_r = q̇_d − Λ e``, ``q̈_r = q̈_d − Λ ė``, ``s = ė + Λ e``
* ``τ = M0 q̈_r + C0(q, q̇) q̇_r + g0 − K sat(s / φ)`` with ``K = k M0(q)``: the robust term
  is an acceleration ``k sat(s/φ)`` [rad/s²] through the nominal inertia. A diagonal
  ``K = k diag M0`` is not enough on a real arm: on Panda ``M0⁻¹ diag M0`` has an eigenvalue of
  77 at its home pose, and the layer's linear loop ``ṡ = −M⁻¹ K s / φ`` is then unstable at
  1 kHz for any ``k/φ`` above 26 1/s (forward Euler needs ``dt · 77 k/φ < 2``).

``τ`` is three RNEA calls: ``rnea(q, 0, q̈_r − k sat(s/φ))`` and, because the Christoffel
``C`` is symmetric (``C(q, a) b = C(q, b) a``), ``C0(q, q̇) q̇_r = ¼ [rnea(q, q̇ + q̇_r, 0) −
rnea(q, q̇ − q̇_r, 0)]`` (gravity cancels): any :class:`~afbdsc_nlink.model.NominalModel`,
batched through its ``inverse_dynamics``, each row the bits of its run alone.

The boundary layer is what bounds the chattering: inside ``|s_i| < φ`` the robust term is the
linear gain ``k / φ`` on ``s``, so between two samples the commanded robust acceleration moves
by at most ``k |Δs_i| / φ``, not the ``2 k`` of a sign that flips (``tests/test_sliding_mode.py``).
The price is that the error is driven into the layer, not to zero: with a model error and
disturbance below ``k`` (as accelerations) the surface reaches ``|s_i| <= φ`` and then
``|e_i| <= φ / Λ`` (Slotine and Li, *Applied Nonlinear Control*, §7.2).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from .._validate import meta
from ..model import NominalModel
from .base import Controller, check_dt, check_model, gains_or_fields, torque_limit_of
from .slotine_li import checked_fields

__all__ = ["TUNE_SPACE", "SlidingMode", "SlidingModeGains"]


@dataclass(frozen=True)
class SlidingModeGains:
    """Gains of the boundary-layer sliding mode (one value for every joint).

    The defaults track the default references of the shipped arms (``docs/method.md``,
    Baselines): inside the layer the law is ``M0 (q̈_r − (k/φ) s) + C0 q̇_r + g0``, with
    ``k/φ = 100 1/s`` (``dt · k/φ = 0.1`` at 1 kHz); ``k = 50 rad/s²`` is above what a 20 %
    error of the nominal dynamics and the disturbance 0.5 rad/s² of ``track(...,
    model_error=0.2, disturbance=0.5)`` ask of Panda, UR5 and the two-link arm along their
    default references, so the error stays within ``φ/Λ = 0.05 rad``, in practice far less.

    Parameters
    ----------
    lam : float
        ``Λ`` [1/s] > 0, the sliding surface ``s = ė + Λ e``.
    k : float
        ``K = k M0(q)`` [rad/s²] > 0: the robust gain, the largest model error and
        disturbance (as an acceleration) the surface is driven against.
    phi : float
        ``φ`` [rad/s] > 0, the boundary layer's half-width on ``s``.
    """

    lam: float = field(default=10.0, metadata=meta("sliding surface s = ė + Λ e", "1/s", 0.0))
    k: float = field(
        default=50.0, metadata=meta("robust gain K = k M0(q) as an acceleration", "rad/s²", 0.0)
    )
    phi: float = field(default=0.5, metadata=meta("boundary layer half-width φ on s", "rad/s", 0.0))

    def __post_init__(self) -> None:
        checked_fields(self)


#: The default search space of a tune of ``sliding_mode`` (the tuner's vocabulary); every
#: range holds the default.
TUNE_SPACE: dict[str, Any] = {
    "lam": (1.0, 100.0),  # [1/s]
    "k": (0.1, 100.0),  # [rad/s²]
    "phi": (1e-3, 1.0),  # [rad/s]
}


class SlidingMode(Controller):
    """Sliding mode with a boundary layer on the nominal model (module docstring).

    Parameters
    ----------
    model : NominalModel
    gains : SlidingModeGains, optional
        Default :class:`SlidingModeGains` ().
    dt : float
        Control period [s].
    torque_limit : None, "urdf" or (n,)
        The actuators' symmetric limits [N·m]: the torque is clipped to them.
    **fields
        Instead of ``gains``: its fields (``phi=0.05``), the registry's options.
    """

    name: ClassVar[str] = "sliding_mode"
    batch_axis: ClassVar[bool] = True

    def __init__(
        self,
        model: NominalModel,
        gains: SlidingModeGains | None = None,
        dt: float = 1e-3,
        torque_limit: object = None,
        **fields: Any,
    ) -> None:
        self.model = check_model(self.name, model)
        self.gains = gains_or_fields(self.name, SlidingModeGains, gains, fields)
        self.n = int(model.n)
        self.dt = check_dt(dt)
        self.torque_limit = torque_limit_of(model, torque_limit)
        self.reset()

    def reset(self) -> None:
        """Nothing to forget."""

    def describe(self) -> dict[str, Any]:
        """Controller and gains."""
        return {"controller": self.name, **dataclasses.asdict(self.gains)}

    def torque(
        self,
        t: float,
        q: np.ndarray,
        dq: np.ndarray,
        q_d: np.ndarray,
        dq_d: np.ndarray,
        ddq_d: np.ndarray,
    ) -> np.ndarray:
        """``τ = M0 q̈_r + C0 q̇_r + g0 − K sat(s/φ)`` ``(..., n)`` [N·m] (B runs ``(B, n)``)."""
        lam, phi, k = self.gains.lam, self.gains.phi, self.gains.k
        e = q - q_d
        de = dq - dq_d
        dq_r = dq_d - lam * e
        ddq_r = ddq_d - lam * de
        s = de + lam * e
        zero = np.zeros(q.shape)
        rnea = self.model.inverse_dynamics
        plus = rnea(q, dq + dq_r, zero)
        minus = rnea(q, dq - dq_r, zero)
        a = ddq_r - k * np.clip(s / phi, -1.0, 1.0)  # sat(s/φ): the boundary layer
        tau = rnea(q, zero, a) + 0.25 * (plus - minus)  # M0 a + g0 + C0(q, q̇) q̇_r
        limit = self.torque_limit
        return tau if limit is None else np.clip(tau, -limit, limit)
