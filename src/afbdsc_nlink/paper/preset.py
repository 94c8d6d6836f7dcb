"""The paper's two-link example (Section IV, Figs. 4–6) as a preset: constants, cases, specs.

The preset is the protocol of ``docs/protocol.md``, to the letter:

* Table 1 arm (``l1 = 1 m``, ``l2 = 0.5 m``, ``m1 = 1 kg``, ``m2 = 0.5 kg``, ``g = 9.8 m/s²``)
  in two plant models: ``printed`` (the paper's printed ``M0``, ``h0``,
  :class:`~afbdsc_nlink.model.PrintedTwoLink`) and ``physical`` (the Table 1 URDF through
  Pinocchio, ``load_robot("two_link")``);
* ``ΔM = δ M0``, ``Δh = δ h0`` with ``δ = 0.2`` (0.4 in Fig. 6), ``d = 0.5 [sin 2t, sin 2t]ᵀ``
  at the acceleration level (``f = M0(q) d(t)``, inside the integrator);
* ``q_d = [0.3 sin t, 0.5 sin t]ᵀ``; ``d0 = 1``, ``σ1 = σ2 = 2``, ``k1 = 100``, ``k2 = 25``,
  ``τ_f = 0.04 s``, ``Γ = 0.01``; ``coupled`` networks of 5⁴ = 625 rules, ``θ(0) = 0``;
* 1 ms control period, torque held, one RK4 step per period, ``q(0) = q̇(0) = 0``, 20 s.

:func:`paper_spec` turns a (model, case) pair into a :class:`~afbdsc_nlink.runs.RunSpec`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..control import AfbdscGains, AfbdscSettings
from ..errors import InvalidInputError
from ..model import TABLE1, NominalModel, PrintedTwoLink, load_robot
from ..registry import CONTROLLER_ENTRIES, controller_entry
from ..results import TrackingResult
from ..runs import RunSpec, run_many
from ..sim import SineReference

__all__ = [
    "CASES",
    "CASE_BY_NAME",
    "METRICS",
    "MODELS",
    "PAPER_DISTURBANCE",
    "PAPER_DT",
    "PAPER_GAINS",
    "PAPER_HORIZON",
    "PAPER_REFERENCE",
    "SENSITIVITY_CASES",
    "SENSITIVITY_OFFSET",
    "SMOOTH_CASE",
    "SMOOTH_EPSILON",
    "PaperCase",
    "paper_model",
    "paper_spec",
    "run_case",
]

#: The two plant models of the protocol (``docs/protocol.md``).
MODELS: tuple[str, ...] = ("printed", "physical")
#: The horizon we chose (erratum E4: the paper gives none) [s].
PAPER_HORIZON = 20.0
#: Control period [s].
PAPER_DT = 1e-3
#: ``q_d = [0.3 sin t, 0.5 sin t]ᵀ`` [rad].
PAPER_REFERENCE = SineReference([0.3, 0.5], 1.0)
#: Amplitude of ``d = a [sin 2t, sin 2t]ᵀ`` [rad/s²] (acceleration level, ``f = M0 d``).
PAPER_DISTURBANCE = 0.5
#: The paper's gains (Section IV).
PAPER_GAINS = AfbdscGains(
    k1=100.0, k2=25.0, tau_f=0.04, gamma1=0.01, gamma2=0.01, d0=1.0, sigma1=2.0, sigma2=2.0
)
#: Metrics written to ``metrics.json`` (``docs/protocol.md``).
METRICS: tuple[str, ...] = (
    "rmse",
    "max_abs_error",
    "max_abs_tau",
    "tau_total_variation",
    "theta_norm_final",
)
#: Boundary-layer width of the smooth variant [rad/s]: with ``ρ = d0 + σ1 + σ2 = 5`` the
#: linearised surface loop has gain ``dt (k2 + ρ/ε) = 0.525 < 1`` per period (no overshoot).
SMOOTH_EPSILON = 0.01


@dataclass(frozen=True)
class PaperCase:
    """One simulated case of Section IV.

    Parameters
    ----------
    name : str
        Key in ``metrics.json`` (``fig4_afbdsc``, ...).
    title : str
        What it is, for figures and the report.
    controller : str
        A controller whose registry entry ``takes_gains`` (the paper's gains): ``afbdsc``,
        the paper's controller, or ``bafc``, its comparison.
    model_error : float
        ``δ`` of ``ΔM = δ M0``, ``Δh = δ h0``.
    k1 : float
        Virtual-control gain of eq. 20 [1/s] (the others are :data:`PAPER_GAINS`).
    robust : {"sign", "tanh", "sat"}
        Robust term of eq. 25.
    epsilon : float
        Boundary-layer width [rad/s] (unused with ``sign``).
    adaptation_sign : {"corrected", "printed"}
        Sign of eq. 26 (erratum E1).
    figure : str or None
        The paper's figure it reproduces (``fig4`` ...), or None.
    q1_offset : float
        Added to ``q1(0) = 0`` [rad]: a rounding-sized nudge that measures how strongly the
        closed loop amplifies tiny differences (what separates two correct implementations).
    """

    name: str
    title: str
    controller: str = "afbdsc"
    model_error: float = 0.2
    k1: float = 100.0
    robust: Literal["sign", "tanh", "sat"] = "sign"
    epsilon: float = 0.01
    adaptation_sign: Literal["corrected", "printed"] = "corrected"
    figure: str | None = None
    q1_offset: float = 0.0

    def __post_init__(self) -> None:
        if not self.name.isidentifier():
            raise InvalidInputError(f"case name must be an identifier, got {self.name!r}")
        takers = [e.name for e in CONTROLLER_ENTRIES.values() if e.takes_gains]
        if not controller_entry(self.controller).takes_gains:  # an unknown name: the choices
            raise InvalidInputError(
                f"case controller must take the paper's gains, one of {takers}; got "
                f"{self.controller!r}"
            )
        if not (math.isfinite(self.model_error) and self.model_error > -1.0):
            raise InvalidInputError(
                f"case model_error must be finite and > -1, got {self.model_error}"
            )
        if not math.isfinite(self.q1_offset):
            raise InvalidInputError(f"case q1_offset must be finite, got {self.q1_offset}")
        # Validate the rest through the settings and gains they build.
        self.settings()
        self.gains()

    def gains(self) -> AfbdscGains:
        """The paper's gains with this case's ``k1``."""
        return PAPER_GAINS.replace(k1=self.k1)

    @property
    def disturbance(self) -> float:
        """Amplitude ``a`` of ``d = a [sin 2t, sin 2t]ᵀ`` [rad/s²]: :data:`PAPER_DISTURBANCE`."""
        return PAPER_DISTURBANCE

    def settings(self) -> AfbdscSettings:
        """The paper's structure (coupled, paper universe, FD acceleration) and this case's."""
        return AfbdscSettings(
            structure="coupled",
            universe="paper",
            acceleration="finite_difference",
            robust=self.robust,
            epsilon=self.epsilon,
            adaptation_sign=self.adaptation_sign,
        )


#: The cases of the protocol, in ``metrics.json`` order.
CASES: tuple[PaperCase, ...] = (
    PaperCase("fig4_afbdsc", "Fig. 4: AFBDSC", figure="fig4"),
    PaperCase("fig5_bafc", "Fig. 5: BAFC, same parameters", controller="bafc", figure="fig5"),
    PaperCase(
        "fig6a_afbdsc_40", "Fig. 6(a): AFBDSC, 40 % model error", model_error=0.4, figure="fig6a"
    ),
    PaperCase(
        "fig6b_afbdsc_40_k1_200",
        "Fig. 6(b): AFBDSC, 40 % model error, k1 = 200",
        model_error=0.4,
        k1=200.0,
        figure="fig6b",
    ),
    PaperCase(
        "printed_adaptation_sign",
        "AFBDSC with the printed adaptation sign of eq. 26 (E1)",
        adaptation_sign="printed",
    ),
)

#: The smooth variant beside Fig. 4: ``tanh(s/ε)`` instead of ``sgn(s)`` (erratum E5).
SMOOTH_CASE = PaperCase(
    "fig4_afbdsc_tanh",
    f"Fig. 4 with the boundary layer tanh(s/ε), ε = {SMOOTH_EPSILON} rad/s",
    robust="tanh",
    epsilon=SMOOTH_EPSILON,
)


def paper_model(name: str) -> NominalModel:
    """The nominal (and, scaled by ``1 + δ``, true) model: ``printed`` or ``physical``."""
    if name == "printed":
        return PrintedTwoLink(TABLE1)
    if name == "physical":
        return load_robot("two_link")
    raise InvalidInputError(f"paper model must be one of {list(MODELS)}, got {name!r}")


def paper_spec(model: str, case: PaperCase, horizon: float = PAPER_HORIZON) -> RunSpec:
    """The run of ``case`` on plant model ``model`` (``printed`` or ``physical``).

    The controller's nominal model is the plant model; the plant is it × (1 + δ).
    ``result.info`` gets ``paper_model`` and ``paper_case``.
    """
    return RunSpec(
        robot=paper_model(model),
        reference=PAPER_REFERENCE,
        duration=horizon,
        controller=case.controller,
        gains=case.gains(),
        settings=case.settings(),
        model_error=case.model_error,
        disturbance=PAPER_DISTURBANCE,
        disturbance_level="acceleration",
        dt=PAPER_DT,
        q0=np.array([case.q1_offset, 0.0]),
        dq0=np.zeros(2),
        label=f"{model}/{case.name}",
        info={"paper_model": model, "paper_case": case.name},
    )


def run_case(
    model: str,
    case: PaperCase,
    horizon: float = PAPER_HORIZON,
    progress: Callable[[float], None] | None = None,
) -> TrackingResult:
    """Run one case of the preset on one plant model (here, in this process).

    Returns
    -------
    TrackingResult
        ``info`` carries ``paper_model``, ``paper_case`` and, if the loop diverged,
        ``diverged_at`` [s] (the result then holds the samples up to divergence).
    """
    return run_many([paper_spec(model, case, horizon)], progress=progress)[0]


#: Size of the q1(0) nudge of the sensitivity runs [rad] (about 10⁴ ulp of 1 rad).
SENSITIVITY_OFFSET = 1e-12

#: The sensitivity runs: fig4 and the printed sign again, with q1(0) = 1e-12 rad.
SENSITIVITY_CASES: tuple[PaperCase, ...] = (
    PaperCase("fig4_afbdsc_nudged", "Fig. 4 with q1(0) = 1e-12 rad", q1_offset=SENSITIVITY_OFFSET),
    PaperCase(
        "printed_adaptation_sign_nudged",
        "printed adaptation sign with q1(0) = 1e-12 rad",
        adaptation_sign="printed",
        q1_offset=SENSITIVITY_OFFSET,
    ),
)

#: Every case by name (what a worker process can be asked to run).
CASE_BY_NAME: dict[str, PaperCase] = {c.name: c for c in (*CASES, SMOOTH_CASE, *SENSITIVITY_CASES)}
