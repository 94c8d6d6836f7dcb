"""The AFBDSC law, one function per equation, on arrays with a leading batch axis.

Every function takes ``(..., n)`` arrays (one run: ``(n,)``; ``B`` runs: ``(B, n)``) and
per-joint gains ``(n,)``, and computes each run's numbers by the same operations in the same
order, so one run and a batch of one agree bit for bit. :func:`control` is one sample of
eqs. 16–25 (pure); :func:`advance` moves the filter and the weights on by forward Euler
(eqs. 21, 26). :class:`~afbdsc_nlink.control.afbdsc.AFBDSC` holds a :class:`LawState` and
calls the two; a batched simulator calls the same two on ``(B, n)`` arrays.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..fuzzy import Structure, adapt, bases, memberships, outputs, project
from .gains import Acceleration, Robust
from .windup import project_rows

__all__ = [
    "LawParameters",
    "LawState",
    "advance",
    "control",
    "control_input",
    "filter_derivative",
    "network_acceleration",
    "robust_term",
    "surface",
    "virtual_control",
    "virtual_control_derivative",
]


def virtual_control(e: np.ndarray, dq_d: np.ndarray, k1: np.ndarray) -> np.ndarray:
    """``x̄₂ = −k1 e + q̇_d`` (eq. 20), ``(..., n)`` [rad/s]."""
    return dq_d - k1 * e


def filter_derivative(xbar: np.ndarray, alpha: np.ndarray, tau_f: np.ndarray) -> np.ndarray:
    """``α̇ = (x̄₂ − α) / τ_f``, the DSC filter ``τ_f α̇ + α = x̄₂`` (eq. 21), [rad/s²]."""
    return (xbar - alpha) / tau_f


def virtual_control_derivative(
    dq: np.ndarray, dq_d: np.ndarray, ddq_d: np.ndarray, k1: np.ndarray
) -> np.ndarray:
    """``d x̄₂/dt = −k1 (q̇ − q̇_d) + q̈_d``, analytically (BAFC's ``α̇``, no filter) [rad/s²]."""
    return ddq_d - k1 * (dq - dq_d)


def surface(dq: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """``s = q̇ − α`` (eq. 23), ``(..., n)`` [rad/s]."""
    return dq - alpha


def robust_term(s: np.ndarray, rho: np.ndarray, robust: Robust, inv_eps: float) -> np.ndarray:
    """``(d0 + σ1 + σ2) sgn(s)`` of eq. 25, or a boundary layer ``tanh(s/ε)``, ``sat(s/ε)``.

    The paper's ``sgn`` chatters at the sampling rate (erratum E5); ``sgn(0) = 0``.
    """
    if robust == "sign":
        return rho * np.sign(s)
    if robust == "tanh":
        return rho * np.tanh(s * inv_eps)
    return rho * np.clip(s * inv_eps, -1.0, 1.0)


def control_input(
    alpha_dot: np.ndarray,
    e: np.ndarray,
    s: np.ndarray,
    k2: np.ndarray,
    phi: np.ndarray,
    robust: np.ndarray,
) -> np.ndarray:
    """``u = −φ̂¹ − φ̂² − (d0 + σ1 + σ2) sgn(s) + α̇ − e − k2 s`` (eq. 25), [rad/s²].

    ``phi`` is ``(..., m, n)``, the outputs of the ``m`` networks (φ̂¹, and φ̂² if used).
    """
    if phi.ndim == 2:  # one run: (m, n)
        u = alpha_dot - e - k2 * s - phi[0]
        for k in range(1, phi.shape[0]):
            u -= phi[k]
    else:
        u = alpha_dot - e - k2 * s - phi[..., 0, :]
        for k in range(1, phi.shape[-2]):
            u -= phi[..., k, :]
    u -= robust
    return u


@dataclass(frozen=True, eq=False)
class LawParameters:
    """Everything the law needs that does not change during a run (per-joint ``(n,)`` arrays).

    Built by :class:`~afbdsc_nlink.control.afbdsc.AFBDSC` from its gains, settings and model.
    """

    n: int
    dt: float
    k1: np.ndarray
    k2: np.ndarray
    tau_f: np.ndarray
    rho: np.ndarray  # d0 + σ1 + σ2 of eq. 25
    rates: np.ndarray  # (m, n): ±dt Γ⁻¹ per network and joint (eq. 26, forward Euler)
    decay: float  # 1 − dt · leakage (σ-modification; 1 = none)
    theta_max: float | None
    robust: Robust
    inv_eps: float
    acceleration: Acceleration
    structure: Structure
    rules: int
    centres_t: np.ndarray  # (L, (1 + m) n): the sets of [q, q̇, q̈]
    inv_w: np.ndarray  # ((1 + m) n,)
    filtered: bool  # True: the DSC filter (AFBDSC); False: analytic derivative (BAFC)
    limit: np.ndarray | None = None  # (n,) the actuators' limits [N·m] (not in the paper)
    anti_windup: str | None = None  # the scheme of control.windup, None: the paper's law
    leak: np.ndarray | None = None  # (n,) 1 − dt k2: the projection scheme's leak per sample
    hold: np.ndarray | None = None  # (n,) the bypass scheme's samples of bypass after saturation
    acceleration_gain: float = 1.0  # filtered_difference's a = dt / (dt + 1/(2π f_c))
    networks: int = field(init=False)  # m: 1 (φ̂¹ only) or 2 (φ̂¹ and φ̂²)

    def __post_init__(self) -> None:
        object.__setattr__(self, "networks", int(self.rates.shape[0]))


@dataclass(eq=False)
class LawState:
    """What the law remembers between samples, for one run or a batch ``(...)``.

    Attributes
    ----------
    k : int
        The next sample's index (0 before the first), shared by a batch: the runs of a batch
        start together (one cannot be restarted alone).
    alpha : (..., n)
        DSC filter state α [rad/s].
    dq_prev : (..., n)
        Last measured velocity, for the finite-difference ``q̈`` [rad/s].
    theta : (..., m, n, rules)
        Fuzzy weights of φ̂¹ (and φ̂²).
    s, u : (..., n)
        Surface and control input of the last sample.
    chi : (..., n)
        The anti-windup's ``χ``, the part of ``s`` the saturation deficit made (``augmented``;
        0 otherwise) [rad/s].
    theta_bound : (..., n)
        The ``projection`` scheme's radius of each weight row (inf until the first sample).
    hold : (..., n)
        The ``bypass`` scheme's countdown: the next sample bypasses the DSC filter of the
        joints where it is above 0 [samples].
    """

    k: int
    alpha: np.ndarray
    dq_prev: np.ndarray
    theta: np.ndarray
    s: np.ndarray
    u: np.ndarray
    chi: np.ndarray
    theta_bound: np.ndarray
    hold: np.ndarray
    ddq_prev: np.ndarray | None = None  # filtered_difference's last q̈ [rad/s²]

    @classmethod
    def zeros(cls, p: LawParameters, batch: tuple[int, ...] = ()) -> LawState:
        """θ(0) = 0 and the filter restarted at the next sample."""
        n = p.n
        return cls(
            k=0,
            alpha=np.zeros((*batch, n)),
            dq_prev=np.zeros((*batch, n)),
            theta=np.zeros((*batch, p.networks, n, p.rules)),
            s=np.zeros((*batch, n)),
            u=np.zeros((*batch, n)),
            chi=np.zeros((*batch, n)),
            theta_bound=np.full((*batch, n), np.inf),
            hold=np.zeros((*batch, n)),
            ddq_prev=np.zeros((*batch, n)) if p.acceleration == "filtered_difference" else None,
        )

    def keep(self, rows: np.ndarray) -> None:
        """Keep only the runs at ``rows`` of a batch, in that order."""
        self.alpha = self.alpha[rows]
        self.dq_prev = self.dq_prev[rows]
        self.theta = np.ascontiguousarray(self.theta[rows])
        self.s = self.s[rows]
        self.u = self.u[rows]
        self.chi = self.chi[rows]
        self.theta_bound = self.theta_bound[rows]
        self.hold = self.hold[rows]
        if self.ddq_prev is not None:
            self.ddq_prev = self.ddq_prev[rows]


Step = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def control(
    p: LawParameters,
    st: LawState,
    q: np.ndarray,
    dq: np.ndarray,
    q_d: np.ndarray,
    dq_d: np.ndarray,
    ddq_d: np.ndarray,
    *,
    exact: np.ndarray | None = None,
) -> Step:
    """One sample of eqs. 16–25 (nothing is modified): ``(u, alpha, alpha_dot, s, psi)``.

    ``u`` ``(..., n)`` is the acceleration-level input of eq. 3 (``τ = h0 + M0 u``); the
    rest is what :func:`advance` needs. ``exact`` ``(..., n)`` bool: the joints whose DSC
    filter is bypassed this sample, ``α = x̄₂`` and ``α̇`` its exact derivative (the
    ``bypass`` anti-windup, :mod:`~afbdsc_nlink.control.windup`; not in the paper).
    """
    e = q - q_d  # eq. 16, the tracking error [rad]
    xbar = virtual_control(e, dq_d, p.k1)  # eq. 20
    if p.filtered:
        alpha = xbar if st.k == 0 else st.alpha  # α(0) = x̄₂(0)
        alpha_dot = filter_derivative(xbar, alpha, p.tau_f)  # eq. 21
        if exact is not None:  # the bypass scheme: the BAFC's α, α̇ on those joints
            alpha = np.where(exact, xbar, alpha)
            alpha_dot = np.where(
                exact, virtual_control_derivative(dq, dq_d, ddq_d, p.k1), alpha_dot
            )
    else:  # BAFC: no filter, α = x̄₂ differentiated analytically
        alpha, alpha_dot = xbar, virtual_control_derivative(dq, dq_d, ddq_d, p.k1)
    s = surface(dq, alpha)  # eq. 23
    if p.networks == 1:
        x = np.concatenate((q, dq), axis=-1)
    else:  # q̈ is not measured (the paper is silent): see network_acceleration
        x = np.concatenate((q, dq, network_acceleration(p, st, dq, ddq_d)), axis=-1)
    psi = bases(memberships(x, p.centres_t, p.inv_w), p.n, p.structure)  # ψ¹, ψ²: eq. 8
    phi = outputs(st.theta, psi, p.structure)  # φ̂¹, φ̂²: eq. 11
    u = control_input(alpha_dot, e, s, p.k2, phi, robust_term(s, p.rho, p.robust, p.inv_eps))
    return u, alpha, alpha_dot, s, psi  # u: eq. 25


def network_acceleration(
    p: LawParameters, st: LawState, dq: np.ndarray, ddq_d: np.ndarray
) -> np.ndarray:
    """The ``q̈`` φ̂²(q, q̈) sees: it is not measured, and the paper is silent on it.

    ``finite_difference``: ``(q̇_k − q̇_{k−1}) / dt``, 0 at k = 0; ``filtered_difference``: it
    low-passed, ``a x_k + (1 − a) q̈_{k−1}`` (not in the paper); ``reference``: ``q̈_d``.
    """
    if p.acceleration == "reference":  # one q̈_d (n,) for a whole batch (..., n)
        return ddq_d if ddq_d.shape == dq.shape else np.broadcast_to(ddq_d, dq.shape)
    if st.k == 0:
        return np.zeros_like(dq)
    ddq = (dq - st.dq_prev) / p.dt
    if st.ddq_prev is not None:  # filtered_difference
        a = p.acceleration_gain
        return a * ddq + (1.0 - a) * st.ddq_prev
    return ddq


def advance(
    p: LawParameters,
    st: LawState,
    step: Step,
    dq: np.ndarray,
    *,
    s_adapt: np.ndarray | None = None,
    leak: np.ndarray | None = None,
    bound: np.ndarray | None = None,
) -> None:
    """Move the state on after ``u`` is computed: eq. 21's filter and eq. 26 by forward Euler.

    ``θ̇ = +Γ⁻¹ s ψ`` (eq. 26 prints ``−``: erratum E1; ``rates`` carries the sign), with the
    optional σ-modification (``θ ← (1 − dt·leakage) θ`` first) and norm projection, neither
    in the paper. The anti-windup (:mod:`~afbdsc_nlink.control.windup`, not in the paper)
    enters by three keywords: ``s_adapt`` ``(..., n)``, the surface the weights integrate
    instead of ``s``; ``leak`` ``(..., n)``, a factor on each joint's weights before the
    update; ``bound`` ``(..., n)``, the radius each joint's weight rows are projected onto.
    """
    u, alpha, alpha_dot, s, psi = step
    if p.filtered:
        st.alpha = alpha + p.dt * alpha_dot  # eq. 21
    else:
        st.alpha = alpha
    if p.decay != 1.0:
        st.theta *= p.decay  # σ-modification (not in the paper)
    if leak is not None:  # the projection scheme's leak of the saturated joints
        st.theta *= leak[..., None, :, None]
    sa = s if s_adapt is None else s_adapt
    rates = p.rates * (sa if sa.ndim == 1 else sa[..., None, :])  # ±dt Γ⁻¹ s, (..., m, n)
    adapt(st.theta, rates, psi, p.structure)  # eq. 26 (sign: E1)
    if p.theta_max is not None:
        project(st.theta, p.theta_max)  # projection (not in the paper)
    if bound is not None:
        project_rows(st.theta, bound)  # the projection scheme's ball per joint
    if st.ddq_prev is not None:  # the filtered q̈ this sample's control used
        st.ddq_prev = network_acceleration(p, st, dq, dq)
    st.dq_prev = np.array(dq, dtype=float)
    st.s = s
    st.u = u
    st.k += 1
