"""The integrator of the plants' state ``x = [q; q̇]`` over one step with the torque held.

The state of ``R`` arms is one ``(2, R, n)`` array: ``x[0]`` the positions, ``x[1]`` the
velocities, each a C-ordered ``(R, n)`` block (what Pinocchio's batched algorithms take, with
no copy). One arm is ``R = 1``; every operation is element-wise along the batch axis, so an
arm's numbers do not depend on how many others are stepped with it.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

__all__ = ["RK4", "Acceleration"]

#: ``(t, q, q̇, τ) -> q̈``, each ``(R, n)``.
Acceleration = Callable[[float, np.ndarray, np.ndarray, np.ndarray], np.ndarray]


class RK4:
    """Classic fourth-order Runge–Kutta on ``x = [q; q̇]`` ``(2, R, n)``.

    ``K1 = f(x)``, ``K2 = f(x + h/2 K1)``, ``K3 = f(x + h/2 K2)``, ``K4 = f(x + h K3)``,
    ``x ← x + h/6 (K1 + 2 (K2 + K3) + K4)`` with ``f(q, q̇) = [q̇; q̈(t, q, q̇)]``. The stage
    states and slopes live in buffers allocated once per batch size (and the step's scalars
    in arrays made once per step size); :meth:`step` returns a new array.
    """

    def __init__(self) -> None:
        self._shape: tuple[int, ...] = ()
        self._h = math.nan

    def _make_buffers(self, shape: tuple[int, ...]) -> None:
        self._shape = shape
        # One (3, R, n) buffer per stage i, rows [q_i, q̇_i, q̈_i]: its first two rows are the
        # stage's state x_i and its last two the slope K_i = [q̇_i; q̈_i], so writing x_i
        # writes K_i's velocity half too (no copy; stage 1's state is x itself, its q̇ copied).
        rows = (3, *shape[1:])
        self._b = tuple(np.empty(rows) for _ in range(4))
        self._x = tuple(b[:2] for b in self._b[1:])  # stage states x2, x3, x4
        self._k = tuple(b[1:] for b in self._b)  # slopes K1..K4
        self._tmp = np.empty(shape)
        # Their rows, as views made once (a view costs a call).
        self._xq = tuple(x[0] for x in self._x)
        self._xv = tuple(x[1] for x in self._x)
        self._v1 = self._b[0][1]  # K1's velocity half
        self._ka = tuple(b[2] for b in self._b)  # K's second half is an acceleration
        self._h = math.nan  # the step's scalars, as arrays of this shape: made for each h

    def _make_scalars(self, h: float) -> None:
        # h/2, h, h/6 and 2 as arrays of the state's shape: numpy multiplies an array by an
        # array for less than by a Python float, and each element's product is the same.
        self._h = h
        shape = self._shape
        self._half = np.full(shape, 0.5 * h)
        self._full = np.full(shape, h)
        self._sixth = np.full(shape, h / 6.0)
        self._two = np.full(shape, 2.0)

    def __getstate__(self) -> dict[str, object]:
        return {}  # scratch buffers are rebuilt

    def __setstate__(self, state: dict[str, object]) -> None:
        self._shape = ()
        self._h = math.nan

    def step(self, accel: Acceleration, t: float, x: np.ndarray, h: float,
             tau: np.ndarray) -> np.ndarray:  # fmt: skip
        """``x(t + h)`` ``(2, R, n)`` from ``x(t)`` with ``q̈ = accel(t, q, q̇, tau)`` held."""
        if x.shape != self._shape:
            self._make_buffers(x.shape)
        if h != self._h:
            self._make_scalars(h)
        x2, x3, x4 = self._x
        q2, q3, q4 = self._xq
        v2, v3, v4 = self._xv
        k1, k2, k3, k4 = self._k
        k1a, k2a, k3a, k4a = self._ka
        tmp = self._tmp
        half = 0.5 * h
        mul, add = np.multiply, np.add
        dq = x[1]
        self._v1[...] = dq
        k1a[...] = accel(t, x[0], dq, tau)
        add(x, mul(self._half, k1, tmp), x2)  # x2, and with it K2's velocity half
        k2a[...] = accel(t + half, q2, v2, tau)
        add(x, mul(self._half, k2, tmp), x3)
        k3a[...] = accel(t + half, q3, v3, tau)
        add(x, mul(self._full, k3, tmp), x4)
        k4a[...] = accel(t + h, q4, v4, tau)
        add(k2, k3, tmp)  # x + h/6 (K1 + 2 (K2 + K3) + K4), in that order
        mul(self._two, tmp, tmp)
        add(k1, tmp, tmp)
        add(tmp, k4, tmp)
        mul(self._sixth, tmp, tmp)
        return x + tmp
