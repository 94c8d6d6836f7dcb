"""A straightforward implementation of the same workload: plain numpy + Pinocchio, no tricks.

This is what a careful first implementation of the paper looks like: one function per
equation, ``np.kron`` for the rule base, ``M0 u + h0`` from CRBA and ``nonLinearEffects``,
forward dynamics by ``np.linalg.solve`` on the true mass matrix, a textbook RK4, and the log
kept in Python lists. It computes the same control law, gains and plant as the library (the
benchmark checks that both trajectories agree), so the ratio of their run times measures the
implementation, not the algorithm.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pinocchio as pin

CENTRES = np.array([-math.pi / 6, -math.pi / 12, 0.0, math.pi / 12, math.pi / 6])
WIDTH = math.pi / 24


def mass_matrix(model: pin.Model, data: pin.Data, q: np.ndarray) -> np.ndarray:
    M = pin.crba(model, data, q)
    return np.triu(M) + np.triu(M, 1).T


class PlainAFBDSC:
    """Eqs. 16-26 written out plainly (the paper's gains, finite-difference q̈, sign term)."""

    def __init__(self, robot, structure: str, dt: float = 1e-3) -> None:
        self.model = robot.model
        self.data = robot.model.createData()
        self.n = robot.n
        self.structure = structure
        self.dt = dt
        self.k1, self.k2, self.tau_f, self.gamma = 100.0, 25.0, 0.04, 0.01
        self.rho = 1.0 + 2.0 + 2.0  # d0 + sigma1 + sigma2
        rules = 25 if structure == "per_joint" else 5 ** (2 * self.n)
        self.theta1 = np.zeros((self.n, rules))
        self.theta2 = np.zeros((self.n, rules))
        self.k = 0

    def memberships(self, x: np.ndarray) -> list[np.ndarray]:
        out = []
        for xi in x:
            z = -(((xi - CENTRES) / WIDTH) ** 2)
            mu = np.exp(z - np.max(z))  # stable (docs/method.md)
            out.append(mu / np.sum(mu))
        return out

    def basis(self, q: np.ndarray, x: np.ndarray):
        mq, mx = self.memberships(q), self.memberships(x)
        if self.structure == "per_joint":
            return [np.kron(mq[i], mx[i]) for i in range(self.n)]
        psi = mq[0]
        for mu in mq[1:] + mx:
            psi = np.kron(psi, mu)
        return psi

    def approximate(self, theta: np.ndarray, psi) -> np.ndarray:
        if self.structure == "per_joint":
            return np.array([theta[i] @ psi[i] for i in range(self.n)])
        return theta @ psi

    def step(self, t, q, dq, reference) -> np.ndarray:
        q_d, dq_d, ddq_d = reference
        e = q - q_d
        xbar = -self.k1 * e + dq_d
        if self.k == 0:
            self.alpha = xbar.copy()
            ddq = np.zeros(self.n)
        else:
            ddq = (dq - self.dq_prev) / self.dt
        alpha_dot = (xbar - self.alpha) / self.tau_f
        s = dq - self.alpha
        psi1 = self.basis(q, dq)
        psi2 = self.basis(q, ddq)
        u = (
            -self.approximate(self.theta1, psi1)
            - self.approximate(self.theta2, psi2)
            - self.rho * np.sign(s)
            + alpha_dot
            - e
            - self.k2 * s
        )
        M = mass_matrix(self.model, self.data, q)
        h = pin.nonLinearEffects(self.model, self.data, q, dq)
        tau = M @ u + h
        self.alpha = self.alpha + self.dt * alpha_dot
        rate = self.dt / self.gamma
        for i in range(self.n):
            if self.structure == "per_joint":
                self.theta1[i] += rate * s[i] * psi1[i]
                self.theta2[i] += rate * s[i] * psi2[i]
            else:
                self.theta1[i] += rate * s[i] * psi1
                self.theta2[i] += rate * s[i] * psi2
        self.dq_prev = dq.copy()
        self.k += 1
        return tau

    def theta_norm(self) -> float:
        return float(np.sqrt(np.sum(self.theta1**2) + np.sum(self.theta2**2)))


def sine_reference(ref, t: float):
    """q_d, q̇_d, q̈_d of a SineReference, written out."""
    arg = ref.frequency * t + ref.phase
    q_d = ref.offset + ref.amplitude * np.sin(arg)
    dq_d = ref.amplitude * ref.frequency * np.cos(arg)
    ddq_d = -ref.amplitude * ref.frequency**2 * np.sin(arg)
    return q_d, dq_d, ddq_d


def closed_loop(nominal, true_model, ref, duration, structure, d_amp, q0=None, dq0=None):
    """The closed loop of ``simulate`` (RK4, 1 ms, τ held, f = M0(q) d(t)), written plainly.

    Returns ``(wall_s, t, q, tau)``.
    """
    dt = 1e-3
    ctrl = PlainAFBDSC(nominal, structure, dt)
    m0, d0 = nominal.model, nominal.model.createData()
    mt, dtr = true_model.model, true_model.model.createData()

    def accel(t, q, dq, tau):
        f = mass_matrix(m0, d0, q) @ (d_amp * np.sin(2.0 * t) * np.ones(len(q)))
        M = mass_matrix(mt, dtr, q)
        h = pin.nonLinearEffects(mt, dtr, q, dq)
        return np.linalg.solve(M, tau + f - h)

    r0 = sine_reference(ref, 0.0)
    q = np.array(r0[0] if q0 is None else q0, dtype=float)
    dq = np.array(r0[1] if dq0 is None else dq0, dtype=float)
    steps = int(round(duration / dt))
    T, Q, TAU = [], [], []
    start = time.perf_counter()
    for k in range(steps + 1):
        t = k * dt
        r = sine_reference(ref, t)
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(dq))):
            raise RuntimeError(f"plain loop diverged at t = {t}")
        tau = ctrl.step(t, q, dq, r)
        T.append(t)
        Q.append(q.copy())
        TAU.append(tau.copy())
        ctrl.theta_norm()
        if k == steps:
            break
        a1 = accel(t, q, dq, tau)
        a2 = accel(t + dt / 2, q + dt / 2 * dq, dq + dt / 2 * a1, tau)
        a3 = accel(t + dt / 2, q + dt / 2 * (dq + dt / 2 * a1), dq + dt / 2 * a2, tau)
        a4 = accel(t + dt, q + dt * (dq + dt / 2 * a2), dq + dt * a3, tau)
        v2, v3, v4 = dq + dt / 2 * a1, dq + dt / 2 * a2, dq + dt * a3
        q = q + dt / 6 * (dq + 2 * v2 + 2 * v3 + v4)
        dq = dq + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
    wall = time.perf_counter() - start
    return wall, np.array(T), np.array(Q), np.array(TAU)
