"""The sufficient conditions of Theorem 1 (eqs. 6, 14, 35–37), each as a margin over time.

A margin is ``>= 0`` where its condition holds (with ``r`` the largest admissible, see
:func:`margins`). The gain conditions of eq. 37 are bounds on ``r``; the others are checked on
their own. What each evaluates, and what it cannot, is ``docs/method.md``'s section *Certify*.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InvalidInputError
from ..results import TrackingResult
from .replay import LoggedGains, Replay

__all__ = ["CONDITIONS", "Condition", "disturbance_of", "margins"]


@dataclass(frozen=True)
class Condition:
    """One condition of the proof.

    Attributes
    ----------
    name : str
        Its key in :attr:`Certificate.margins` and the table.
    equation : str
        Where the paper states it.
    statement : str
        The condition, in the paper's symbols.
    unit : str
        Unit of its margin.
    bounds_r : bool
        True for the three conditions of eq. 37, whose margins are upper bounds on ``r``.
    """

    name: str
    equation: str
    statement: str
    unit: str
    bounds_r: bool = False


#: The conditions, in the order of the proof.
CONDITIONS: tuple[Condition, ...] = (
    Condition("disturbance", "eq. 6", "|d_i(t)| <= d0", "rad/s²"),
    Condition("approximation", "eq. 14", "|ε_i| <= σ1, σ2 (optimal weights θ*)", "rad/s²"),
    Condition("robust", "eqs. 31-34", "sᵀ(φ + d − φ̂ − ρ sgn s) <= 0 (the residual term)", "rad/s²"),
    Condition("k1", "eq. 37", "k1 >= 1 + r", "1/s", bounds_r=True),
    Condition("k2", "eq. 37", "k2 >= 1/2 + r", "1/s", bounds_r=True),
    Condition("filter", "eqs. 35, 37", "1/τ >= AᵀA/2 + r, A = e + k1 ė − q̈_d", "1/s", True),
)


def disturbance_of(result: TrackingResult) -> tuple[np.ndarray | None, str]:
    """The plant's ``d(t)`` at the samples ``(K, n)`` [rad/s²] if the log says, and how.

    ``track`` and ``run`` record our plant's disturbance as numbers in
    ``info["disturbance_sine"]`` (:meth:`~afbdsc_nlink.sim.batch_plant.BatchPlant.
    disturbance_sine`). A user's function, another engine's plant or a torque-level
    disturbance (``f``, whose ``M0⁻¹ f`` needs the model along the run) give None.
    """
    info: dict[str, Any] = result.info
    sine = info.get("disturbance_sine")
    if not isinstance(sine, dict):
        return None, "not known from the log (a user's function or another engine's plant)"
    if sine.get("level") != "acceleration":
        return None, "not evaluated: the disturbance is a torque f, eq. 6 bounds M0⁻¹ f"
    try:
        amp = np.asarray(sine["amplitude"], dtype=float)
        phase = np.asarray(sine["phase"], dtype=float)
        w = float(sine["frequency"])
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidInputError(
            f"result.info['disturbance_sine'] must hold amplitude, frequency and phase, got "
            f"{sine!r}"
        ) from exc
    if amp.shape != (result.n,) or phase.shape != (result.n,):
        raise InvalidInputError(
            f"result.info['disturbance_sine'] must give {result.n} amplitudes and phases, got "
            f"{sine!r}"
        )
    d = amp * np.sin(w * result.t[:, None] + phase)
    if not np.any(amp):
        return d, "none on the run's plant (d = 0)"
    return d, f"d(t) = {_vec(amp)} sin({w:g} t + {_vec(phase)}) on the run's plant"


def _vec(x: np.ndarray) -> str:
    return f"{x[0]:g}" if np.all(x == x[0]) else "[" + ", ".join(f"{v:g}" for v in x) + "]"


def margins(
    rp: Replay, gains: LoggedGains, d: np.ndarray | None
) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Each evaluated condition's margin ``(K,)`` and the largest admissible ``r(t)`` ``(K,)``.

    * ``k1``: ``min k1 − 1``; ``k2``: ``min k2 − 1/2``; ``filter``: ``min 1/τ − |A(t)|²/2``
      [1/s] (eq. 37 with per-joint gains: each quadratic form bounded by its smallest gain);
      ``r(t)`` is the smallest of the three, the largest ``r`` eq. 37 admits at ``t``.
    * ``robust``: ``−sᵀ(ṡ + e + k2 s) / ‖s‖`` [rad/s²] (0 where ``s = 0``): how much the
      robust term dominates the residual along ``s``; the last sample repeats the one before.
    * ``disturbance``: ``min_i (d0_i − |d_i(t)|)`` [rad/s²], if ``d`` is known.

    ``approximation`` (eq. 14) bounds the error of the *optimal* weights θ*, which no run
    reveals: it has no margin (the ``robust`` margin witnesses what the proof needs of it).
    """
    k = rp.t.shape[0]
    out: dict[str, np.ndarray] = {}
    if d is not None:
        out["disturbance"] = np.min(gains.d0 - np.abs(d), axis=1)  # eq. 6
    norm_s = np.sqrt(np.einsum("ki,ki->k", rp.s, rp.s))
    robust = np.zeros(k)
    moving = norm_s > 0.0
    robust[moving] = -rp.residual[moving] / norm_s[moving]  # Remark 3 with eq. 32 (not θ*)
    robust[-1] = robust[-2]  # no ṡ after the last sample
    out["robust"] = robust
    out["k1"] = np.full(k, float(np.min(gains.k1)) - 1.0)  # eq. 37 as printed: 1 is slack
    out["k2"] = np.full(k, float(np.min(gains.k2)) - 0.5)  # eq. 37 as printed: 1/2 is slack
    a2 = np.einsum("ki,ki->k", rp.a, rp.a)
    out["filter"] = float(np.min(1.0 / gains.tau_f)) - 0.5 * a2  # eqs. 35, 37 (A for B)
    r = np.minimum(np.minimum(out["k1"], out["k2"]), out["filter"])
    return out, r
