"""Gains and structural settings of the AFBDSC and BAFC: frozen, validated, paper defaults."""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any, Literal

import numpy as np

from .._validate import check_numbers, choice, meta
from ..errors import InvalidInputError
from ..fuzzy import Universe

__all__ = [
    "ANTI_WINDUP_SCHEMES",
    "RECOMMENDED_ANTI_WINDUP",
    "Acceleration",
    "AfbdscGains",
    "AfbdscSettings",
    "AntiWindup",
    "GainValue",
    "Robust",
    "gain_tuple",
]

GainValue = float | tuple[float, ...]


def gain_tuple(name: str, value: Any, *, allow_zero: bool) -> GainValue:
    """A gain as a float or a tuple of per-joint floats, finite and > 0 (>= 0 if allowed)."""
    if isinstance(value, bool | str | bytes) or value is None:
        raise InvalidInputError(
            f"{name} must be a number or a 1-D sequence, got {value!r}", field=name, value=value
        )
    try:
        arr = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError) as exc:
        msg = f"{name} must be a number or a 1-D sequence, got {value!r}"
        raise InvalidInputError(msg, field=name, value=value) from exc
    if arr.ndim != 1 or arr.size == 0:
        raise InvalidInputError(
            f"{name} must be a number or a 1-D sequence, got {value!r}", field=name, value=value
        )
    ok = arr >= 0 if allow_zero else arr > 0
    if not (np.all(np.isfinite(arr)) and np.all(ok)):
        need = ">= 0" if allow_zero else "> 0"
        raise InvalidInputError(
            f"{name} must be finite and {need}, got {value!r}", field=name, value=value
        )
    return float(arr[0]) if arr.size == 1 and np.ndim(value) == 0 else tuple(arr.tolist())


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

    k1: GainValue = field(default=100.0, metadata=meta("virtual-control gain (eq. 20)", "1/s", 0.0))
    k2: GainValue = field(default=25.0, metadata=meta("surface gain (eq. 25)", "1/s", 0.0))
    tau_f: GainValue = field(
        default=0.04, metadata=meta("DSC filter time constant (eq. 21), >= dt", "s", 0.0)
    )
    gamma1: GainValue = field(default=0.01, metadata=meta("adaptation gain Γ1 (eq. 26)", "", 0.0))
    gamma2: GainValue = field(default=0.01, metadata=meta("adaptation gain Γ2 (eq. 26)", "", 0.0))
    d0: GainValue = field(
        default=1.0, metadata=meta("disturbance bound (eq. 6)", "rad/s²", 0.0, strict=False)
    )
    sigma1: GainValue = field(
        default=2.0, metadata=meta("approximation-error bound σ1 (eq. 14)", "rad/s²", 0.0, False)
    )
    sigma2: GainValue = field(
        default=2.0, metadata=meta("approximation-error bound σ2 (eq. 14)", "rad/s²", 0.0, False)
    )

    def __post_init__(self) -> None:
        for f in fields(self):  # the bound of each gain is its metadata's
            allow_zero = not f.metadata["strict"]
            object.__setattr__(
                self, f.name, gain_tuple(f.name, getattr(self, f.name), allow_zero=allow_zero)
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
Acceleration = Literal["finite_difference", "filtered_difference", "reference", "none"]
AntiWindup = Literal["conditional", "augmented", "projection", "bypass"]

#: The anti-windup schemes built (none is in the paper: ``docs/design.md`` compares them).
ANTI_WINDUP_SCHEMES: tuple[str, ...] = ("conditional", "augmented", "projection", "bypass")
#: The scheme ``anti_windup=True`` selects: the best of the comparison in ``docs/design.md``.
RECOMMENDED_ANTI_WINDUP: AntiWindup = "bypass"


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
    acceleration : {"finite_difference", "filtered_difference", "reference", "none"}
        The ``q̈`` fed to φ̂² (not measured; the paper is silent): ``(q̇_k − q̇_{k−1})/dt``
        (0 at k = 0; under q̇ noise of std σ its noise is √2 σ/dt), that difference low-passed
        at ``acceleration_cutoff``, ``q̈_d`` (noise-free), or no φ̂² network.
    acceleration_cutoff : float
        Cutoff [Hz] of ``filtered_difference``'s first-order low-pass (libfranka's form).
    robust : {"sign", "tanh", "sat"}
        The robust term of eq. 25: ``sgn(s)`` (the paper) or a boundary layer of width
        ``epsilon``.
    epsilon : float
        Boundary-layer width [rad/s], > 0 (unused with ``sign``). Default 0.01, the report's
        smooth variant: with ρ = d0 + σ1 + σ2 = 5 the surface loop then contracts s by
        dt·(k2 + ρ/ε) = 0.525 < 1 per 1 ms period, the thinnest layer without overshoot
        (``docs/method.md``).
    adaptation_sign : {"corrected", "printed"}
        ``θ̇ = +Γ⁻¹ s ψ`` (corrected: erratum E1, ``docs/errata.md``) or the printed
        ``−Γ⁻¹ s ψ`` of eq. 26.
    leakage : float
        σ-modification rate [1/s], >= 0: ``θ̇ = ±Γ⁻¹ s ψ − leakage · θ``.
    theta_max : float or None
        If set, each weight row ``θ_i`` is projected back onto the ball ``‖θ_i‖ <= theta_max``.
    anti_windup : None, bool or {"conditional", "augmented", "projection", "bypass"}
        What the adaptive law does while the torque saturates (the paper has no limits and no
        anti-windup; it needs the controller's ``torque_limit``). ``None``/``False``: the
        paper's law. ``True``: :data:`RECOMMENDED_ANTI_WINDUP` (stored resolved).
        ``conditional``: a joint's weights stop integrating while its torque is saturated and
        the update would push it further in; ``augmented``: the law adapts on ``s − χ``, with
        ``χ̇ = −k2 χ + Δu`` the part of ``s`` the saturation deficit ``Δu = M0⁻¹(τ_sat − τ)``
        made; ``projection``: each joint's weights stay within the acceleration its actuator
        can give (``‖θ_i‖ <= limit_i / M0_ii(q0)``) and leak at rate ``k2`` while saturated;
        ``bypass`` (recommended): conditional integration, and the DSC filter bypassed
        (``α = x̄₂``, ``α̇`` exact) while the run saturates and 5 ``τ_f`` after
        (``docs/design.md``).
    """

    structure: Literal["auto", "coupled", "per_joint"] = "auto"
    universe: str | tuple[Universe, Universe, Universe] = "paper"
    acceleration: Acceleration = "finite_difference"
    acceleration_cutoff: float = field(
        default=50.0,
        metadata={"unit": "Hz", "help": "low-pass cutoff of filtered_difference's q̈",
                  "minimum": 0.0, "strict": True},
    )  # fmt: skip
    robust: Robust = "sign"
    epsilon: float = field(
        default=0.01, metadata=meta("boundary-layer width (tanh, sat)", "rad/s", 0.0)
    )
    adaptation_sign: Literal["corrected", "printed"] = "corrected"
    leakage: float = field(
        default=0.0, metadata=meta("σ-modification rate of the weights", "1/s", 0.0, False)
    )
    theta_max: float | None = field(
        default=None, metadata=meta("radius of each weight row's projection ball", "", 0.0)
    )
    anti_windup: AntiWindup | bool | None = None

    def __post_init__(self) -> None:
        if self.anti_windup is True:
            object.__setattr__(self, "anti_windup", RECOMMENDED_ANTI_WINDUP)
        elif self.anti_windup is False:
            object.__setattr__(self, "anti_windup", None)
        elif self.anti_windup is not None and not (
            isinstance(self.anti_windup, str) and self.anti_windup in ANTI_WINDUP_SCHEMES
        ):
            raise InvalidInputError(
                f"anti_windup must be None, True, False or one of {list(ANTI_WINDUP_SCHEMES)}, "
                f"got {self.anti_windup!r}",
                field="anti_windup", value=self.anti_windup,
            )  # fmt: skip
        choice("structure", self.structure, ("auto", "coupled", "per_joint"))
        if isinstance(self.universe, str):
            choice("universe", self.universe, ("paper", "limits"))
        elif not (
            isinstance(self.universe, tuple)
            and len(self.universe) == 3
            and all(isinstance(u, Universe) for u in self.universe)
        ):
            raise InvalidInputError(
                "universe must be 'paper', 'limits' or a tuple of three Universe objects "
                f"(q, dq, ddq), got {self.universe!r}"
            )
        choice(
            "acceleration", self.acceleration,
            ("finite_difference", "filtered_difference", "reference", "none"),
        )  # fmt: skip
        choice("robust", self.robust, ("sign", "tanh", "sat"))
        choice("adaptation_sign", self.adaptation_sign, ("corrected", "printed"))
        check_numbers(self)  # acceleration_cutoff, epsilon, leakage, theta_max: their metadata
