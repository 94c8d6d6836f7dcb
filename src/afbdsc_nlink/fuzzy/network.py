"""One fuzzy approximator ``φ̂(q, x)`` for ``n`` outputs (eq. 11), holding its weights θ."""

from __future__ import annotations

import numpy as np

from .._validate import choice
from ..errors import InvalidInputError
from .basis import Structure, adapt, bases, memberships, outputs, rule_count, stacked_sets
from .universe import Universe

__all__ = ["FuzzyNetwork", "normalised_memberships"]


class FuzzyNetwork:
    """One of the paper's two fuzzy approximators for ``n`` outputs (eq. 11).

    Network ``φ̂¹`` takes ``(q, q̇)``, ``φ̂²`` takes ``(q, q̈)``; here the second input is
    called ``x``. The weights start at zero (the paper's ``θ(0) = 0``). The numbers come from
    the array functions of :mod:`afbdsc_nlink.fuzzy.basis`, which the controllers call
    directly.

    Parameters
    ----------
    n : int
        Number of joints (outputs).
    structure : {"coupled", "per_joint"}
        See :mod:`afbdsc_nlink.fuzzy.basis`.
    universe_q, universe_x : Universe
        Sets of the ``n`` inputs ``q`` and of the ``n`` inputs ``x``.

    Attributes
    ----------
    theta : ndarray, shape (n, rules)
        The adaptive weights, one row per output (``θ_i`` of eq. 26).
    """

    def __init__(
        self, n: int, structure: Structure, universe_q: Universe, universe_x: Universe
    ) -> None:
        choice("structure", structure, ("coupled", "per_joint"))
        for label, uni in (("universe_q", universe_q), ("universe_x", universe_x)):
            if uni.inputs != n:
                raise InvalidInputError(f"{label} has {uni.inputs} inputs, expected n = {n}")
        self.n = n
        self.structure: Structure = structure
        self.universe_q = universe_q
        self.universe_x = universe_x
        self._centres_t, self._inv_w = stacked_sets(universe_q, universe_x)
        self.rules = rule_count(n, universe_q.sets, structure)
        self._theta = np.zeros((1, n, self.rules))

    @property
    def universe(self) -> Universe:
        """The sets of all ``2n`` inputs ``(q, x)`` stacked (rule order: first input slowest)."""
        return Universe(
            np.vstack([self.universe_q.centres, self.universe_x.centres]),
            np.concatenate([self.universe_q.widths, self.universe_x.widths]),
        )

    @property
    def theta(self) -> np.ndarray:
        """The adaptive weights ``(n, rules)``."""
        return self._theta[0]

    @theta.setter
    def theta(self, value: np.ndarray) -> None:
        arr = np.asarray(value, dtype=float)
        if arr.shape != self._theta.shape[1:]:
            raise InvalidInputError(
                f"theta must have shape {self._theta.shape[1:]}, got {arr.shape}"
            )
        self._theta[0] = arr

    def reset(self) -> None:
        """Set the weights back to zero."""
        self._theta[:] = 0.0

    def basis(self, q: np.ndarray, x: np.ndarray) -> np.ndarray:
        """The normalised basis ψ (eq. 8).

        Returns
        -------
        ndarray
            ``(rules,)`` for ``coupled`` (shared by all outputs), ``(n, rules)`` for
            ``per_joint`` (row ``i`` is the basis of output ``i``).
        """
        x_all = np.concatenate((np.asarray(q, dtype=float), np.asarray(x, dtype=float)))
        mu = memberships(x_all, self._centres_t, self._inv_w)
        return bases(mu, self.n, self.structure)[0]

    def output(self, psi: np.ndarray) -> np.ndarray:
        """``φ̂ = [θ_1ᵀψ_1, …, θ_nᵀψ_n]ᵀ`` (eq. 11), ``(n,)``."""
        return outputs(self._theta, np.asarray(psi)[None], self.structure)[0]

    def adapt(self, rate: np.ndarray, psi: np.ndarray) -> None:
        """``θ_i += rate_i ψ_i`` (one forward-Euler step of eq. 26, ``rate = ±dt Γ⁻¹ s``)."""
        adapt(
            self._theta, np.asarray(rate, dtype=float)[None], np.asarray(psi)[None], self.structure
        )

    def __repr__(self) -> str:
        return f"FuzzyNetwork(n={self.n}, structure={self.structure!r}, rules={self.rules})"


def normalised_memberships(x: np.ndarray, universe: Universe) -> np.ndarray:
    """Per-input normalised memberships ``μ̄_j = μ_j / Σ_l μ_j^l``, ``(m, L)``, rows sum to 1.

    Stable: far outside the universe a row saturates to the nearest edge set instead of 0/0.
    """
    centres_t = np.ascontiguousarray(universe.centres.T)
    return memberships(np.asarray(x, dtype=float), centres_t, 1.0 / universe.widths)
