"""The arm's dynamics linear in its inertial parameters, ``Y θ``, for Slotine–Li's adaptive law.

Pinocchio's joint-torque regressor gives ``rnea(q, v, a) = Y(q, v, a) θ`` with ``θ`` stacking,
per moving body, ``[m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]`` (the inertia
about the joint frame's origin; ``Inertia.toDynamicParameters``). Slotine and Li's law needs
``Y_r(q, q̇, q̇_r, q̈_r) θ = M(q) q̈_r + C(q, q̇) q̇_r + g(q)``, which is *not*
``Y(q, q̇_r, q̈_r) θ``: that gives ``C(q, q̇_r) q̇_r`` (a common mistake). Pinocchio's ``C``
(``computeCoriolisMatrix``) is the Christoffel one, so ``C(q, a) b = C(q, b) a`` is a symmetric
bilinear form, and the polarization identity gives it from two regressors at zero
acceleration, in which ``g`` cancels: with ``c(q, v) = C(q, v) v``,
``C(q, q̇) q̇_r = ¼ [c(q, q̇ + q̇_r) − c(q, q̇ − q̇_r)]``.

So ``Y_r = Y(q, 0, q̈_r) + ¼ [Y(q, q̇ + q̇_r, 0) − Y(q, q̇ − q̇_r, 0)]``, linear in ``θ`` by
construction (``tests/test_regressor.py`` checks it against ``crba``, ``computeCoriolisMatrix``
and ``computeGeneralizedGravity``).

The physically consistent set is that of Wensing, Kim and Slotine (2017): a body's parameters
are realisable by a positive mass density iff its 4 × 4 pseudo-inertia
``J = [[Σ, h], [hᵀ, m]]`` (``Σ = ½ tr(I) 1 − I``, ``h = m c``) is positive definite;
:func:`project_consistent` moves each body whose ``J`` has a negative eigenvalue to the
nearest (Frobenius) matrix whose eigenvalues are at least a small floor (a URDF's point mass,
positive semi-definite, is left as it is).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from ..errors import InvalidInputError
from .robot import Robot

__all__ = [
    "PARAMETER_NAMES",
    "PSEUDO_INERTIA_FLOOR",
    "ROUNDING",
    "Regressor",
    "from_pseudo_inertia",
    "project_consistent",
    "pseudo_inertia",
]

#: The ten parameters of one body, in Pinocchio's order (``Inertia.toDynamicParameters``).
PARAMETER_NAMES = ("m", "mc_x", "mc_y", "mc_z", "I_xx", "I_xy", "I_yy", "I_xz", "I_yz", "I_zz")

#: The smallest eigenvalue :func:`project_consistent` leaves a pseudo-inertia (its entries are
#: kg, kg·m and kg·m²): below any real link's (Panda's smallest is 8.6e-7), above rounding.
PSEUDO_INERTIA_FLOOR = 1e-10

#: How far below zero an eigenvalue of a consistent ``J`` may be computed, relative to ``‖J‖``:
#: a few ulps (a point mass's zero eigenvalue comes out as ±1e-17 or so).
ROUNDING = 64 * np.finfo(float).eps


class Regressor:
    """``Y_r`` and the nominal ``θ`` of one :class:`~afbdsc_nlink.model.Robot`.

    Parameters
    ----------
    robot : Robot
        The arm (its current inertias give :attr:`theta`; a locked or cut-out chain is fine).

    Attributes
    ----------
    theta : (p,) ndarray
        The URDF's parameters, ``p = 10 · bodies``, read-only.
    bodies : int
        The moving bodies (``njoints − 1`` of the Pinocchio model).
    """

    def __init__(self, robot: Robot) -> None:
        if not isinstance(robot, Robot):
            raise InvalidInputError(
                "the regressor needs a Robot on Pinocchio (load_robot(...)), got "
                f"{type(robot).__name__}: a closed-form model has no inertial parameters"
            )
        self.robot = robot
        model = robot.model
        self.bodies = int(model.njoints - 1)
        self.n = robot.n
        theta = np.concatenate(
            [np.asarray(model.inertias[i].toDynamicParameters()) for i in range(1, model.njoints)]
        )
        theta.setflags(write=False)
        self.theta = theta
        self._model = model
        self._data = model.createData()
        self._zero = np.zeros(model.nv)
        self._converts = model.nq != model.nv

    def __getstate__(self) -> dict[str, Any]:
        return {"robot": self.robot}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(state["robot"])  # type: ignore[misc]

    @property
    def size(self) -> int:
        """``p``, the number of inertial parameters."""
        return int(self.theta.size)

    def _config(self, q: np.ndarray) -> np.ndarray:
        return self.robot.configuration(q) if self._converts else q

    def torque(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """Pinocchio's ``Y(q, q̇, q̈)`` ``(n, p)``: ``Y θ = M q̈ + C(q, q̇) q̇ + g``."""
        c = self._config(q)
        return np.array(pin.computeJointTorqueRegressor(self._model, self._data, c, dq, ddq))

    def reference(
        self, q: np.ndarray, dq: np.ndarray, dq_r: np.ndarray, ddq_r: np.ndarray
    ) -> np.ndarray:
        """Slotine–Li's ``Y_r(q, q̇, q̇_r, q̈_r)`` ``(n, p)`` of one state ``(n,)`` each.

        ``Y_r θ = M(q) q̈_r + C(q, q̇) q̇_r + g(q)`` for every ``θ`` (the module's docstring).
        """
        zero = self._zero
        c = self._config(q)
        model, data = self._model, self._data
        y = np.array(pin.computeJointTorqueRegressor(model, data, c, zero, ddq_r))
        plus = np.array(pin.computeJointTorqueRegressor(model, data, c, dq + dq_r, zero))
        minus = np.array(pin.computeJointTorqueRegressor(model, data, c, dq - dq_r, zero))
        return y + 0.25 * (plus - minus)  # polarization: C(q, q̇) q̇_r, g cancels

    def names(self) -> list[str]:
        """``p`` labels, ``"<joint>.<parameter>"`` (a body by the joint that carries it)."""
        joints = [str(self._model.names[i]) for i in range(1, self._model.njoints)]
        return [f"{j}.{p}" for j in joints for p in PARAMETER_NAMES]


