"""The AFBDSC's inner signals replayed from a logged run: ``x̄₂``, ``α``, ``y``, ``s``, ``A``.

A :class:`~afbdsc_nlink.results.TrackingResult` logs ``q``, ``q̇``, ``q_d``, ``q̇_d`` at every
control sample, and the gains in ``info``. The DSC filter is a pure recursion of those
(eq. 21 by forward Euler, as :func:`~afbdsc_nlink.control.law.advance` steps it), so ``α``,
``y`` and ``s`` are replayed with the law's own functions, the same numbers the controller
had; nothing else (the weights) is needed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .._validate import per_joint
from ..control.law import filter_derivative, surface, virtual_control
from ..errors import InvalidInputError
from ..registry import controller_entry, controller_names
from ..results import TrackingResult

__all__ = [
    "check_certifiable",
    "MIN_SAMPLES",
    "LoggedGains",
    "Replay",
    "check_log",
    "check_scheme",
    "logged_gains",
    "replay",
]

#: Fewest logged samples certify takes: q̈_d is the second-order difference of q̇_d.
MIN_SAMPLES = 3

#: The gains a run's ``info["gains"]`` must hold for the replay.
_GAIN_KEYS = ("k1", "k2", "tau_f", "d0", "sigma1", "sigma2")

#: The logged arrays the replay and the bound read.
_LOGGED = ("t", "q", "dq", "q_d", "dq_d", "tau")


@dataclass(frozen=True, eq=False)
class LoggedGains:
    """The gains of an AFBDSC run as ``(n,)`` arrays, read from ``result.info``.

    Attributes
    ----------
    k1, k2 : (n,)
        Gains of eqs. 20 and 25 [1/s].
    tau_f : (n,)
        Filter time constant of eq. 21 [s].
    d0, rho : (n,)
        Disturbance bound of eq. 6 and the robust gain ``ρ = d0 + σ1 + σ2`` of eq. 25
        [rad/s²].
    dt : float
        Control period [s].
    robust : str
        The robust term: ``sign`` (the paper), ``tanh`` or ``sat``.
    """

    k1: np.ndarray
    k2: np.ndarray
    tau_f: np.ndarray
    d0: np.ndarray
    rho: np.ndarray
    dt: float
    robust: str


def logged_gains(result: TrackingResult) -> LoggedGains:
    """The gains of an AFBDSC result, or an :class:`InvalidInputError` saying why not.

    Raises
    ------
    InvalidInputError
        ``result`` is not a TrackingResult, is from another controller (Theorem 1 is the
        AFBDSC's), has no gains in ``info``, was logged every ``log_every > 1`` samples
        (the filter cannot be replayed from a thinned log), or ran the ``bypass``
        anti-windup (its filter is not eq. 21's while bypassed).
    """
    if not isinstance(result, TrackingResult):
        raise InvalidInputError(
            f"certify needs a TrackingResult (from track or run), got {type(result).__name__}"
        )
    info: dict[str, Any] = result.info
    controller = info.get("controller")
    if not (controller in controller_names() and controller_entry(controller).proven):
        proven = [n for n in controller_names() if controller_entry(n).proven]
        raise InvalidInputError(
            f"certify checks Theorem 1, the proof of {', '.join(map(repr, proven))}; this "
            f"result is from {controller!r}"
        )
    gains = info.get("gains")
    if not isinstance(gains, dict):
        raise InvalidInputError(
            "certify needs the run's gains in result.info['gains'] (as track writes them); "
            f"got {gains!r}"
        )
    log_every = info.get("log_every", 1)
    if log_every != 1:
        raise InvalidInputError(
            f"certify replays the DSC filter sample by sample and needs every control sample "
            f"logged (log_every = 1); this result has log_every = {log_every!r}"
        )
    if result.t.size < MIN_SAMPLES:
        raise InvalidInputError(
            f"certify needs at least {MIN_SAMPLES} logged samples (q̈_d is a second-order "
            f"difference of q̇_d), this result has {result.t.size}"
        )
    check_log(result)
    n = result.n
    missing = [k for k in _GAIN_KEYS if k not in gains]
    if missing:
        raise InvalidInputError(
            f"result.info['gains'] has no {missing[0]!r}; it holds {sorted(gains)}"
        )
    k1, k2, tau_f, d0, sigma1, sigma2 = (_gain(k, gains[k], n) for k in _GAIN_KEYS)
    dt = info.get("dt")
    if not isinstance(dt, float | int) or not dt > 0:
        raise InvalidInputError(f"result.info['dt'] must be the control period > 0 s, got {dt!r}")
    settings = info.get("settings") or {}
    if isinstance(settings, dict):
        check_scheme(settings.get("anti_windup"))
    robust = settings.get("robust", "sign") if isinstance(settings, dict) else "sign"
    return LoggedGains(k1, k2, tau_f, d0, d0 + sigma1 + sigma2, float(dt), str(robust))


def check_scheme(anti_windup: Any, what: str = "anti_windup='bypass'") -> None:
    """Refuse the ``bypass`` anti-windup, whose filter is not eq. 21's (``what`` names it).

    Called by :func:`logged_gains` on a run, and by the command line before any run.
    """
    if isinstance(anti_windup, str) and anti_windup == "bypass":
        raise InvalidInputError(
            f"certify replays the DSC filter of eq. 21, which {what} replaces by x̄₂ while the "
            "torque saturates; certify a run of another scheme or without one"
        )


def check_certifiable(scenario: Any) -> None:
    """Refuse, before any run, a scenario whose runs :func:`certify` could not certify.

    ``scenario`` (a :class:`~afbdsc_nlink.scenario.Scenario`) must log every control sample
    (``log_every`` 1: the filter is replayed sample by sample), run a controller whose proof
    Theorem 1 is (a registry entry's ``proven``), and none of those with the ``bypass``
    anti-windup (:func:`check_scheme`).

    Raises
    ------
    InvalidInputError
        With ``.field`` ``"timing.log_every"``, ``"controller"`` or ``"settings.anti_windup"``.
    """
    log_every = scenario.timing.log_every
    if log_every not in (None, 1):
        raise InvalidInputError(
            "certify replays the controller's filter from every control sample; it needs "
            f"log_every=1, got log_every={log_every}",
            field="timing.log_every", value=log_every,
        )  # fmt: skip
    specs = [s for s in scenario.specs if controller_entry(s.name).proven]
    if not specs:
        proven = [n for n in controller_names() if controller_entry(n).proven]
        raise InvalidInputError(
            f"certify checks Theorem 1, the proof of {', '.join(proven)}: add {proven[0]} to "
            f"the controllers (got {', '.join(s.key for s in scenario.specs)})",
            field="controller", value=scenario.controller,
        )  # fmt: skip
    for spec in specs:
        try:
            check_scheme(getattr(spec.settings, "anti_windup", None))
        except InvalidInputError as exc:
            exc.field = "settings.anti_windup"
            raise


def check_log(result: TrackingResult) -> None:
    """Refuse a log with a non-finite sample, or times that do not increase.

    Raises
    ------
    InvalidInputError
        Naming the array (``t``, ``q``, ``dq``, ``q_d``, ``dq_d``, ``tau``) and its first
        bad sample.
    """
    for name in _LOGGED:
        values = np.asarray(getattr(result, name))
        if values.dtype.kind not in "fiu":
            raise InvalidInputError(
                f"certify needs numbers in result.{name}, got dtype {values.dtype}"
            )
        bad = ~np.isfinite(values)
        if bad.any():
            k = int(np.argwhere(bad)[0][0])
            raise InvalidInputError(
                f"certify needs a finite log: result.{name} is not finite at sample {k} "
                f"(t = {float(result.t[k]) if np.isfinite(result.t[k]) else result.t[k]} s)"
            )
    steps = np.diff(np.asarray(result.t, dtype=float))
    if np.any(steps <= 0.0):
        k = int(np.flatnonzero(steps <= 0.0)[0]) + 1
        raise InvalidInputError(
            f"certify needs increasing times: result.t[{k}] = {result.t[k]!r} s is not after "
            f"result.t[{k - 1}] = {result.t[k - 1]!r} s"
        )


def _gain(name: str, value: Any, n: int) -> np.ndarray:
    """One logged gain as ``(n,)`` finite floats, or an error naming it."""
    if isinstance(value, bool) or (
        isinstance(value, list) and any(isinstance(v, bool) for v in value)
    ):
        raise InvalidInputError(f"result.info['gains'][{name!r}] must be a number, got {value!r}")
    try:
        out = per_joint(name, value, n)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, InvalidInputError):
            raise
        raise InvalidInputError(
            f"result.info['gains'][{name!r}] must be a number or one per joint, got {value!r}"
        ) from None
    if not np.all(np.isfinite(out)):
        raise InvalidInputError(f"result.info['gains'][{name!r}] must be finite, got {value!r}")
    return out


@dataclass(frozen=True, eq=False)
class Replay:
    """The signals of the proof at every logged sample ``k = 0 .. K−1``.

    Attributes
    ----------
    t : (K,)
        Sample times [s].
    e, de : (K, n)
        ``e = q − q_d`` (eq. 16) [rad] and ``ė = q̇ − q̇_d`` (eq. 17) [rad/s].
    xbar, alpha : (K, n)
        Virtual control ``x̄₂`` (eq. 20) and the filtered ``α`` (eq. 21) [rad/s].
    y, s : (K, n)
        Filter error ``y = α − x̄₂`` (eq. 22) and surface ``s = q̇ − α`` (eq. 23) [rad/s].
    a : (K, n)
        ``A = e + k1 ė − q̈_d`` (eq. 35) [rad/s²].
    c : (K,)
        ``C = (eᵀe + sᵀs + yᵀy) / 2`` (eq. 37).
    residual : (K,)
        ``sᵀ(ṡ + e + k2 s)``, the part of ``sᵀṡ`` the law's own terms do not explain: by
        eq. 24–25 it is ``sᵀ(φ + d − φ̂ − ρ sgn s)``, the term the proof needs ``<= 0``
        (Remark 3 and eq. 32 together). ``ṡ`` is the forward difference of the replayed
        ``s`` over the period, the mean over that period; NaN at the last sample.
    """

    t: np.ndarray
    e: np.ndarray
    de: np.ndarray
    xbar: np.ndarray
    alpha: np.ndarray
    y: np.ndarray
    s: np.ndarray
    a: np.ndarray
    c: np.ndarray
    residual: np.ndarray


def replay(result: TrackingResult, gains: LoggedGains, ddq_d: np.ndarray) -> Replay:
    """Replay the filter and the surfaces of ``result`` (see :class:`Replay`).

    Parameters
    ----------
    result : TrackingResult
        An AFBDSC run logged at every sample.
    gains : LoggedGains
        Its gains (:func:`logged_gains`).
    ddq_d : (K, n)
        The reference acceleration at the samples [rad/s²].
    """
    e = result.q - result.q_d  # eq. 16
    de = result.dq - result.dq_d  # eq. 17
    xbar = virtual_control(e, result.dq_d, gains.k1)  # eq. 20
    alpha = np.empty_like(xbar)
    a_k = xbar[0]  # α(0) = x̄₂(0)
    dt, tau_f = gains.dt, gains.tau_f
    for k in range(xbar.shape[0]):  # eq. 21 by forward Euler, as law.advance steps it
        alpha[k] = a_k
        a_k = a_k + dt * filter_derivative(xbar[k], a_k, tau_f)
    y = alpha - xbar  # eq. 22
    s = surface(result.dq, alpha)  # eq. 23
    a = e + gains.k1 * de - ddq_d  # eq. 35 (eq. 30 prints q̇_d for q̈_d: E2)
    c = 0.5 * (np.einsum("ki,ki->k", e, e) + np.einsum("ki,ki->k", s, s))
    c += 0.5 * np.einsum("ki,ki->k", y, y)
    residual = np.full(c.shape, np.nan)
    ds = np.diff(s, axis=0) / dt  # ṡ over each period
    residual[:-1] = np.einsum("ki,ki->k", s[:-1], ds + e[:-1] + gains.k2 * s[:-1])
    return Replay(result.t, e, de, xbar, alpha, y, s, a, c, residual)
