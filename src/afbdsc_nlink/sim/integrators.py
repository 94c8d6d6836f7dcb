"""Integrators of the plant's state ``x = [q; q̇]`` over one step with the torque held."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["RK4", "Acceleration"]

#: ``(t, q, q̇) -> q̈``, the torque already bound.
Acceleration = Callable[[float, np.ndarray, np.ndarray], np.ndarray]


class RK4:
    """Classic fourth-order Runge–Kutta on ``x = [q; q̇]`` ``(2n,)`` (``nq == nv``).

    ``K1 = f(x)``, ``K2 = f(x + h/2 K1)``, ``K3 = f(x + h/2 K2)``, ``K4 = f(x + h K3)``,
    ``x ← x + h/6 (K1 + 2 (K2 + K3) + K4)`` with ``f(q, q̇) = [q̇; q̈(t, q, q̇)]``. The stage
    states and slopes live in buffers allocated once; :meth:`step` returns a new array.

    Parameters
    ----------
    n : int
        Number of joints.
    """

    def __init__(self, n: int) -> None:
        self.n = n
        self._x = np.empty((3, 2 * n))  # stage states x2, x3, x4
        self._k = np.empty((4, 2 * n))  # slopes K1..K4
        self._tmp = np.empty(2 * n)

    def step(self, accel: Callable[..., np.ndarray], t: float, x: np.ndarray, h: float,
             tau: np.ndarray) -> np.ndarray:  # fmt: skip
        """``x(t + h)`` from ``x(t)`` with ``q̈ = accel(t, q, q̇, tau)``, ``tau`` held."""
        n = self.n
        x2, x3, x4 = self._x
        k1, k2, k3, k4 = self._k
        tmp = self._tmp
        half = 0.5 * h
        q, dq = x[:n], x[n:]
        k1[:n] = dq
        k1[n:] = accel(t, q, dq, tau)
        np.add(x, np.multiply(half, k1, out=tmp), out=x2)
        k2[:n] = x2[n:]
        k2[n:] = accel(t + half, x2[:n], x2[n:], tau)
        np.add(x, np.multiply(half, k2, out=tmp), out=x3)
        k3[:n] = x3[n:]
        k3[n:] = accel(t + half, x3[:n], x3[n:], tau)
        np.add(x, np.multiply(h, k3, out=tmp), out=x4)
        k4[:n] = x4[n:]
        k4[n:] = accel(t + h, x4[:n], x4[n:], tau)
        return x + h / 6.0 * (k1 + 2.0 * (k2 + k3) + k4)