def pseudo_inertia(theta: np.ndarray) -> np.ndarray:
    """The pseudo-inertias ``(..., bodies, 4, 4)`` of parameters ``(..., 10·bodies)``.

    ``J = [[Σ, h], [hᵀ, m]]``, ``Σ = ½ tr(I) 1 − I`` [kg·m²], ``h = m c`` [kg·m], ``m`` [kg].
    """
    p = np.asarray(theta, dtype=float)
    if p.shape[-1] % 10:
        raise InvalidInputError(
            f"inertial parameters come in tens per body, got a last axis of {p.shape[-1]}"
        )
    b = p.reshape(*p.shape[:-1], p.shape[-1] // 10, 10)
    m, h = b[..., 0], b[..., 1:4]
    ixx, ixy, iyy, ixz, iyz, izz = (b[..., k] for k in range(4, 10))
    inertia = np.stack(
        [
            np.stack([ixx, ixy, ixz], axis=-1),
            np.stack([ixy, iyy, iyz], axis=-1),
            np.stack([ixz, iyz, izz], axis=-1),
        ],
        axis=-2,
    )
    trace = ixx + iyy + izz
    sigma = 0.5 * trace[..., None, None] * np.eye(3) - inertia
    J = np.zeros((*b.shape[:-1], 4, 4))
    J[..., :3, :3] = sigma
    J[..., :3, 3] = h
    J[..., 3, :3] = h
    J[..., 3, 3] = m
    return J


def from_pseudo_inertia(J: np.ndarray) -> np.ndarray:
    """The parameters ``(..., 10·bodies)`` of pseudo-inertias ``(..., bodies, 4, 4)``.

    The inverse of :func:`pseudo_inertia`: ``I = tr(Σ) 1 − Σ``.
    """
    J = np.asarray(J, dtype=float)
    sigma = J[..., :3, :3]
    trace = np.trace(sigma, axis1=-2, axis2=-1)
    inertia = trace[..., None, None] * np.eye(3) - sigma
    out = np.stack(
        [
            J[..., 3, 3],
            J[..., 0, 3],
            J[..., 1, 3],
            J[..., 2, 3],
            inertia[..., 0, 0],
            inertia[..., 0, 1],
            inertia[..., 1, 1],
            inertia[..., 0, 2],
            inertia[..., 1, 2],
            inertia[..., 2, 2],
        ],
        axis=-1,
    )
    return out.reshape(*out.shape[:-2], -1)


def project_consistent(theta: np.ndarray, floor: float = PSEUDO_INERTIA_FLOOR) -> np.ndarray:
    """``theta`` ``(..., 10·bodies)``, each inconsistent body's pseudo-inertia made ``>= floor``.

    A body whose ``J`` is positive semi-definite (its smallest eigenvalue not below ``−ROUNDING
    ‖J‖``: a URDF's point mass has a zero one) keeps its parameters to the last bit; another gets
    ``V max(Λ, floor) Vᵀ`` of ``J = V Λ Vᵀ``, the nearest matrix in the Frobenius norm whose
    eigenvalues are all at least ``floor``: positive definite. Returns a new array.
    """
    out = np.array(theta, dtype=float)
    J = pseudo_inertia(out)
    values, vectors = np.linalg.eigh(J)
    scale = np.sqrt(np.einsum("...ij,...ij->...", J, J))  # ‖J‖_F per body
    bad = values[..., 0] < -ROUNDING * scale  # (..., bodies): not realisable by any mass
    if not bad.any():
        return out
    fixed = np.einsum(
        "...ij,...j,...kj->...ik", vectors, np.maximum(values, floor), vectors
    )  # V max(Λ, floor) Vᵀ
    projected = from_pseudo_inertia(fixed).reshape(*bad.shape, 10)
    bodies = out.reshape(*bad.shape, 10)
    bodies[bad] = projected[bad]
    return bodies.reshape(out.shape)
