"""The kernel of ``compiled_probe.py``: the fused AFBDSC law of one sample, in numba.

A benchmark's code, not the library's: :func:`law_step` transcribes
:class:`afbdsc_nlink.control.fused.FusedLaw` (``per_joint`` networks, the filtered law,
``finite_difference`` q̈, the ``sign`` robust term; no leakage, projection or anti-windup)
element by element in the numpy path's order of operations, compiled once and cached
(``cache=True``, numba's cache beside this file). Importing it needs numba.
:class:`kernel_in_the_loop` puts the kernel in place of ``FusedLaw``'s two methods within a
block, for whole runs.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: dot modes of the kernel: left to right, numpy einsum's loop at 2 and at 4 lanes.
DOT_MODES = {"seq": 1, "lanes2": 2, "lanes4": 4}
#: The dot mode of the kernel in the closed loop: numpy's (``closed_loop`` also runs ``seq``,
#: a control that the comparison sees a difference where there is one).
LOOP_LANES = DOT_MODES["lanes2"]


@njit(cache=True, fastmath=False)
def law_step(
    q, dq, q_d, dq_d, ddq_d,  # (B, n), the reference (B, n) or (1, n); ddq_d unused here
    k, alpha_prev, dq_prev, theta,  # the state: theta (B, m, n, LL) updated in place
    k1, k2, tau_f, rho, rates, dt, centres_t, inv_w, lanes,  # the parameters
    u, alpha_dot, s, alpha_new, zexp, rowsum, mu, psi, phi,  # outputs
):  # fmt: skip
    """Eqs. 16–26 of one sample for a batch ``(B, n)``: fused.FusedLaw's operations.

    ``lanes`` picks the order of ``φ̂ = θ·ψ``: 1 left to right; 2 or 4 the order of numpy's
    einsum loop ``contig_contig_outstride0_two`` at that vector width: ``lanes``
    accumulators, blocks of ``4·lanes`` elements whose four products per lane enter from the
    last to the first (``ab3 = a3 b3 + acc; …; acc = a0 b0 + ab1``, unfused: numpy's x86-64
    baseline has no FMA), a tail of ``lanes`` at a time with zeros past the end, the lanes
    added pairwise, the sum added to the zeroed output.
    """
    B, n = q.shape
    L, inputs = centres_t.shape
    m = rates.shape[0]
    LL = L * L
    x = np.empty(inputs)
    z = np.empty((L, inputs))
    shared = q_d.shape[0] == 1  # one reference row (1, n) for the whole batch
    for b in range(B):
        br = 0 if shared else b
        for i in range(n):
            e = q[b, i] - q_d[br, i]  # eq. 16
            xbar = dq_d[br, i] - k1[i] * e  # eq. 20
            a = xbar if k == 0 else alpha_prev[b, i]
            ad = (xbar - a) / tau_f[i]  # eq. 21
            si = dq[b, i] - a  # eq. 23
            alpha_dot[b, i] = ad
            s[b, i] = si
            alpha_new[b, i] = a + dt[i] * ad  # eq. 21, forward Euler
            x[i] = q[b, i]
            x[n + i] = dq[b, i]
            if inputs > 2 * n:
                x[2 * n + i] = (dq[b, i] - dq_prev[b, i]) / dt[i] if k else 0.0
        for c in range(inputs):  # eq. 8's memberships, normalised by their largest
            lo = np.inf
            for r_ in range(L):
                d = (x[c] - centres_t[r_, c]) * inv_w[c]
                d = d * d
                z[r_, c] = d
                if r_ == 0 or d < lo:  # np.minimum: the first of equals, no NaN here
                    lo = d
            total = 0.0
            for r_ in range(L):
                v = np.exp(lo - z[r_, c])
                zexp[b, r_, c] = v
                z[r_, c] = v
                total = total + v  # add.reduce over the sets axis: one row at a time
            rowsum[b, c] = total
            for r_ in range(L):
                z[r_, c] = z[r_, c] / total
                mu[b, r_, c] = z[r_, c]
        for net in range(m):
            for i in range(n):
                c = n + net * n + i
                row = psi[b, net, i]
                for a_ in range(L):
                    for b_ in range(L):
                        row[a_ * L + b_] = z[a_, i] * z[b_, c]
                w = theta[b, net, i]
                if lanes == 1:
                    acc = 0.0
                    for j in range(LL):
                        acc = acc + w[j] * row[j]
                    phi[b, net, i] = 0.0 + acc
                    continue
                acc0 = acc1 = acc2 = acc3 = 0.0
                j = 0
                while LL - j >= 4 * lanes:
                    for lane in range(lanes):
                        ab = w[j + 3 * lanes + lane] * row[j + 3 * lanes + lane]
                        ab = ab + (acc0, acc1, acc2, acc3)[lane]
                        ab = w[j + 2 * lanes + lane] * row[j + 2 * lanes + lane] + ab
                        ab = w[j + lanes + lane] * row[j + lanes + lane] + ab
                        ab = w[j + lane] * row[j + lane] + ab
                        if lane == 0:
                            acc0 = ab
                        elif lane == 1:
                            acc1 = ab
                        elif lane == 2:
                            acc2 = ab
                        else:
                            acc3 = ab
                    j += 4 * lanes
                while j < LL:
                    acc0 = w[j] * row[j] + acc0
                    acc1 = (w[j + 1] * row[j + 1] if j + 1 < LL else 0.0 * 0.0) + acc1
                    if lanes == 4:
                        acc2 = (w[j + 2] * row[j + 2] if j + 2 < LL else 0.0 * 0.0) + acc2
                        acc3 = (w[j + 3] * row[j + 3] if j + 3 < LL else 0.0 * 0.0) + acc3
                    j += lanes
                total = acc0 + acc1 if lanes == 2 else (acc0 + acc1) + (acc2 + acc3)
                phi[b, net, i] = 0.0 + total
        for i in range(n):
            si = s[b, i]
            sg = 1.0 if si > 0.0 else (-1.0 if si < 0.0 else si)  # np.sign
            ui = alpha_dot[b, i] - (q[b, i] - q_d[br, i])  # eq. 25 in the law's order
            ui = ui - k2[i] * si
            for net in range(m):
                ui = ui - phi[b, net, i]
            u[b, i] = ui - sg * rho[i]
        for net in range(m):  # eq. 26: θ += (±dt Γ⁻¹ s) ψ
            for i in range(n):
                r = rates[net, i] * s[b, i]
                for j in range(LL):
                    theta[b, net, i, j] = theta[b, net, i, j] + r * psi[b, net, i, j]


#: The same source with LLVM's fast-math flags (contraction into FMA, reassociation,
#: reciprocals): what the bits would be if the kernel let the compiler choose. Not cached
#: (it shares law_step's name).
law_step_fast = njit(cache=False, fastmath=True)(law_step.py_func)


# --- the kernel in the closed loop --------------------------------------------------------
def _kernel_control(self, st, q, dq, q_d, dq_d, ddq_d):
    """FusedLaw.control by the kernel; it also moves θ on (read by nothing before advance).

    Lean on numpy calls: a 1-D array enters as ``v[None]`` (a view), one reference row
    serves a whole batch inside the kernel, and the scratch is made once per batch shape.
    """
    p = self.p
    one = q.ndim == 1
    scratch = self.__dict__.get("_kernel_scratch")
    if scratch is None or scratch[0] != q.shape:
        n, m = p.n, p.networks
        L, inputs = p.centres_t.shape
        B = 1 if one else q.shape[0]
        scratch = (q.shape, np.empty((B, L, inputs)), np.empty((B, inputs)),
                   np.empty((B, L, inputs)), np.empty((B, m, n, L * L)), np.empty((B, m, n)),
                   np.full(n, p.dt), (B, n), (B, m, n, L * L))  # fmt: skip
        self._kernel_scratch = scratch
    _, zexp, rowsum, mu, psi, phi, dt, shape, theta_shape = scratch
    u, alpha_dot, s, alpha_new = (np.empty(shape) for _ in range(4))  # the state keeps these
    alpha = np.subtract(dq_d, p.k1 * (q - q_d)) if st.k == 0 else st.alpha  # α(0) = x̄₂(0)
    theta = st.theta
    if one:
        q, dq, alpha_prev, dq_prev = q[None], dq[None], st.alpha[None], st.dq_prev[None]
        theta = theta[None]
    else:
        alpha_prev, dq_prev = st.alpha, st.dq_prev
    q_d, dq_d, ddq_d = (v[None] if v.ndim == 1 else v for v in (q_d, dq_d, ddq_d))
    law_step(q, dq, q_d, dq_d, ddq_d, st.k, alpha_prev, dq_prev, theta, p.k1, p.k2, p.tau_f,
             p.rho, p.rates, dt, p.centres_t, p.inv_w, LOOP_LANES, u, alpha_dot, s, alpha_new,
             zexp, rowsum, mu, psi, phi)  # fmt: skip
    if one:
        self._kernel_alpha = alpha_new[0]
        return u[0], alpha, alpha_dot[0], s[0], psi[0]
    self._kernel_alpha = alpha_new
    return u, alpha, alpha_dot, s, psi


def _kernel_advance(self, st, step, dq):
    """FusedLaw.advance after :func:`_kernel_control` (θ already moved on)."""
    st.alpha = self._kernel_alpha
    st.dq_prev = np.array(dq, dtype=float)
    st.s = step[3]
    st.u = step[0]
    st.k += 1


class kernel_in_the_loop:
    """Within the block, every FusedLaw computes by the kernel (the defaults' law only)."""

    def __init__(self, lanes: int = LOOP_LANES) -> None:
        self.lanes = lanes

    def __enter__(self):
        from afbdsc_nlink.control import fused

        self._saved = fused.FusedLaw.control, fused.FusedLaw.advance
        fused.FusedLaw.control = _kernel_control  # type: ignore[method-assign]
        fused.FusedLaw.advance = _kernel_advance  # type: ignore[method-assign]
        global LOOP_LANES
        self._lanes, LOOP_LANES = LOOP_LANES, self.lanes
        return self

    def __exit__(self, *exc):
        from afbdsc_nlink.control import fused

        fused.FusedLaw.control, fused.FusedLaw.advance = self._saved  # type: ignore[method-assign]
        global LOOP_LANES
        LOOP_LANES = self._lanes
