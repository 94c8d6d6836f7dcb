"""What a controller and a plant need of a rigid-body model: the :class:`NominalModel` protocol."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["NominalModel"]


@runtime_checkable
class NominalModel(Protocol):
    """A rigid-body model with ``n`` joints: eq. 2's ``M0(q)``, ``h0(q, q̇)`` and what they imply.

    All vectors are ``(n,)`` float arrays in SI units (rad or m, rad/s or m/s, N·m or N). A
    :class:`~afbdsc_nlink.model.robot.Robot` implements it on Pinocchio, the paper's printed
    two-link arm in closed form, a :class:`~afbdsc_nlink.model.scaled.ScaledModel` as a
    relative model error. Limits a model does not have are infinite.
    """

    @property
    def name(self) -> str:
        """Short name, for results and messages."""
        ...

    @property
    def n(self) -> int:
        """Number of joints (degrees of freedom)."""
        ...

    @property
    def joint_names(self) -> list[str]:
        """Names of the ``n`` joints, in the order of ``q``."""
        ...

    @property
    def lower(self) -> np.ndarray:
        """Lower position limits ``(n,)`` (``-inf`` where there is none)."""
        ...

    @property
    def upper(self) -> np.ndarray:
        """Upper position limits ``(n,)`` (``+inf`` where there is none)."""
        ...

    @property
    def velocity_limit(self) -> np.ndarray:
        """Velocity limits ``(n,)`` (``+inf`` where there is none)."""
        ...

    @property
    def effort_limit(self) -> np.ndarray:
        """Effort limits ``(n,)`` [N·m or N] (``+inf`` where there is none)."""
        ...

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Joint-space inertia ``M0(q)``, ``(n, n)`` symmetric [kg·m²]."""
        ...

    def nonlinear_effects(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """``h0(q, q̇) = C(q, q̇) q̇ + G(q)``, ``(n,)`` [N·m]."""
        ...

    def gravity_torque(self, q: np.ndarray) -> np.ndarray:
        """``G(q) = h0(q, 0)``, ``(n,)`` [N·m]."""
        ...

    def inverse_dynamics(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """``M0(q) q̈ + h0(q, q̇)``, ``(n,)`` [N·m] (eq. 3 with ``u = q̈``)."""
        ...

    def forward_dynamics(self, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """``q̈ = M0(q)⁻¹ (τ − h0(q, q̇))``, ``(n,)`` [rad/s²]."""
        ...
