"""Slotine and Li's adaptive controller (1987) on Pinocchio's regressor: a baseline, not the paper.

Per control sample, with ``e = q − q_d``:

* ``q̇_r = q̇_d − Λ e``, ``q̈_r = q̈_d − Λ ė``, ``s = q̇ − q̇_r = ė + Λ e``
* ``τ = Y_r(q, q̇, q̇_r, q̈_r) θ̂ − K_D s`` (``Y_r θ = M q̈_r + C(q, q̇) q̇_r + g``:
  :class:`~afbdsc_nlink.model.regressor.Regressor`; optional friction columns ``[diag q̇,
  diag sgn q̇]`` for the plant's ``b q̇ + f_c sgn q̇``)
* ``θ̂ ← θ̂ − dt (Γ Y_rᵀ s + σ (θ̂ − θ̂(0)))`` (forward Euler of ``θ̂̇ = −Γ Y_rᵀ s``, plus the
  optional σ-modification toward the URDF's ``θ̂(0)``, 0 by default: Slotine and Li's law has
  none, and without it a disturbance outside the model class can drive ``θ̂`` to diverge)
* optionally, each body's ``θ̂`` projected to a positive-definite pseudo-inertia and the friction
  coefficients to ``>= 0`` (the discrete projection is Euclidean in ``J``, not in the ``Γ⁻¹``
  metric of the Lyapunov proof: a practical safeguard, not a proven one)
* with ``torque_limit``: ``τ`` clipped, and (``anti_windup``) conditional integration: a
  joint's ``s_i`` is dropped from the update while its torque is saturated and the update would
  push it further out (:func:`~afbdsc_nlink.control.windup.conditional_surface`; ``Y Γ Yᵀ`` is
  positive semi-definite, so ``Δτ_i`` has the sign of ``−s_i`` on its diagonal)

``K_D = kd · M0(q0)`` [N·m·s/rad], the nominal inertia at the first sample (constant and
positive definite, as the proof needs), so one ``kd`` [1/s] fits any arm. Not its diagonal: on
Panda ``M0⁻¹ diag M0`` has an eigenvalue of 77 at its home pose, and ``dt · 77 · kd < 2`` would
cap ``kd`` at 26 1/s at 1 kHz. The run's state (``θ̂`` and ``K_D``) is kept as ``(B, p)`` and
``(B, n²)`` rows, one for a single run, and every row is computed by the same calls: a batch
gives each run the bits of that run alone.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from .._validate import number
from ..errors import InvalidInputError
from ..model import NominalModel
from ..model.regressor import Regressor, project_consistent
from ..model.robot import Robot
from . import windup
from .base import Controller, check_dt, check_model, gains_or_fields, torque_limit_of

__all__ = ["TUNE_SPACE", "SlotineLi", "SlotineLiGains", "checked_fields"]


def _meta(unit: str, help: str, minimum: float | None, strict: bool = True) -> dict[str, Any]:
    return {"unit": unit, "help": help, "minimum": minimum, "strict": strict}


def checked_fields(obj: Any) -> None:
    """Check every float field of a frozen gains dataclass against its ``metadata``.

    A field whose metadata names a ``minimum`` must be a finite number above it (``strict``) or
    at it; a bool field must be a bool. Raises
    :class:`~afbdsc_nlink.errors.InvalidInputError` naming the field, its value and the range.
    """
    name = type(obj).__name__
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if f.type in ("bool", bool):
            if not isinstance(value, bool):
                raise InvalidInputError(f"{name}.{f.name} must be True or False, got {value!r}",
                                        field=f.name, value=value)  # fmt: skip
            continue
        meta = f.metadata
        x = number(
            f"{name}.{f.name}", value, minimum=meta.get("minimum"),
            strict=bool(meta.get("strict", True)), unit=str(meta.get("unit", "")), field=f.name,
        )  # fmt: skip
        object.__setattr__(obj, f.name, x)


@dataclass(frozen=True)
class SlotineLiGains:
    """Gains of Slotine and Li's adaptive law (one value for every joint).

    The defaults track the default references of the shipped arms from the URDF's parameters
    (``docs/method.md``, Baselines): ``Λ = 10 1/s`` and ``K_D = 20 · diag M0(q0)`` make the
    nominal error loop ``ë + 30 ė + 200 e``, near computed torque's ``ë + 20 ė + 100 e``;
    ``Γ = 1`` because ``Γ`` is not normalised by the arm: ``Γ = 10`` halves Panda's max |e|
    under ``model_error=0.2, disturbance=0.5`` (1.4e-2 against 2.8e-2 rad over 5 s) but makes
    the discrete adaptation loop of the lighter xArm7 diverge within 19 ms.

    Parameters
    ----------
    lam : float
        ``Λ`` [1/s] > 0, the sliding surface ``s = ė + Λ e``.
    kd : float
        ``K_D = kd · M0(q0)`` [1/s] > 0, the damping on ``s``.
    gamma : float
        ``Γ = gamma · 1`` (dimensionless in SI: ``θ̂`` [kg, kg·m, kg·m²] by ``Y_rᵀ s``), > 0.
    friction : bool
        Adapt viscous and Coulomb friction coefficients per joint too (start at 0).
    projection : bool
        Keep each body's pseudo-inertia positive definite and friction ``>= 0``.
    anti_windup : bool
        Conditional integration while the torque is saturated (with a ``torque_limit`` only).
    leakage : float
        ``σ`` [1/s] >= 0 of the σ-modification ``− σ (θ̂ − θ̂(0))`` (not in Slotine and Li's
        law; 0 by default): it bounds ``θ̂`` against a disturbance the model cannot explain.
    """

    lam: float = field(default=10.0, metadata=_meta("1/s", "sliding surface s = ė + Λ e", 0.0))
    kd: float = field(default=20.0, metadata=_meta("1/s", "damping K_D = kd · M0(q0) on s", 0.0))
    gamma: float = field(
        default=1.0, metadata=_meta("", "adaptation gain Γ = gamma · 1 of θ̂̇ = −Γ Yᵀ s", 0.0)
    )
    friction: bool = field(
        default=False, metadata=_meta("", "adapt viscous and Coulomb friction per joint", None)
    )
    projection: bool = field(
        default=True, metadata=_meta("", "keep pseudo-inertias positive definite", None)
    )
    anti_windup: bool = field(
        default=True, metadata=_meta("", "conditional integration at the torque limits", None)
    )
    leakage: float = field(
        default=0.0,
        metadata=_meta("1/s", "σ-modification rate toward the URDF's θ (0: none)", 0.0, False),
    )

    def __post_init__(self) -> None:
        checked_fields(self)


#: The default search space of a tune of ``slotine_li`` (the tuner's vocabulary: ``(low,
#: high)`` log-uniform, a list a choice); every range holds the default.
TUNE_SPACE: dict[str, Any] = {
    "lam": (1.0, 100.0),  # [1/s]
    "kd": (1.0, 200.0),  # [1/s]
    "gamma": (1e-3, 100.0),
    "friction": [False, True],
}


class SlotineLi(Controller):
    """Slotine and Li's adaptive control on the robot's inertial parameters (module docstring).

    Parameters
    ----------
    model : Robot
        The nominal arm (a Pinocchio :class:`~afbdsc_nlink.model.Robot`: its URDF parameters
        are ``θ̂(0)``).
    gains : SlotineLiGains, optional
        Default :class:`SlotineLiGains` ().
    dt : float
        Control period [s].
    torque_limit : None, "urdf" or (n,)
        The actuators' symmetric limits [N·m]: the torque is clipped to them.
    **fields
        Instead of ``gains``: its fields (``lam=5.0``), the registry's options.

    Attributes
    ----------
    theta : (B, p) ndarray or None
        ``θ̂`` of each run (``B = 1`` alone), None before the first sample.
    """

    name: ClassVar[str] = "slotine_li"
    batch_axis: ClassVar[bool] = True
    batch_state: ClassVar[tuple[str, ...]] = ("theta", "kd_rows")

    def __init__(
        self,
        model: NominalModel,
        gains: SlotineLiGains | None = None,
        dt: float = 1e-3,
        torque_limit: object = None,
        **fields: Any,
    ) -> None:
        self.model = check_model(self.name, model)
        if not isinstance(model, Robot):
            raise InvalidInputError(
                f"{self.name}: model must be a Robot on Pinocchio (load_robot(...)) whose "
                f"inertial parameters it adapts, got {type(model).__name__}"
            )
        self.gains = gains = gains_or_fields(self.name, SlotineLiGains, gains, fields)
        self._nominal = model  # the regressor and M0(q0), also when a batch swaps model
        self.n = int(model.n)
        self.dt = check_dt(dt)
        self.torque_limit = torque_limit_of(model, torque_limit)
        if self.dt * gains.leakage >= 1.0:
            raise InvalidInputError(
                f"{self.name}: leakage = {gains.leakage} 1/s with dt = {self.dt} s: the factor "
                "1 − dt·leakage must stay > 0 (leakage < 1/dt)"
            )
        self.regressor = Regressor(model)
        extra = np.zeros(2 * self.n if gains.friction else 0)
        theta0 = np.concatenate((self.regressor.theta, extra))
        theta0.setflags(write=False)
        self.theta0 = theta0
        self._ones = np.ones(self.n)
        self._ones.setflags(write=False)
        self.reset()

    def reset(self) -> None:
        """Forget ``θ̂`` and ``K_D``: the next sample starts from the URDF's parameters."""
        self.theta: np.ndarray | None = None
        self.kd_rows: np.ndarray | None = None

    @property
    def parameters(self) -> int:
        """``p``: ``10 · bodies`` inertial parameters, plus ``2 n`` with friction."""
        return int(self.theta0.size)

    def parameter_names(self) -> list[str]:
        """The ``p`` labels of ``θ̂`` (``"panda_joint1.m"``, ..., ``"<joint>.viscous"``)."""
        names = self.regressor.names()
        if self.gains.friction:
            joints = self._nominal.joint_names
            names += [f"{j}.viscous" for j in joints] + [f"{j}.coulomb" for j in joints]
        return names

    @property
    def theta_hat(self) -> np.ndarray:
        """``θ̂`` of the (first) run now, ``(p,)`` (the URDF's before the first sample), a copy."""
        return np.array(self.theta0 if self.theta is None else self.theta[0])

    def adaptive_parameters(self) -> np.ndarray:
        """``θ̂`` of every run now, ``(B, p)``, a copy (the URDF's ``(1, p)`` before a sample)."""
        return np.array(self.theta0[None] if self.theta is None else self.theta)

    def describe(self) -> dict[str, Any]:
        """Controller and gains."""
        return {"controller": self.name, **dataclasses.asdict(self.gains)}

    def theta_norms(self) -> np.ndarray:
        """``‖θ̂‖`` of every run, ``(B,)`` (one dot product per run: a batch's bits alone)."""
        theta = self.theta
        if theta is None:
            return np.array([math.sqrt(float(np.vdot(self.theta0, self.theta0)))])
        return np.array([math.sqrt(float(np.vdot(row, row))) for row in theta])

    def theta_norm(self) -> float:
        """``‖θ̂‖`` of the (first) run."""
        return float(self.theta_norms()[0])

    def _start(self, q: np.ndarray) -> None:
        rows = q.shape[0]
        self.theta = np.tile(self.theta0, (rows, 1))
        mass = np.array([self._nominal.mass_matrix(row).ravel() for row in q])
        self.kd_rows = self.gains.kd * mass

    def torque(
        self,
        t: float,
        q: np.ndarray,
        dq: np.ndarray,
        q_d: np.ndarray,
        dq_d: np.ndarray,
        ddq_d: np.ndarray,
    ) -> np.ndarray:
        """``τ = Y_r θ̂ − K_D s`` ``(..., n)`` [N·m] (B runs: ``(B, n)``), clipped; θ̂ advances."""
        single = q.ndim == 1
        Q, DQ = (q[None], dq[None]) if single else (q, dq)
        if self.theta is None or self.kd_rows is None:
            self._start(Q)
        theta, kd = self.theta, self.kd_rows
        assert theta is not None and kd is not None  # set by _start
        g = self.gains
        lam, n = g.lam, self.n
        tau = np.empty(Q.shape)
        limit = self.torque_limit
        step = self.dt * g.gamma
        leak = self.dt * g.leakage
        for b in range(Q.shape[0]):
            qb, dqb = Q[b], DQ[b]
            e = qb - q_d
            de = dqb - dq_d
            dq_r = dq_d - lam * e
            ddq_r = ddq_d - lam * de
            s = de + lam * e
            Y = self.regressor.reference(qb, dqb, dq_r, ddq_r)
            if g.friction:
                Y = np.hstack((Y, np.diag(dqb), np.diag(np.sign(dqb))))
            tau_b = Y @ theta[b] - kd[b].reshape(n, n) @ s
            if limit is not None:
                clipped = np.clip(tau_b, -limit, limit)
                if g.anti_windup:
                    s = windup.conditional_surface(s, windup.excess(tau_b, clipped), self._ones)
                tau_b = clipped
            row = theta[b] - step * (Y.T @ s)  # θ̂̇ = −Γ Yᵀ s, forward Euler
            if leak:
                row = row - leak * (theta[b] - self.theta0)  # σ-modification (not Slotine–Li's)
            if g.projection:
                row = self._project(row)
            theta[b] = row
            tau[b] = tau_b
        return tau[0] if single else tau

    def _project(self, row: np.ndarray) -> np.ndarray:
        inertial = self.regressor.size
        out = row.copy()
        out[:inertial] = project_consistent(row[:inertial])
        if out.size > inertial:
            out[inertial:] = np.maximum(out[inertial:], 0.0)
        return out
