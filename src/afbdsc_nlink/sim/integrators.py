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
        self._make_buffers()

    def _make_buffers(self) -> None:
        n = self.n
        x = np.empty((3, 2 * n))  # stage states x2, x3, x4
        k = np.empty((4, 2 * n))  # slopes K1..K4
        self._tmp = np.empty(2 * n)
        self._x = tuple(x)
        self._k = tuple(k)
        # Their position and velocity halves, as views made once (a view costs a call).
        self._xq = tuple(row[:n] for row in x)
        self._xv = tuple(row[n:] for row in x)
        self._kv = tuple(row[:n] for row in k)  # K's first half is a velocity
        self._ka = tuple(row[n:] for row in k)  # and its second an acceleration

    def __getstate__(self) -> dict[str, int]:
        return {"n": self.n}  # scratch buffers and views are rebuilt

    def __setstate__(self, state: dict[str, int]) -> None:
        self.n = state["n"]
        self._make_buffers()

    def step(self, accel: Callable[..., np.ndarray], t: float, x: np.ndarray, h: float,
             tau: np.ndarray) -> np.ndarray:  # fmt: skip
        """``x(t + h)`` from ``x(t)`` with ``q̈ = accel(t, q, q̇, tau)``, ``tau`` held."""
        n = self.n
        x2, x3, x4 = self._x
        q2, q3, q4 = self._xq
        v2, v3, v4 = self._xv
        k1, k2, k3, k4 = self._k
        k1v, k2v, k3v, k4v = self._kv
        k1a, k2a, k3a, k4a = self._ka
        tmp = self._tmp
        half = 0.5 * h
        dq = x[n:]
        k1v[:] = dq
        k1a[:] = accel(t, x[:n], dq, tau)
        np.add(x, np.multiply(half, k1, out=tmp), out=x2)
        k2v[:] = v2
        k2a[:] = accel(t + half, q2, v2, tau)
        np.add(x, np.multiply(half, k2, out=tmp), out=x3)
        k3v[:] = v3
        k3a[:] = accel(t + half, q3, v3, tau)
        np.add(x, np.multiply(h, k3, out=tmp), out=x4)
        k4v[:] = v4
        k4a[:] = accel(t + h, q4, v4, tau)
        return x + h / 6.0 * (k1 + 2.0 * (k2 + k3) + k4)
