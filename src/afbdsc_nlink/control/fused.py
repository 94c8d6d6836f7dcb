"""The law of :mod:`~afbdsc_nlink.control.law` with its temporaries in buffers made once.

:func:`~afbdsc_nlink.control.law.control` and :func:`~afbdsc_nlink.control.law.advance`
allocate some thirty small arrays per sample and make their views anew each time; at
Panda's size (7 joints, 25 rules per joint) the cost of a sample is numpy's per-call work,
not arithmetic. :class:`FusedLaw` computes the same equations (16–26) by the same element
operations in the same order (an output buffer changes where a result goes, not how it is
rounded; a scalar as an array of its value multiplies each element the same way),
into scratch buffers of the batch's shape whose views are made once, so its numbers are the
law's bit for bit (``tests/test_fused_law.py``). It serves the common case: ``per_joint``
networks, no bypass of the DSC filter that sample and the adaptive law without an
anti-windup's keywords; :class:`~afbdsc_nlink.control.afbdsc.AFBDSC` calls the plain
functions otherwise.

What the state keeps (``α``, ``s``, ``u``, ``q̇``) is a fresh array each sample, as before:
only what dies within the sample lives in the buffers. The in-place updates are ufunc calls
with a positional output (``np.subtract(u, x, u)``), which numpy serves for less than the
operator ``u -= x`` (that builds the ``out=`` keyword for the same call).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InvalidInputError
from ..fuzzy import project
from .law import LawParameters, LawState, Step, network_acceleration

__all__ = ["KNOWN_ACCELERATIONS", "FusedLaw", "fusable"]


#: The estimates of q̈ the fused law knows (its advance keeps the state they need).
KNOWN_ACCELERATIONS = ("finite_difference", "reference", "none")


def fusable(p: LawParameters) -> bool:
    """Whether :class:`FusedLaw` computes this law: ``per_joint`` networks and a known q̈.

    A law this module does not know (another structure, or an estimate of q̈ added to
    :func:`~afbdsc_nlink.control.law.network_acceleration` later) takes the plain functions.
    """
    return p.structure == "per_joint" and p.acceleration in KNOWN_ACCELERATIONS


class FusedLaw:
    """Eqs. 16–26 for one run ``(n,)`` or a batch ``(B, n)``, into buffers made per shape.

    Parameters
    ----------
    p : LawParameters
        A ``per_joint`` law (:func:`fusable`).
    """

    def __init__(self, p: LawParameters) -> None:
        if not fusable(p):
            raise InvalidInputError(
                f"FusedLaw computes per_joint networks with a q̈ of {KNOWN_ACCELERATIONS}, not "
                f"{p.structure!r} with {p.acceleration!r}"
            )
        self.p = p
        self._batch: tuple[int, ...] | None = None
        # The law's scalars as (n,) arrays: an array operand costs numpy less than a Python
        # float, and dt·x is the same product either way.
        self._dt = np.full(p.n, p.dt)
        self._inv_eps = np.full(p.n, p.inv_eps)
        self._theta: np.ndarray | None = None

    def __reduce__(self) -> tuple[Any, ...]:
        return (FusedLaw, (self.p,))  # views of buffers do not survive a pickle: made again

    # --- buffers ---------------------------------------------------------------------
    def _buffers(self, batch: tuple[int, ...]) -> None:
        p = self.p
        n, m = p.n, p.networks
        L, inputs = p.centres_t.shape
        self._batch = batch
        self._x = np.empty((*batch, inputs))  # [q, q̇, (q̈)]
        self._z = np.empty((*batch, L, inputs))  # exponents, then memberships (sets first)
        self._row = np.empty((*batch, inputs))  # min over the sets, then their sum
        self._row_b = self._row[..., None, :]
        self._x_b = self._x[..., None, :]
        mu = np.swapaxes(self._z, -1, -2)  # the memberships inputs first: a strided view
        self._mu_q = mu[..., None, :n, :, None]  # (..., 1, n, L, 1)
        self._mu_x = mu[..., n:, :].reshape(*batch, m, n, 1, L)  # a view too
        assert np.shares_memory(self._mu_x, self._z)
        self._psi4 = np.empty((*batch, m, n, L, L))
        self._psi = self._psi4.reshape(*batch, m, n, L * L)
        self._psi_rows = self._psi.reshape(-1, L * L)
        self._phi_flat = np.empty(int(np.prod(batch, dtype=np.int64)) * m * n)
        self._phi = self._phi_flat.reshape(*batch, m, n)
        self._phi_k = [self._phi[..., k, :] for k in range(m)]
        self._tmp = np.empty((*batch, n))
        x = self._x
        self._x_parts = (x[..., :n], x[..., n : 2 * n], x[..., 2 * n :])
        self._robust = np.empty((*batch, n))
        self._rates = np.empty((*batch, m, n))
        self._rates_b = self._rates[..., None]
        self._delta = np.empty((*batch, m, n, L * L))  # the weights' increment

    def _theta_rows(self, theta: np.ndarray) -> np.ndarray:
        if theta is not self._theta:  # the state's weights are a new array (reset, keep)
            self._theta = theta
            self._theta_view = theta.reshape(-1, theta.shape[-1])
        return self._theta_view

    # --- eqs. 16–25 ------------------------------------------------------------------
    def control(
        self,
        st: LawState,
        q: np.ndarray,
        dq: np.ndarray,
        q_d: np.ndarray,
        dq_d: np.ndarray,
        ddq_d: np.ndarray,
    ) -> Step:
        """:func:`~afbdsc_nlink.control.law.control` (no ``exact``), the same bits.

        The returned ``psi`` is a buffer: valid until the next call.
        """
        p = self.p
        batch = q.shape[:-1]
        if batch != self._batch:
            self._buffers(batch)
        tmp = self._tmp
        e = q - q_d  # eq. 16
        np.multiply(p.k1, e, tmp)
        xbar = np.subtract(dq_d, tmp)  # eq. 20: q̇_d − k1 e
        if p.filtered:
            alpha = xbar if st.k == 0 else st.alpha  # α(0) = x̄₂(0)
            alpha_dot = np.subtract(xbar, alpha)
            np.divide(alpha_dot, p.tau_f, alpha_dot)  # eq. 21
        else:  # BAFC: −k1 (q̇ − q̇_d) + q̈_d
            alpha = xbar
            np.subtract(dq, dq_d, tmp)
            np.multiply(tmp, p.k1, tmp)
            alpha_dot = np.subtract(ddq_d, tmp)
        s = dq - alpha  # eq. 23
        x_q, x_dq, x_acc = self._x_parts  # x = [q, q̇, (q̈)], written in place
        x_q[...] = q
        x_dq[...] = dq
        if p.networks == 2:  # q̈ is not measured (the paper is silent)
            if p.acceleration == "finite_difference" and st.k:  # (q̇_k − q̇_{k−1}) / dt
                np.subtract(dq, st.dq_prev, x_acc)
                np.divide(x_acc, self._dt, x_acc)
            else:  # law.network_acceleration's other estimates
                x_acc[...] = network_acceleration(p, st, dq, ddq_d)
        z = self._z  # eq. 8's memberships, as fuzzy.memberships computes them
        row = self._row
        np.subtract(self._x_b, p.centres_t, z)
        np.multiply(z, p.inv_w, z)
        np.multiply(z, z, z)
        np.minimum.reduce(z, axis=-2, out=row)
        np.subtract(self._row_b, z, z)
        np.exp(z, z)
        np.add.reduce(z, axis=-2, out=row)
        np.divide(z, self._row_b, z)
        np.multiply(self._mu_q, self._mu_x, self._psi4)  # ψ¹, ψ² (eq. 8), from the view of z
        np.einsum("ij,ij->i", self._theta_rows(st.theta), self._psi_rows, out=self._phi_flat)
        robust = self._robust  # eq. 25's robust term, as law.robust_term
        if p.robust == "sign":
            np.sign(s, robust)
        else:
            np.multiply(s, self._inv_eps, robust)
            if p.robust == "tanh":
                np.tanh(robust, robust)
            else:
                np.clip(robust, -1.0, 1.0, out=robust)
        np.multiply(robust, p.rho, robust)
        u = np.subtract(alpha_dot, e)  # eq. 25, in law.control_input's order
        np.multiply(p.k2, s, tmp)
        np.subtract(u, tmp, u)
        for phi in self._phi_k:
            np.subtract(u, phi, u)
        np.subtract(u, robust, u)
        return u, alpha, alpha_dot, s, self._psi

    # --- eqs. 21, 26 -----------------------------------------------------------------
    def advance(self, st: LawState, step: Step, dq: np.ndarray) -> None:
        """:func:`~afbdsc_nlink.control.law.advance` without the anti-windup's keywords."""
        p = self.p
        u, alpha, alpha_dot, s, psi = step
        if p.filtered:
            np.multiply(self._dt, alpha_dot, self._tmp)
            st.alpha = alpha + self._tmp  # eq. 21
        else:
            st.alpha = alpha
        theta = st.theta
        if p.decay != 1.0:
            theta *= p.decay  # σ-modification (not in the paper)
        rates = self._rates  # ±dt Γ⁻¹ s per network and joint
        np.multiply(p.rates, s if s.ndim == 1 else s[..., None, :], rates)
        np.multiply(self._rates_b, psi, self._delta)
        np.add(theta, self._delta, theta)  # eq. 26 (sign: E1)
        if p.theta_max is not None:
            project(theta, p.theta_max)  # projection (not in the paper)
        st.dq_prev = np.array(dq, dtype=float)
        st.s = s
        st.u = u
        st.k += 1
