"""The paper's controller, the AFBDSC (eqs. 16–26), and its comparison BAFC, for n joints.

Per control sample, with ``e = q − q_d``:

* ``x̄₂ = −k1 e + q̇_d`` (eq. 20); filter ``τ_f α̇ + α = x̄₂``, ``α(0) = x̄₂(0)`` (eq. 21)
* ``s = q̇ − α`` (eq. 23)
* ``u = −φ̂¹(q, q̇) − φ̂²(q, q̈) − (d0 + σ1 + σ2) sgn(s) + α̇ − e − k2 s`` (eq. 25)
* ``τ = h0(q, q̇) + M0(q) u`` (eq. 3), by the model's inverse dynamics (RNEA)
* ``θ̇ᵢʲ = +Γⱼᵢ⁻¹ sᵢ ψʲ`` (eq. 26 with the sign corrected: erratum E1, ``docs/errata.md``)
* with ``torque_limit``: ``τ`` clipped to the actuators' limits, and the anti-windup the
  settings name between eq. 25 and eq. 26 (:mod:`afbdsc_nlink.control.windup`; the paper has
  neither)

The equations are the array functions of :mod:`afbdsc_nlink.control.law`; the classes here
hold the parameters and the state and call them. BAFC differs only in ``α̇``: the analytic
derivative of ``x̄₂`` instead of the filter.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np

from .._validate import per_joint
from ..errors import InvalidInputError
from ..fuzzy import FuzzyNetwork, Structure, Universe
from ..fuzzy.basis import rule_count, stacked_sets
from ..model import NominalModel
from . import windup
from .base import Controller, check_dt, torque_limit_of
from .fused import FusedLaw, fusable
from .gains import AfbdscGains, AfbdscSettings
from .law import LawParameters, LawState, Step, advance, control

__all__ = ["AFBDSC", "BAFC"]


class AFBDSC(Controller):
    """The adaptive fuzzy backstepping dynamic-surface controller (eqs. 16–26), n joints.

    Parameters
    ----------
    model : NominalModel
        The nominal model ``M0``, ``h0`` (a :class:`~afbdsc_nlink.model.Robot` or the printed
        two-link arm).
    gains : AfbdscGains
        Default: the paper's.
    settings : AfbdscSettings
        Default: the paper's choices (sign robust term, corrected adaptation sign).
    dt : float
        Control period [s].
    torque_limit : None, "urdf" or (n,)
        The actuators' symmetric limits [N·m] (``"urdf"``: the model's effort limits): the
        torque returned stays within them, and ``settings.anti_windup`` acts on them. None:
        no limits (the paper).

    Attributes
    ----------
    params : LawParameters
        Everything the law needs that is fixed for the run.
    state : LawState
        The filter, the weights and the last sample (``state.theta`` is ``(m, n, rules)``).
    """

    name: ClassVar[str] = "afbdsc"
    #: The DSC filter (eq. 21) gives α̇; BAFC sets this False and differentiates x̄₂.
    filtered: ClassVar[bool] = True

    def __init__(
        self,
        model: NominalModel,
        gains: AfbdscGains | None = None,
        settings: AfbdscSettings | None = None,
        dt: float = 1e-3,
        torque_limit: object = None,
    ) -> None:
        if not isinstance(model, NominalModel):
            raise InvalidInputError(
                f"{self.name}: model must be a NominalModel (e.g. load_robot(...)), got "
                f"{type(model).__name__}"
            )
        self.model = model
        self._nominal = model  # diag M0(q0) of the projection scheme, also in a batch
        self.gains = gains if gains is not None else AfbdscGains()
        self.settings = settings if settings is not None else AfbdscSettings()
        if not isinstance(self.gains, AfbdscGains):
            raise InvalidInputError(f"gains must be AfbdscGains, got {type(self.gains).__name__}")
        if not isinstance(self.settings, AfbdscSettings):
            raise InvalidInputError(
                f"settings must be AfbdscSettings, got {type(self.settings).__name__}"
            )
        self.dt = check_dt(dt)
        self.n = int(model.n)
        self.torque_limit = torque_limit_of(model, torque_limit)
        if self.settings.anti_windup is not None and self.torque_limit is None:
            raise InvalidInputError(
                f"{self.name}: anti_windup={self.settings.anti_windup!r} acts on the actuators' "
                "limits, and the controller has none: give torque_limit ('urdf' or values)",
                field="torque_limit", value=None,
            )  # fmt: skip
        self._universes_used = self._universes(self.settings.universe)
        self.params = self._parameters()
        self.state = LawState.zeros(self.params)
        #: The same law with its temporaries in buffers (per_joint networks; the same bits).
        self._fused = FusedLaw(self.params) if fusable(self.params) else None

    def _parameters(self) -> LawParameters:
        g, s, n, dt = self.gains, self.settings, self.n, self.dt
        tau_f = per_joint("tau_f", g.tau_f, n)
        if self.filtered and np.any(tau_f < dt):
            raise InvalidInputError(
                f"tau_f = {g.tau_f} s is shorter than the control period dt = {dt} s; the "
                "forward-Euler DSC filter needs tau_f >= dt",
                field="gains.tau_f", value=g.tau_f,
            )  # fmt: skip
        k2 = per_joint("k2", g.k2, n)
        if s.anti_windup == "projection" and np.any(dt * k2 >= 1.0):
            raise InvalidInputError(
                f"anti_windup='projection' leaks the saturated joints' weights at rate k2 = "
                f"{g.k2} 1/s: with dt = {dt} s the factor 1 − dt·k2 must stay > 0 (k2 < 1/dt)"
            )
        if dt * s.leakage >= 1.0:
            raise InvalidInputError(
                f"leakage = {s.leakage} 1/s with dt = {dt} s: the forward-Euler decay "
                f"1 − dt·leakage = {1 - dt * s.leakage:g} must stay > 0 (leakage < 1/dt)"
            )
        structure: Structure = (
            ("coupled" if n <= 2 else "per_joint") if s.structure == "auto" else s.structure
        )
        uq, udq, uddq = self._universes_used
        second = [udq] if s.acceleration == "none" else [udq, uddq]
        centres_t, inv_w = stacked_sets(uq, *second)
        sign = 1.0 if s.adaptation_sign == "corrected" else -1.0  # eq. 26 (printed: −, E1)
        rates = [sign * dt / per_joint("gamma1", g.gamma1, n)]
        if s.acceleration != "none":
            rates.append(sign * dt / per_joint("gamma2", g.gamma2, n))
        return LawParameters(
            n=n,
            dt=dt,
            k1=per_joint("k1", g.k1, n),
            k2=k2,
            tau_f=tau_f,
            rho=per_joint("d0", g.d0, n)
            + per_joint("sigma1", g.sigma1, n)
            + per_joint("sigma2", g.sigma2, n),
            rates=np.vstack(rates),
            decay=1.0 - dt * s.leakage,
            theta_max=s.theta_max,
            robust=s.robust,
            inv_eps=1.0 / s.epsilon,
            acceleration=s.acceleration,
            structure=structure,
            rules=rule_count(n, uq.sets, structure),
            centres_t=centres_t,
            inv_w=inv_w,
            filtered=self.filtered,
            limit=self.torque_limit,
            anti_windup=s.anti_windup,  # type: ignore[arg-type]
            leak=1.0 - dt * k2 if s.anti_windup == "projection" else None,
            hold=windup.bypass_samples(tau_f, dt) if s.anti_windup == "bypass" else None,
            acceleration_gain=dt / (dt + 1.0 / (2.0 * np.pi * s.acceleration_cutoff)),
        )

    def _universes(self, spec: object) -> tuple[Universe, Universe, Universe]:
        """The sets of ``(q, q̇, q̈)``: the paper's, the URDF limits', or given ones."""
        n = self.n
        if isinstance(spec, tuple):
            for label, u in zip(("q", "dq", "ddq"), spec, strict=True):
                if u.inputs != n:
                    raise InvalidInputError(
                        f"The {label} universe has {u.inputs} inputs, the robot has n = {n}"
                    )
            return spec  # type: ignore[return-value]
        paper = Universe.paper(n)
        if spec == "paper":
            return paper, paper, paper
        model = self.model
        lower = np.asarray(model.lower, dtype=float)
        upper = np.asarray(model.upper, dtype=float)
        vmax = np.asarray(model.velocity_limit, dtype=float)
        finite = np.isfinite(lower) & np.isfinite(upper) & (upper > lower)
        lower = np.where(finite, lower, -np.pi)
        upper = np.where(finite, upper, np.pi)
        vmax = np.where(np.isfinite(vmax) & (vmax > 0), vmax, np.pi)
        return Universe.from_ranges(lower, upper), Universe.from_ranges(-vmax, vmax), paper

    # --- state -----------------------------------------------------------------------
    def reset(self) -> None:
        """Zero the weights (θ(0) = 0) and restart the filter at the next sample."""
        self.state = LawState.zeros(self.params)

    @property
    def k(self) -> int:
        """Index of the next sample."""
        return self.state.k

    @property
    def alpha(self) -> np.ndarray:
        """DSC filter state α ``(n,)`` [rad/s] (BAFC: the last x̄₂), read-only."""
        return _read_only(self.state.alpha)

    @property
    def s(self) -> np.ndarray:
        """Surface ``s = q̇ − α`` of the last sample ``(n,)`` [rad/s], read-only."""
        return _read_only(self.state.s)

    @property
    def u(self) -> np.ndarray:
        """Control input ``u`` of the last sample ``(n,)`` [rad/s²], read-only."""
        return _read_only(self.state.u)

    @property
    def structure(self) -> Structure:
        """``coupled`` or ``per_joint`` (``auto`` resolved)."""
        return self.params.structure

    @property
    def rules(self) -> int:
        """Rules per output of each network."""
        return self.params.rules

    @property
    def theta1(self) -> np.ndarray:
        """Weights of φ̂¹, ``(n, rules)`` (read-only view)."""
        view = self.state.theta[0].view()
        view.setflags(write=False)
        return view

    @property
    def theta2(self) -> np.ndarray | None:
        """Weights of φ̂², ``(n, rules)`` (read-only view), or None without that network."""
        if self.params.networks < 2:
            return None
        view = self.state.theta[1].view()
        view.setflags(write=False)
        return view

    @property
    def phi1(self) -> FuzzyNetwork:
        """φ̂¹ as a standalone network holding a copy of the current weights."""
        return self._network(0)

    @property
    def phi2(self) -> FuzzyNetwork | None:
        """φ̂² as a standalone network holding a copy of the current weights, or None."""
        return self._network(1) if self.params.networks == 2 else None

    def _network(self, k: int) -> FuzzyNetwork:
        uq, udq, uddq = self._universes_used
        net = FuzzyNetwork(self.n, self.params.structure, uq, udq if k == 0 else uddq)
        net.theta = self.state.theta[k]
        return net

    def theta_norm(self) -> float:
        """``sqrt(‖θ¹‖_F² + ‖θ²‖_F²)``, the norm of all adaptive weights (one dot product)."""
        theta = self.state.theta
        return math.sqrt(float(np.vdot(theta, theta)))

    def describe(self) -> dict[str, Any]:
        """Controller, gains, settings, structure and rule count (JSON-able)."""
        return {
            "controller": self.name,
            "torque_limit": None if self.torque_limit is None else self.torque_limit.tolist(),
            "gains": dict(vars(self.gains)),
            "settings": {
                k: (v if isinstance(v, str | float | int | type(None)) else repr(v))
                for k, v in vars(self.settings).items()
            },
            "structure": self.params.structure,
            "rules": self.params.rules,
        }

    # --- the control law --------------------------------------------------------------
    def torque(
        self,
        t: float,
        q: np.ndarray,
        dq: np.ndarray,
        q_d: np.ndarray,
        dq_d: np.ndarray,
        ddq_d: np.ndarray,
    ) -> np.ndarray:
        """One control period: returns ``τ = h0 + M0 u`` ``(n,)`` [N·m] (eqs. 3, 16–26).

        With a ``torque_limit`` the torque is clipped to it (and the anti-windup, if set, tells
        the adaptive law); states ``(B, n)`` give ``(B, n)``.
        """
        p = self.params
        exact = None
        if p.anti_windup == "bypass" and p.filtered:  # the filter bypassed after saturation
            exact = self.state.hold > 0.0
            if not exact.any():
                exact = None
        fused = self._fused if exact is None else None
        if fused is not None:  # the same equations, their temporaries in buffers
            sample = fused.control(self.state, q, dq, q_d, dq_d, ddq_d)  # eqs. 16–25
        else:
            sample = control(p, self.state, q, dq, q_d, dq_d, ddq_d, exact=exact)
        tau = self.model.inverse_dynamics(q, dq, sample[0])  # eq. 3: h0 + M0 u
        limit = p.limit
        if p.anti_windup is None:  # eqs. 21, 26 by forward Euler (blind to any clipping)
            if fused is not None:
                fused.advance(self.state, sample, dq)
            else:
                advance(p, self.state, sample, dq)
            return tau if limit is None else np.clip(tau, -limit, limit)  # the actuators
        applied = np.clip(tau, -limit, limit)  # type: ignore[operator]
        self._advance_anti_windup(sample, q, dq, tau, applied)
        return applied

    def _advance_anti_windup(
        self, sample: Step, q: np.ndarray, dq: np.ndarray, tau: np.ndarray, applied: np.ndarray
    ) -> None:
        """Eqs. 21, 26 with the scheme of ``settings.anti_windup`` (:mod:`.windup`)."""
        p, st = self.params, self.state
        over = windup.excess(tau, applied)
        s = sample[3]
        if p.anti_windup in ("conditional", "bypass"):
            advance(p, st, sample, dq, s_adapt=windup.conditional_surface(s, over, p.rates[0]))
            if p.anti_windup == "bypass":
                st.hold = windup.bypass_hold(over, st.hold, p.hold)  # type: ignore[arg-type]
        elif p.anti_windup == "augmented":
            chi = st.chi
            advance(p, st, sample, dq, s_adapt=s - chi)  # adapts on s − χ (χ = 0: the paper)
            hit = over != 0.0
            if hit.any():  # Δu = M0⁻¹(τ_sat − τ), exactly 0 for a run that is not saturated
                du = self.model.forward_dynamics(q, dq, applied) - sample[0]
                du = np.where(hit.any(axis=-1, keepdims=True), du, 0.0)
            else:
                du = np.zeros_like(s)
            st.chi = windup.deficit_filter(chi, du, p.k2, p.dt)
        else:  # projection
            if st.k == 0:  # the radius from the arm where it starts: τ̄_i / M0_ii(q0)
                mass = self._mass_diagonal(q)
                st.theta_bound = windup.projection_bound(p.limit, mass, p.networks)  # type: ignore[arg-type]
            leak = np.where(over != 0.0, p.leak, 1.0)  # type: ignore[arg-type]
            advance(p, st, sample, dq, leak=leak, bound=st.theta_bound)

    def _mass_diagonal(self, q: np.ndarray) -> np.ndarray:
        """``diag M0(q)`` ``(..., n)`` [kg·m²], by CRBA of the nominal model row by row."""
        if q.ndim == 1:
            return np.diag(self._nominal.mass_matrix(q)).copy()
        return np.array([np.diag(self._nominal.mass_matrix(row)) for row in q])

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(n={self.n}, structure={self.params.structure!r}, "
            f"rules={self.params.rules}, dt={self.dt})"
        )


class BAFC(AFBDSC):
    """The paper's comparison: backstepping adaptive fuzzy control, no DSC filter.

    ``α = x̄₂`` and ``α̇ = −k1 (q̇ − q̇_d) + q̈_d`` analytically; everything else as AFBDSC.
    ``tau_f`` is unused.
    """

    name: ClassVar[str] = "bafc"
    filtered: ClassVar[bool] = False


def _read_only(a: np.ndarray) -> np.ndarray:
    view = a.view()
    view.setflags(write=False)
    return view
