r"""The fuzzy approximator as array functions (eqs. 8, 11, 26), with a leading batch axis.

A network with singleton fuzzifier, product inference and centre-average defuzzifier over a
full grid of Gaussian sets has the normalised basis (eq. 8)

.. math:: \psi_r(x) = \prod_j \mu_j^{r_j}(x_j) / \sum_{r'} \prod_j \mu_j^{r'_j}(x_j)
          = \prod_j \bar\mu_j^{r_j}(x_j),

the outer product of each input's own normalised membership vector ``μ̄_j``, because the
denominator factorises too. We compute it that way, and normalise each ``μ̄_j`` after
subtracting the largest exponent, so that an input far outside its universe saturates to the
edge set instead of giving 0/0.

The AFBDSC's networks ``φ̂¹(q, q̇)`` and ``φ̂²(q, q̈)`` see the same ``q`` through the same
sets, so ``m`` networks are evaluated together: the inputs are stacked as
``x = [q, x_1, …, x_m]`` (``(1 + m) n`` values), their memberships are computed in one pass,
and the weights of all networks are one array ``θ`` of shape ``(..., m, n, rules)``.

Two structures (eq. 11 for ``n`` joints):

* ``coupled`` (the paper): output ``i`` of network ``k`` has the basis of all ``2n`` inputs
  ``(q, x_k)``, ``L^(2n)`` rules shared by the outputs: ``ψ`` is ``(..., m, rules)``;
* ``per_joint``: output ``i`` has its own basis of ``(q_i, x_{k,i})``, ``L²`` rules:
  ``ψ`` is ``(..., m, n, rules)`` and the cost grows linearly with ``n``.

Every function accepts any leading batch shape ``...`` (one run: none; ``B`` runs: ``(B,)``)
and computes each run's numbers by the same operations in the same order, so a batch of one
and a single run agree bit for bit.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from ..errors import InvalidInputError
from .universe import Universe

__all__ = [
    "Structure",
    "adapt",
    "bases",
    "memberships",
    "outputs",
    "MAX_COUPLED_RULES",
    "project",
    "rule_count",
    "stacked_sets",
]

Structure = Literal["coupled", "per_joint"]


def memberships(x: np.ndarray, centres_t: np.ndarray, inv_w: np.ndarray) -> np.ndarray:
    """Stable normalised memberships ``μ̄`` (eq. 8's factors), ``(..., m, L)``, rows sum to 1.

    Parameters
    ----------
    x : (..., m)
        Inputs.
    centres_t : (L, m)
        Set centres, sets along the first axis (``Universe.centres.T``).
    inv_w : (m,)
        ``1 / w`` per input.

    Notes
    -----
    The exponent ``−((x − c)/w)²`` minus its largest value over the sets, ``exp``, divided
    by the sum over the sets. With the sets along the second-last axis every operation is a
    contiguous row operation; the shifted exponent is computed as ``min_l z_l² − z²``,
    exactly ``−z² − max_l(−z_l²)`` in IEEE arithmetic (negation is exact). The sums run
    over the sets in order.
    """
    if x.ndim == 1:  # one run: the same operations without the batch indexing (faster)
        z = x - centres_t
        z *= inv_w
        z *= z
        np.subtract(np.minimum.reduce(z, axis=0), z, out=z)
        mu = np.exp(z, out=z)
        mu /= np.add.reduce(mu, axis=0)
        return np.ascontiguousarray(mu.T)
    z = x[..., None, :] - centres_t
    z *= inv_w
    z *= z
    np.subtract(np.minimum.reduce(z, axis=-2)[..., None, :], z, out=z)
    mu = np.exp(z, out=z)
    mu /= np.add.reduce(mu, axis=-2)[..., None, :]
    return np.ascontiguousarray(np.swapaxes(mu, -1, -2))


def bases(mu: np.ndarray, n: int, structure: Structure) -> np.ndarray:
    """The bases ψ of ``m`` networks (eq. 8) from the memberships of ``[q, x_1, …, x_m]``.

    Parameters
    ----------
    mu : (..., (1 + m) n, L)
        :func:`memberships` of the stacked inputs.
    n : int
        Number of joints.
    structure : {"coupled", "per_joint"}

    Returns
    -------
    ndarray
        ``(..., m, L^(2n))`` for ``coupled``, ``(..., m, n, L²)`` for ``per_joint``; the
        rules are ordered with the first input varying slowest (as ``np.kron`` orders them).
    """
    L = mu.shape[-1]
    m = mu.shape[-2] // n - 1
    if mu.ndim == 2 and structure == "per_joint":  # one run, the common case: no batch indexing
        return (mu[:n, :, None] * mu[n:].reshape(m, n, 1, L)).reshape(m, n, L * L)
    batch = mu.shape[:-2]
    mu_q = mu[..., :n, :]
    mu_x = mu[..., n:, :].reshape(*batch, m, n, L)
    if structure == "per_joint":
        return (mu_q[..., None, :, :, None] * mu_x[..., :, :, None, :]).reshape(*batch, m, n, L * L)
    # coupled: the q part of the Kronecker product is shared, then each network's own x.
    psi = mu_q[..., 0, :]
    for j in range(1, n):
        psi = (psi[..., :, None] * mu_q[..., j, None, :]).reshape(*batch, -1)
    psi = psi[..., None, :]
    for j in range(n):
        psi = (psi[..., :, :, None] * mu_x[..., :, j, None, :]).reshape(*batch, m, -1)
    return psi


def outputs(theta: np.ndarray, psi: np.ndarray, structure: Structure) -> np.ndarray:
    """``φ̂^k_i = θ^k_iᵀ ψ^k_i`` (eq. 11) of every network and joint, ``(..., m, n)``.

    ``theta`` is ``(..., m, n, rules)``; ``psi`` as returned by :func:`bases`, with the same
    batch shape (they are not broadcast against each other).
    """
    if structure == "per_joint":
        rules = theta.shape[-1]
        dots = np.einsum("ij,ij->i", theta.reshape(-1, rules), psi.reshape(-1, rules))
        return dots.reshape(theta.shape[:-1])
    return np.matmul(theta, psi[..., None])[..., 0]


def adapt(theta: np.ndarray, rates: np.ndarray, psi: np.ndarray, structure: Structure) -> None:
    """``θ^k_i += rates[..., k, i] ψ^k_i`` in place (one forward-Euler step of eq. 26).

    ``rates`` is ``(..., m, n)``: ``±dt Γ⁻¹ s`` per network and joint.
    """
    if structure == "per_joint":
        theta += rates[..., None] * psi
    else:
        theta += rates[..., None] * psi[..., None, :]


def project(theta: np.ndarray, theta_max: float) -> None:
    """Scale every weight row ``θ^k_i`` back onto the ball of radius ``theta_max``, in place."""
    if not theta.flags.c_contiguous:  # a slice of a batch: no flat view to scale in place
        norms = np.sqrt(np.einsum("...j,...j->...", theta, theta))
        theta *= np.where(norms > theta_max, theta_max / np.maximum(norms, 1e-300), 1.0)[..., None]
        return
    rows = theta.reshape(-1, theta.shape[-1])  # a view: theta is contiguous
    norms = np.sqrt(np.einsum("ij,ij->i", rows, rows))
    over = norms > theta_max
    if over.any():
        rows[over] *= (theta_max / norms[over])[:, None]


#: Largest number of weights a ``coupled`` network may have (n · L^(2n)); beyond it we refuse.
MAX_COUPLED_RULES = 100_000


def rule_count(n: int, sets: int, structure: Structure) -> int:
    """Rules per output: ``L^(2n)`` (coupled; refused beyond :data:`MAX_COUPLED_RULES`), ``L²``."""
    if structure == "per_joint":
        return sets * sets
    rules = sets ** (2 * n)
    if n * rules > MAX_COUPLED_RULES:
        raise InvalidInputError(
            f"A coupled network for n = {n} joints has {sets}^{2 * n} = {rules:,} rules "
            f"({n * rules:,} weights), more than the {MAX_COUPLED_RULES:,} allowed; use "
            "structure='per_joint'"
        )
    return rules


def stacked_sets(universe_q: Universe, *universes_x: Universe) -> tuple[np.ndarray, np.ndarray]:
    """``(centres_t, inv_w)`` of the stacked inputs ``[q, x_1, …, x_m]`` for :func:`memberships`.

    Returns the centres ``(L, (1 + m) n)`` with the sets first and ``1 / w``
    ``((1 + m) n,)``. Every universe must have ``n`` inputs and the same number of sets.
    """
    n = universe_q.inputs
    for k, u in enumerate(universes_x, start=1):
        if u.inputs != n:
            raise InvalidInputError(
                f"universe {k} of the second inputs has {u.inputs} inputs, expected n = {n}"
            )
        if u.sets != universe_q.sets:
            raise InvalidInputError(
                f"the q universe has {universe_q.sets} sets per input and universe {k} of the "
                f"second inputs has {u.sets}; they must match"
            )
    centres = np.vstack([universe_q.centres, *(u.centres for u in universes_x)])
    widths = np.concatenate([universe_q.widths, *(u.widths for u in universes_x)])
    return np.ascontiguousarray(centres.T), 1.0 / widths
