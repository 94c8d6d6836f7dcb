"""Anti-windup of the adaptive law: what it does while the torque saturates (not in the paper).

The paper's arm has no actuator limits. On a real one the torque ``τ = h0 + M0 u`` of eq. 3 is
clipped to ``τ_sat = clip(τ, −τ̄, τ̄)``: the surface then moves by the deficit
``Δu = M0⁻¹ (τ_sat − τ)`` that the law did not ask for, and the weights, adapting on ``s``
(eq. 26), integrate an error that no available torque removes: they wind up, and the arm pays
for it when the torque comes back. Each scheme is a few array functions on ``(..., n)``
arrays (one run or a batch), used by :class:`~afbdsc_nlink.control.afbdsc.AFBDSC` between
eq. 25 and eq. 26; ``docs/design.md`` compares them in one study.

* ``conditional`` (conditional integration): a joint's weights stop integrating while its
  torque is saturated *and* the update would push it further in (:func:`conditional_surface`).
* ``augmented`` (Karason & Annaswamy's augmented error, 1994): the law adapts on ``s − χ``,
  where ``χ̇ = −k2 χ + Δu`` is the part of ``s`` the deficit made (:func:`deficit_filter`).
* ``projection``: each joint's weights stay within the acceleration its actuator can give,
  ``‖θ_i‖ ≤ τ̄_i / M0_ii(q0)`` (:func:`projection_bound`, :func:`project_rows`), and leak at
  rate ``k2`` while that joint saturates.
* ``bypass``: conditional integration of the weights, and the DSC filter bypassed while the
  run saturates and for :data:`BYPASS_HOLD` filter time constants after (:func:`bypass_hold`):
  ``α = x̄₂`` and ``α̇`` its exact derivative ``q̈_d − k1 (q̇ − q̇_d)``, the BAFC's. The filter's
  lag makes the error loop ``τ_f ë + ė + k1 e = 0`` (with ``s ≈ 0``) lightly damped, ``ζ =
  1 / (2 √(k1 τ_f))`` = 0.25 with the paper's gains; it relies on the surface loop holding
  ``s ≈ 0``, which a saturated actuator cannot.

With no saturation every scheme is the paper's law to the last bit.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "BYPASS_HOLD",
    "bypass_hold",
    "bypass_samples",
    "conditional_surface",
    "deficit_filter",
    "excess",
    "project_rows",
    "projection_bound",
]


#: How long the ``bypass`` scheme keeps the filter bypassed after the last saturated sample,
#: in filter time constants ``τ_f`` (5 ``τ_f``: a first-order filter's settling to 1 %).
BYPASS_HOLD = 5.0


def excess(tau: np.ndarray, applied: np.ndarray) -> np.ndarray:
    """``τ − τ_sat`` ``(..., n)`` [N·m]: > 0 above the upper limit, < 0 below the lower, else 0."""
    return tau - applied


def conditional_surface(s: np.ndarray, over: np.ndarray, rates: np.ndarray) -> np.ndarray:
    """The ``s`` the weights integrate under conditional integration, ``(..., n)`` [rad/s].

    Joint ``i``'s update ``Δθ_i = rate_i s_i ψ_i`` (eq. 26) moves ``φ̂_i`` by ``rate_i s_i ‖ψ_i‖²``
    and so ``u_i`` (eq. 25, ``−φ̂_i``) and, through ``M0``'s diagonal, ``τ_i`` by the sign of
    ``−rate_i s_i``. Where that pushes ``τ_i`` further past its limit (``over_i · rate_i s_i < 0``)
    ``s_i`` is replaced by 0: the weights of that joint hold; elsewhere ``s`` is unchanged.
    ``rates`` ``(n,)`` is the signed ``±dt Γ⁻¹`` of the first network (both share the sign).
    """
    return np.where(over * (rates * s) < 0.0, 0.0, s)


def deficit_filter(chi: np.ndarray, du: np.ndarray, k2: np.ndarray, dt: float) -> np.ndarray:
    """One forward-Euler step of ``χ̇ = −k2 χ + Δu`` ``(..., n)`` [rad/s].

    With ``ṡ = −e − k2 s + (the law's other terms) + Δu`` under saturation, ``χ`` carries what
    the deficit ``Δu = M0⁻¹ (τ_sat − τ)`` [rad/s²] added to ``s``; ``s − χ`` is the surface the
    law would have had with the torque it asked for (Karason & Annaswamy, 1994).
    """
    return chi + dt * (du - k2 * chi)


def projection_bound(limit: np.ndarray, mass_diagonal: np.ndarray, networks: int) -> np.ndarray:
    """``τ̄_i / (m M0_ii(q0))`` ``(..., n)`` [rad/s²]: the radius of each weight row's ball.

    ``ψ`` is normalised (``Σ ψ = 1``, so ``‖ψ‖₂ ≤ 1``) and ``|φ̂_i| ≤ ‖θ_i‖``: with each of the
    ``m`` networks' rows within this radius, the networks together never ask joint ``i`` for more
    acceleration than its actuator gives at the start, ``τ̄_i / M0_ii``.
    """
    return limit / (networks * mass_diagonal)


def project_rows(theta: np.ndarray, bound: np.ndarray) -> None:
    """Scale each weight row ``θ^k_i`` ``(..., m, n, rules)`` onto ``‖θ^k_i‖ ≤ bound_i``, in place.

    ``bound`` is ``(..., n)``; a row within its ball is not touched (the same bits).
    """
    norms = np.sqrt(np.einsum("...j,...j->...", theta, theta))  # (..., m, n)
    limit = bound[..., None, :]
    over = norms > limit
    if over.any():
        theta *= np.where(over, limit / np.where(over, norms, 1.0), 1.0)[..., None]


def bypass_samples(tau_f: np.ndarray, dt: float) -> np.ndarray:
    """``⌈BYPASS_HOLD · τ_f / dt⌉`` ``(n,)``: the samples each joint's filter stays bypassed."""
    ratio = BYPASS_HOLD * np.asarray(tau_f, dtype=float) / dt
    return np.ceil(ratio - 1e-9)  # 5·0.04/0.001 may round to 200.00000000000003: still 200


def bypass_hold(over: np.ndarray, hold: np.ndarray, samples: np.ndarray) -> np.ndarray:
    """The ``bypass`` scheme's countdown ``(..., n)`` after a sample [samples].

    A run any of whose joints saturated (``over ≠ 0``) this sample restarts every joint's
    countdown at ``samples`` ``(n,)``; otherwise each counts down to 0. The next sample's
    filter is bypassed on the joints whose countdown is above 0. The whole run, not only the
    saturated joint: through ``M``'s coupling the deficit of one joint moves them all.
    """
    hit = np.any(over != 0.0, axis=-1, keepdims=True)
    return np.where(hit, samples, np.maximum(hold - 1.0, 0.0))
