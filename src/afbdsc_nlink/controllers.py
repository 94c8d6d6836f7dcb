"""Discrete-time controllers: the paper's AFBDSC, its BAFC baseline, computed torque, PD + G.

Every controller has the same interface and works outside our simulator::

    ctrl.reset()
    for each control period k:
        tau = ctrl.step(t_k, q_k, dq_k, reference_k)   # reference_k = (q_d, dq_d, ddq_d)

so that it can drive another simulator or a real arm. ``step`` is called once per control
period ``dt`` and returns the torque ``(n,)`` [N·m] to hold over that period; internal states
(the DSC filter ``α`` and the fuzzy weights ``θ``) advance by forward Euler after ``u`` is
computed.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields
from typing import Any, Literal

import numpy as np
import pinocchio as pin

from .errors import InvalidInputError
from .fuzzy import FuzzyBank, FuzzyNetwork, Universe
from .reference import ReferenceSample
from .robot import NominalModel, Robot

__all__ = [
    "AFBDSC",
    "BAFC",
    "AfbdscGains",
    "AfbdscSettings",
    "ComputedTorque",
    "Controller",
    "PDGravity",
]

GainValue = float | tuple[float, ...]


def _gain_tuple(name: str, value: Any, *, allow_zero: bool) -> GainValue:
    try:
        arr = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError) as exc:
        msg = f"{name} must be a number or a 1-D sequence, got {value!r}"
        raise InvalidInputError(msg) from exc
    if arr.ndim != 1 or arr.size == 0:
        raise InvalidInputError(f"{name} must be a number or a 1-D sequence, got {value!r}")
    ok = arr >= 0 if allow_zero else arr > 0
    if not (np.all(np.isfinite(arr)) and np.all(ok)):
        need = ">= 0" if allow_zero else "> 0"
        raise InvalidInputError(f"{name} must be finite and {need}, got {value!r}")
    return float(arr[0]) if arr.size == 1 and np.ndim(value) == 0 else tuple(arr.tolist())


def _per_joint(name: str, value: GainValue, n: int) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.size == 1:
        return np.full(n, arr[0])
    if arr.shape != (n,):
        raise InvalidInputError(
            f"{name} has {arr.size} per-joint values but the robot has n = {n} joints"
        )
    return arr.copy()


@dataclass(frozen=True)
class AfbdscGains:
    """Gains of eqs. 20–26; each is a number or one value per joint. Defaults: the paper's.

    Parameters
    ----------
    k1 : float or (n,)
        Virtual-control gain of eq. 20 [1/s], > 0.
    k2 : float or (n,)
        Surface gain of eq. 25 [1/s], > 0.
    tau_f : float or (n,)
        DSC filter time constant of eq. 21 [s], > 0 and not shorter than the control period.
    gamma1, gamma2 : float or (n,)
        Adaptation gains ``Γ_1i``, ``Γ_2i`` of eq. 26 (the law uses ``Γ⁻¹``), > 0.
    d0 : float or (n,)
        Disturbance bound of eq. 6 [rad/s²], >= 0.
    sigma1, sigma2 : float or (n,)
        Approximation-error bounds of eq. 14 [rad/s²], >= 0.
    """

    k1: GainValue = 100.0
    k2: GainValue = 25.0
    tau_f: GainValue = 0.04
    gamma1: GainValue = 0.01
    gamma2: GainValue = 0.01
    d0: GainValue = 1.0
    sigma1: GainValue = 2.0
    sigma2: GainValue = 2.0

    def __post_init__(self) -> None:
        for f in fields(self):
            allow_zero = f.name in ("d0", "sigma1", "sigma2")
            object.__setattr__(
                self, f.name, _gain_tuple(f.name, getattr(self, f.name), allow_zero=allow_zero)
            )

    def replace(self, **changes: object) -> AfbdscGains:
        """A copy with some gains changed (unknown names are refused)."""
        names = {f.name for f in fields(self)}
        unknown = sorted(set(changes) - names)
        if unknown:
            raise InvalidInputError(f"Unknown gain(s) {unknown}; the gains are {sorted(names)}")
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        values.update(changes)
        return AfbdscGains(**values)  # type: ignore[arg-type]


Robust = Literal["sign", "tanh", "sat"]
Acceleration = Literal["finite_difference", "reference", "none"]


@dataclass(frozen=True)
class AfbdscSettings:
    """Structural choices of the AFBDSC (and BAFC) that are not gains.

    Parameters
    ----------
    structure : {"auto", "coupled", "per_joint"}
        Fuzzy network structure; ``auto`` is ``coupled`` (the paper) for n <= 2 and
        ``per_joint`` beyond.
    universe : {"paper", "limits"} or tuple of three Universe
        Fuzzy sets of the inputs ``(q, q̇, q̈)``: the paper's five sets on every input, sets
        spread over the URDF position and velocity limits (``q̈`` keeps the paper's), or three
        explicit ``Universe`` objects of ``n`` inputs each.
    acceleration : {"finite_difference", "reference", "none"}
        The ``q̈`` fed to φ̂²: ``(q̇_k − q̇_{k−1})/dt`` (0 at k = 0), ``q̈_d``, or no φ̂² network.
    robust : {"sign", "tanh", "sat"}
        The robust term of eq. 25: ``sgn(s)`` (the paper) or a boundary layer of width
        ``epsilon``.
    epsilon : float
        Boundary-layer width [rad/s], > 0 (unused with ``sign``).
    adaptation_sign : {"corrected", "printed"}
        ``θ̇ = +Γ⁻¹ s ψ`` (corrected, SPEC E1) or the printed ``−Γ⁻¹ s ψ`` of eq. 26.
    leakage : float
        σ-modification rate [1/s], >= 0: ``θ̇ = ±Γ⁻¹ s ψ − leakage · θ``.
    theta_max : float or None
        If set, each weight row ``θ_i`` is projected back onto the ball ``‖θ_i‖ <= theta_max``.
    """

    structure: Literal["auto", "coupled", "per_joint"] = "auto"
    universe: str | tuple[Universe, Universe, Universe] = "paper"
    acceleration: Acceleration = "finite_difference"
    robust: Robust = "sign"
    epsilon: float = 0.05
    adaptation_sign: Literal["corrected", "printed"] = "corrected"
    leakage: float = 0.0
    theta_max: float | None = None

    def __post_init__(self) -> None:
        _choice("structure", self.structure, ("auto", "coupled", "per_joint"))
        if isinstance(self.universe, str):
            _choice("universe", self.universe, ("paper", "limits"))
        elif not (
            isinstance(self.universe, tuple)
            and len(self.universe) == 3
            and all(isinstance(u, Universe) for u in self.universe)
        ):
            raise InvalidInputError(
                "universe must be 'paper', 'limits' or a tuple of three Universe objects "
                f"(q, dq, ddq), got {self.universe!r}"
            )
        _choice("acceleration", self.acceleration, ("finite_difference", "reference", "none"))
        _choice("robust", self.robust, ("sign", "tanh", "sat"))
        _choice("adaptation_sign", self.adaptation_sign, ("corrected", "printed"))
        if not (math.isfinite(self.epsilon) and self.epsilon > 0):
            raise InvalidInputError(f"epsilon must be finite and > 0 rad/s, got {self.epsilon}")
        if not (math.isfinite(self.leakage) and self.leakage >= 0):
            raise InvalidInputError(f"leakage must be finite and >= 0 1/s, got {self.leakage}")
        if self.theta_max is not None and not (
            math.isfinite(self.theta_max) and self.theta_max > 0
        ):
            raise InvalidInputError(
                f"theta_max must be finite and > 0 or None, got {self.theta_max}"
            )


def _choice(name: str, value: object, allowed: Sequence[str]) -> None:
    if value not in allowed:
        raise InvalidInputError(f"{name} must be one of {list(allowed)}, got {value!r}")


def _inverse_dynamics(model: NominalModel) -> Callable[..., np.ndarray]:
    """``(q, q̇, q̈) -> M0 q̈ + h0``: RNEA on the robot's own data, without the wrapper's frame."""
    if isinstance(model, Robot):
        return functools.partial(pin.rnea, model.model, model.data)
    return model.inverse_dynamics


def _check_dt(dt: float) -> float:
    if not (isinstance(dt, int | float) and math.isfinite(dt) and dt > 0):
        raise InvalidInputError(f"control period dt must be a finite number > 0 s, got {dt!r}")
    return float(dt)


class Controller:
    """Base class of the discrete-time controllers (``reset`` then ``step`` every ``dt``)."""

    name = "controller"
    n: int
    dt: float

    def reset(self) -> None:
        """Forget all internal state; the next ``step`` is sample k = 0."""

    def step(
        self, t: float, q: np.ndarray, dq: np.ndarray, reference: ReferenceSample
    ) -> np.ndarray:  # pragma: no cover - abstract
        """Return the torque ``(n,)`` [N·m] to hold over the next control period."""
        raise NotImplementedError

    def theta_norm(self) -> float:
        """Norm of all adaptive weights (0 for controllers that do not adapt)."""
        return 0.0

    def _check_state(self, q: np.ndarray, dq: np.ndarray, reference: ReferenceSample) -> None:
        n = self.n
        for label, value in (
            ("q", q),
            ("dq", dq),
            *zip(("q_d", "dq_d", "ddq_d"), reference, strict=True),
        ):
            arr = np.asarray(value)
            if arr.shape != (n,):
                raise InvalidInputError(
                    f"{self.name}.step: {label} must have shape ({n},), got {arr.shape}"
                )
            if not np.all(np.isfinite(arr)):
                raise InvalidInputError(f"{self.name}.step: {label} is not finite: {arr}")


class AFBDSC(Controller):
    """The adaptive fuzzy backstepping dynamic-surface controller (eqs. 16–26), n joints.

    Per control sample, with ``e = q − q_d``:

    * ``x̄₂ = −k1 e + q̇_d`` (eq. 20); filter ``τ_f α̇ + α = x̄₂``, ``α(0) = x̄₂(0)`` (eq. 21)
    * ``s = q̇ − α`` (eq. 23)
    * ``u = −φ̂¹(q, q̇) − φ̂²(q, q̈) − (d0 + σ1 + σ2) sgn(s) + α̇ − e − k2 s`` (eq. 25)
    * ``τ = h0(q, q̇) + M0(q) u`` (eq. 3), by RNEA
    * ``θ̇ᵢʲ = +Γⱼᵢ⁻¹ sᵢ ψʲ`` (eq. 26 with the sign corrected, SPEC E1)

    Parameters
    ----------
    model : NominalModel
        The nominal model ``M0``, ``h0`` (a :class:`Robot` or :class:`PrintedTwoLink`).
    gains : AfbdscGains
        Default: the paper's.
    settings : AfbdscSettings
        Default: the paper's choices (sign robust term, corrected adaptation sign).
    dt : float
        Control period [s].
    """

    name = "afbdsc"
    _dsc_filter = True

    def __init__(
        self,
        model: NominalModel,
        gains: AfbdscGains | None = None,
        settings: AfbdscSettings | None = None,
        dt: float = 1e-3,
    ) -> None:
        self.model = model
        self.gains = gains if gains is not None else AfbdscGains()
        self.settings = settings if settings is not None else AfbdscSettings()
        if not isinstance(self.gains, AfbdscGains):
            raise InvalidInputError(f"gains must be AfbdscGains, got {type(self.gains).__name__}")
        if not isinstance(self.settings, AfbdscSettings):
            raise InvalidInputError(
                f"settings must be AfbdscSettings, got {type(self.settings).__name__}"
            )
        self.dt = _check_dt(dt)
        n = self.n = int(model.n)
        g = self.gains
        self.k1 = _per_joint("k1", g.k1, n)
        self.k2 = _per_joint("k2", g.k2, n)
        self.tau_f = _per_joint("tau_f", g.tau_f, n)
        if self._dsc_filter and np.any(self.tau_f < self.dt):
            raise InvalidInputError(
                f"tau_f = {g.tau_f} s is shorter than the control period dt = {self.dt} s; the "
                "forward-Euler DSC filter needs tau_f >= dt"
            )
        self.gamma1 = _per_joint("gamma1", g.gamma1, n)
        self.gamma2 = _per_joint("gamma2", g.gamma2, n)
        self.rho = (
            _per_joint("d0", g.d0, n)
            + _per_joint("sigma1", g.sigma1, n)
            + _per_joint("sigma2", g.sigma2, n)
        )
        s = self.settings
        structure = s.structure
        if structure == "auto":
            structure = "coupled" if n <= 2 else "per_joint"
        uq, udq, uddq = self._universes(s.universe)
        self.phi1 = FuzzyNetwork(n, structure, uq, udq)
        self.phi2 = FuzzyNetwork(n, structure, uq, uddq) if s.acceleration != "none" else None
        sign = 1.0 if s.adaptation_sign == "corrected" else -1.0
        # Per-joint adaptation rates ±dt Γ⁻¹ (eq. 26, forward Euler).
        self._rate1 = sign * self.dt / self.gamma1
        self._rate2 = sign * self.dt / self.gamma2
        self._decay = 1.0 - self.dt * s.leakage
        self._inv_eps = 1.0 / s.epsilon
        # Hot-path state: both networks in one bank (φ̂¹ and φ̂² share the memberships of q),
        # their rates stacked (m, n), the settings read once.
        nets = [self.phi1] if self.phi2 is None else [self.phi1, self.phi2]
        self._bank = FuzzyBank(nets)
        self._rates = np.vstack([self._rate1, self._rate2][: len(nets)])
        self._acceleration = s.acceleration
        self._robust = s.robust
        self._theta_max = s.theta_max
        self._zeros = np.zeros(n)
        self._zeros.setflags(write=False)
        self._inverse_dynamics = _inverse_dynamics(model)
        self.reset()

    def _universes(self, spec: object) -> tuple[Universe, Universe, Universe]:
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
        lower = np.asarray(getattr(self.model, "lower", np.full(n, -np.pi)), dtype=float)
        upper = np.asarray(getattr(self.model, "upper", np.full(n, np.pi)), dtype=float)
        vmax = np.asarray(getattr(self.model, "velocity_limit", np.full(n, np.pi)), dtype=float)
        finite = np.isfinite(lower) & np.isfinite(upper) & (upper > lower)
        lower = np.where(finite, lower, -np.pi)
        upper = np.where(finite, upper, np.pi)
        vmax = np.where(np.isfinite(vmax) & (vmax > 0), vmax, np.pi)
        return Universe.from_ranges(lower, upper), Universe.from_ranges(-vmax, vmax), paper

    # --- state -----------------------------------------------------------------------
    def reset(self) -> None:
        """Zero the weights (θ(0) = 0) and restart the filter at the next sample."""
        self._bank.reset()  # φ̂¹ and φ̂² weights
        self.k = 0
        self.alpha = np.zeros(self.n)
        self._dq_prev = np.zeros(self.n)
        self.s = np.zeros(self.n)
        self.u = np.zeros(self.n)

    @property
    def theta1(self) -> np.ndarray:
        """Weights of φ̂¹, ``(n, rules)`` (read-only view)."""
        view = self.phi1.theta.view()
        view.setflags(write=False)
        return view

    @property
    def theta2(self) -> np.ndarray | None:
        """Weights of φ̂², ``(n, rules)`` (read-only view), or None without that network."""
        if self.phi2 is None:
            return None
        view = self.phi2.theta.view()
        view.setflags(write=False)
        return view

    def theta_norm(self) -> float:
        """``sqrt(‖θ¹‖_F² + ‖θ²‖_F²)``, the norm of all adaptive weights."""
        total = float(np.vdot(self.phi1.theta, self.phi1.theta))
        if self.phi2 is not None:
            total += float(np.vdot(self.phi2.theta, self.phi2.theta))
        return math.sqrt(total)

    # --- the control law --------------------------------------------------------------
    def _filter(self, xbar: np.ndarray, dq: np.ndarray, ref: ReferenceSample) -> np.ndarray:
        """α̇ of the DSC filter (eq. 21); sets α(0) = x̄₂(0) at the first sample."""
        if self.k == 0:
            self.alpha = xbar.copy()
        return (xbar - self.alpha) / self.tau_f

    def step(
        self, t: float, q: np.ndarray, dq: np.ndarray, reference: ReferenceSample
    ) -> np.ndarray:
        """One control period: returns ``τ = h0 + M0 u`` ``(n,)`` [N·m] (eqs. 3, 20–26)."""
        first = self.k == 0
        if first:
            self._check_state(q, dq, reference)
        q_d, dq_d, ddq_d = reference
        e = q - q_d  # eq. 16
        xbar = dq_d - self.k1 * e  # eq. 20
        alpha_dot = self._filter(xbar, dq, reference)  # eq. 21
        s = dq - self.alpha  # eq. 23
        bank = self._bank
        if self.phi2 is None:
            psi = bank.basis(q, dq)  # ψ¹(q, q̇), eq. 8
        else:
            if self._acceleration == "reference":
                ddq = ddq_d
            elif first:
                ddq = self._zeros
            else:
                ddq = (dq - self._dq_prev) / self.dt  # finite difference of q̇
            psi = bank.basis(q, dq, ddq)  # ψ¹(q, q̇) and ψ²(q, q̈), eq. 8
        phi = bank.output(psi)  # φ̂¹ and φ̂², eq. 11
        u = alpha_dot - e - self.k2 * s - phi[0]  # eq. 25, without φ̂² and the robust term
        if self.phi2 is not None:
            u -= phi[1]
        robust = self._robust
        if robust == "sign":
            u -= self.rho * np.sign(s)
        elif robust == "tanh":
            u -= self.rho * np.tanh(s * self._inv_eps)
        else:
            u -= self.rho * np.clip(s * self._inv_eps, -1.0, 1.0)
        tau = self._inverse_dynamics(q, dq, u)  # eq. 3: h0 + M0 u
        # Forward-Euler updates after u is computed.
        if self._dsc_filter:
            self.alpha = self.alpha + self.dt * alpha_dot
        self._adapt(self._rates * s, psi)  # eq. 26 (sign: SPEC E1)
        self._dq_prev[:] = dq
        self.s = s
        self.u = u
        self.k += 1
        return tau

    def _adapt(self, rates: np.ndarray, psi: np.ndarray) -> None:
        """``θ^j_i += rates[j, i] ψ^j_i`` for both networks, with the optional safeguards."""
        bank = self._bank
        if self._decay != 1.0:
            bank.theta *= self._decay  # σ-modification (not in the paper)
        bank.adapt(rates, psi)
        tmax = self._theta_max
        if tmax is not None:
            rows = bank.theta.reshape(-1, bank.rules)  # one row per network and joint
            norms = np.sqrt(np.einsum("ij,ij->i", rows, rows))
            over = norms > tmax
            if over.any():
                rows[over] *= (tmax / norms[over])[:, None]  # projection (not in the paper)

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(n={self.n}, structure={self.phi1.structure!r}, "
            f"rules={self.phi1.rules}, dt={self.dt})"
        )


class BAFC(AFBDSC):
    """The paper's comparison: backstepping adaptive fuzzy control, no DSC filter.

    ``α = x̄₂`` and ``α̇ = −k1 (q̇ − q̇_d) + q̈_d`` analytically; everything else as AFBDSC.
    ``tau_f`` is unused.
    """

    name = "bafc"
    _dsc_filter = False

    def _filter(self, xbar: np.ndarray, dq: np.ndarray, ref: ReferenceSample) -> np.ndarray:
        self.alpha = xbar
        return ref.ddq - self.k1 * (dq - ref.dq)


class ComputedTorque(Controller):
    """Computed torque with the nominal model: ``τ = M0 (q̈_d − kd ė − kp e) + h0``.

    Parameters
    ----------
    model : NominalModel
    kp, kd : float or (n,)
        Gains [1/s², 1/s]; the defaults ``ω_n = 10 rad/s``, critically damped.
    dt : float
        Control period [s].
    """

    name = "computed_torque"

    def __init__(
        self,
        model: NominalModel,
        kp: GainValue = 100.0,
        kd: GainValue = 20.0,
        dt: float = 1e-3,
    ) -> None:
        self.model = model
        self.n = int(model.n)
        self.dt = _check_dt(dt)
        self.kp = _per_joint("kp", _gain_tuple("kp", kp, allow_zero=False), self.n)
        self.kd = _per_joint("kd", _gain_tuple("kd", kd, allow_zero=True), self.n)
        self._inverse_dynamics = _inverse_dynamics(model)
        self._checked = False

    def reset(self) -> None:
        """Nothing to forget but the input check."""
        self._checked = False

    def step(
        self, t: float, q: np.ndarray, dq: np.ndarray, reference: ReferenceSample
    ) -> np.ndarray:
        """``τ = rnea(q, q̇, q̈_d − kd ė − kp e)``, ``(n,)`` [N·m]."""
        if not self._checked:
            self._check_state(q, dq, reference)
            self._checked = True
        q_d, dq_d, ddq_d = reference
        a = ddq_d - self.kd * (dq - dq_d) - self.kp * (q - q_d)
        return self._inverse_dynamics(q, dq, a)


class PDGravity(Controller):
    """PD plus nominal gravity compensation: ``τ = −Kp e − Kd ė + G0(q)``.

    Parameters
    ----------
    model : NominalModel
    kp, kd : float, (n,) or None
        Gains [N·m/rad, N·m·s/rad]. ``None`` (default) scales them with the robot at the
        first sample: ``Kp = ω² diag M0(q0)``, ``Kd = 2 ω diag M0(q0)`` with ``ω = 10 rad/s``,
        i.e. the computed-torque gains in torque units, so that PD + G is comparable on
        any arm without hand-tuning.
    dt : float
        Control period [s].
    """

    name = "pd_gravity"
    omega = 10.0

    def __init__(
        self,
        model: NominalModel,
        kp: GainValue | None = None,
        kd: GainValue | None = None,
        dt: float = 1e-3,
    ) -> None:
        self.model = model
        self.n = int(model.n)
        self.dt = _check_dt(dt)
        self._kp_given = (
            None
            if kp is None
            else _per_joint("kp", _gain_tuple("kp", kp, allow_zero=False), self.n)
        )
        self._kd_given = (
            None if kd is None else _per_joint("kd", _gain_tuple("kd", kd, allow_zero=True), self.n)
        )
        self._inverse_dynamics = _inverse_dynamics(model)
        self._zeros = np.zeros(self.n)
        self._zeros.setflags(write=False)
        self.reset()

    def reset(self) -> None:
        """Forget the gains scaled at the last first sample."""
        self.kp = self._kp_given
        self.kd = self._kd_given
        self._checked = False

    def step(
        self, t: float, q: np.ndarray, dq: np.ndarray, reference: ReferenceSample
    ) -> np.ndarray:
        """``τ = −Kp e − Kd ė + G0(q)``, ``(n,)`` [N·m]."""
        if not self._checked:
            self._check_state(q, dq, reference)
            self._checked = True
            if self.kp is None or self.kd is None:
                m = np.diag(self.model.mass_matrix(np.asarray(q, dtype=float)))
                if self.kp is None:
                    self.kp = self.omega**2 * m
                if self.kd is None:
                    self.kd = 2.0 * self.omega * m
        q_d, dq_d, _ = reference
        g = self._inverse_dynamics(q, self._zeros, self._zeros)  # G0(q) = h0(q, 0)
        return g - self.kp * (q - q_d) - self.kd * (dq - dq_d)
