"""A relative model error as a model: ``ΔM = δM·M0``, ``Δh = δh·h0`` (the paper's eq. 2 example).

:class:`ScaledModel` wraps a nominal model ``(M0, h0)`` into the true arm
``(1 + δM) M0 q̈ + (1 + δh) h0 = τ``. With ``δM = δh = δ`` it is the same arm with every inertia
scaled by ``1 + δ``, and its forward dynamics is one nominal ABA call at ``τ / (1 + δ)``.
"""

from __future__ import annotations

import numpy as np

from .._validate import number
from ..errors import InvalidInputError
from .protocol import NominalModel

__all__ = ["ScaledModel"]


class ScaledModel:
    """The nominal model with relative errors: ``M = (1 + δM) M0``, ``h = (1 + δh) h0``.

    Parameters
    ----------
    base : NominalModel
        The nominal model ``M0``, ``h0``.
    delta_m, delta_h : float
        Relative errors, each > −1.
    """

    def __init__(self, base: NominalModel, delta_m: float, delta_h: float) -> None:
        if not isinstance(base, NominalModel):
            raise InvalidInputError(
                f"ScaledModel needs a NominalModel as its base, got {type(base).__name__}"
            )
        self.base = base
        self.delta_m = number("delta_m", delta_m, minimum=-1.0)
        self.delta_h = number("delta_h", delta_h, minimum=-1.0)
        #: ``1 / (1 + δM)``: the true ``M⁻¹ M0`` (so an acceleration-level ``d`` enters as ``c d``).
        self.c = 1.0 / (1.0 + self.delta_m)
        self._dd = self.delta_m - self.delta_h

    # --- the NominalModel protocol -----------------------------------------------------
    @property
    def name(self) -> str:
        """The base's name with the errors."""
        return f"{self.base.name}(δM={self.delta_m:g}, δh={self.delta_h:g})"

    @property
    def n(self) -> int:
        """Number of joints."""
        return self.base.n

    @property
    def joint_names(self) -> list[str]:
        """The base's joint names."""
        return self.base.joint_names

    @property
    def lower(self) -> np.ndarray:
        """The base's lower limits."""
        return self.base.lower

    @property
    def upper(self) -> np.ndarray:
        """The base's upper limits."""
        return self.base.upper

    @property
    def velocity_limit(self) -> np.ndarray:
        """The base's velocity limits."""
        return self.base.velocity_limit

    @property
    def effort_limit(self) -> np.ndarray:
        """The base's effort limits."""
        return self.base.effort_limit

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """``(1 + δM) M0(q)``, ``(n, n)`` [kg·m²]."""
        return (1.0 + self.delta_m) * self.base.mass_matrix(q)

    def nonlinear_effects(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """``(1 + δh) h0(q, q̇)``, ``(n,)`` [N·m]."""
        return (1.0 + self.delta_h) * self.base.nonlinear_effects(q, dq)

    def gravity_torque(self, q: np.ndarray) -> np.ndarray:
        """``(1 + δh) G0(q)``, ``(n,)`` [N·m]."""
        return (1.0 + self.delta_h) * self.base.gravity_torque(q)

    def inverse_dynamics(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """``(1 + δM) M0 q̈ + (1 + δh) h0``, ``(n,)`` [N·m]."""
        return self.mass_matrix(q) @ ddq + self.nonlinear_effects(q, dq)

    def forward_dynamics(self, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """``q̈`` of ``(1 + δM) M0 q̈ + (1 + δh) h0 = τ``, by one nominal forward dynamics.

        ``q̈ = FD0(q, q̇, (τ + (δM − δh) h0) / (1 + δM))``; with ``δM = δh`` that is
        ``FD0(q, q̇, τ / (1 + δ))``, the same arm with every inertia scaled.
        """
        if self._dd == 0.0:
            return self.base.forward_dynamics(q, dq, self.c * tau)
        return self.base.forward_dynamics(
            q, dq, self.c * (tau + self._dd * self.base.nonlinear_effects(q, dq))
        )

    def __repr__(self) -> str:
        return f"ScaledModel({self.base!r}, delta_m={self.delta_m}, delta_h={self.delta_h})"
