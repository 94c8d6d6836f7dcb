"""The nominal dynamics of a :class:`~afbdsc_nlink.model.robot.Robot`: eq. 2's ``M0``, ``h0``.

:class:`RobotDynamics` is the part of ``Robot`` that calls Pinocchio's algorithms (CRBA, RNEA,
ABA) on the robot's private ``pin.Data``, in joint angles: with continuous joints, ``q`` is
converted to Pinocchio's configuration first (``_config1``), which checks it; otherwise it goes
to Pinocchio as it is. ``Robot`` (the description: joints, limits, frames, gravity) inherits it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from ..errors import InvalidInputError

__all__ = ["ABA_CONVENTION", "RobotDynamics"]

#: The frame convention of every ABA of the library, one state or many: the world frame, the
#: one Pinocchio's batched ``abaInParallel`` uses (``pin.aba`` defaults to the local frame,
#: which rounds differently), so that a run alone and a row of a batch give the same bits.
ABA_CONVENTION = pin.Convention.WORLD


class RobotDynamics:
    """``M0(q)``, ``h0(q, q̇)``, ``G(q)``, inverse and forward dynamics of one arm (``(n,)`` each).

    A base of :class:`~afbdsc_nlink.model.robot.Robot`, which sets the attributes below
    (``Robot._make_data``, ``Robot._index_joints``).
    """

    name: str
    model: pin.Model
    data: Any
    _converts: bool
    _crba_symmetric: bool
    _plain_v: Any
    _plain_q: Any
    _cont_v: Any
    _cos_q: Any
    _sin_q: Any

    # Pinocchio checks sizes itself; on failure we re-raise with a message that names the
    # argument and the expected shape (a try block costs nothing when nothing is raised).
    # With continuous joints (self._converts) q is first converted by _config1, which checks
    # it; otherwise q goes to Pinocchio as it is.
    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """``M0(q)`` by CRBA, ``(n, n)`` symmetric positive definite [kg·m²]."""
        c = self._config1("mass_matrix", "q", q) if self._converts else q
        try:
            M = pin.crba(self.model, self.data, c)
        except (ValueError, TypeError) as exc:
            raise self._argument_error("mass_matrix", exc, q=q) from None
        return M if self._crba_symmetric else np.triu(M) + np.triu(M, 1).T

    def nonlinear_effects(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """``h0(q, q̇)`` (Coriolis, centrifugal and gravity), ``(n,)`` [N·m]."""
        c = self._config1("nonlinear_effects", "q", q) if self._converts else q
        try:
            return pin.nonLinearEffects(self.model, self.data, c, dq)
        except (ValueError, TypeError) as exc:
            raise self._argument_error("nonlinear_effects", exc, q=q, dq=dq) from None

    def gravity_torque(self, q: np.ndarray) -> np.ndarray:
        """``G(q) = h0(q, 0)``, ``(n,)`` [N·m]."""
        c = self._config1("gravity_torque", "q", q) if self._converts else q
        try:
            return pin.computeGeneralizedGravity(self.model, self.data, c)
        except (ValueError, TypeError) as exc:
            raise self._argument_error("gravity_torque", exc, q=q) from None

    def inverse_dynamics(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """``M0(q) q̈ + h0(q, q̇)`` by RNEA, ``(n,)`` [N·m]."""
        c = self._config1("inverse_dynamics", "q", q) if self._converts else q
        try:
            return pin.rnea(self.model, self.data, c, dq, ddq)
        except (ValueError, TypeError) as exc:
            raise self._argument_error("inverse_dynamics", exc, q=q, dq=dq, ddq=ddq) from None

    def forward_dynamics(self, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """``M0(q)⁻¹ (τ − h0)`` by ABA, ``(n,)`` [rad/s²] (in :data:`ABA_CONVENTION`)."""
        c = self._config1("forward_dynamics", "q", q) if self._converts else q
        try:
            return pin.aba(self.model, self.data, c, dq, tau, ABA_CONVENTION)
        except (ValueError, TypeError) as exc:
            raise self._argument_error("forward_dynamics", exc, q=q, dq=dq, tau=tau) from None

    def _argument_error(self, method: str, exc: Exception, **args: object) -> InvalidInputError:
        n = int(self.model.nv)
        for label, value in args.items():
            arr = np.asarray(value)
            if not isinstance(value, np.ndarray) or arr.shape != (n,):
                kind = f"{type(value).__name__} of shape {arr.shape}"
                return InvalidInputError(
                    f"Robot {self.name!r}.{method}: {label} must be a float numpy array of "
                    f"shape ({n},), got a {kind}"
                )
        first = str(exc).strip().splitlines()
        return InvalidInputError(
            f"Robot {self.name!r}.{method}: Pinocchio refused the arguments: "
            f"{first[-1] if first else type(exc).__name__}"
        )

    def _config1(self, method: str, label: str, q: np.ndarray) -> np.ndarray:
        """One ``(n,)`` angle vector as Pinocchio's configuration (a robot with continuous joints).

        Checks ``q`` first: a wrong type or shape is refused naming ``method`` and ``label``.
        """
        if not isinstance(q, np.ndarray) or q.shape != (int(self.model.nv),):
            raise self._argument_error(method, TypeError(label), **{label: q})
        out = np.empty(self.model.nq)
        out[self._plain_q] = q[self._plain_v]
        angles = q[self._cont_v]
        out[self._cos_q] = np.cos(angles)
        out[self._sin_q] = np.sin(angles)
        return out
