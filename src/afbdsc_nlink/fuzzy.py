r"""Fuzzy logic approximators (eqs. 7, 8 and 11) with a factorised, stable basis.

A network with singleton fuzzifier, product inference and centre-average defuzzifier over a
full grid of Gaussian sets has the normalised basis (eq. 8)

.. math:: \psi_r(x) = \prod_j \mu_j^{r_j}(x_j) / \sum_{r'} \prod_j \mu_j^{r'_j}(x_j)
          = \prod_j \bar\mu_j^{r_j}(x_j),

the outer product of each input's own normalised membership vector ``μ̄_j``, because the
denominator factorises too. We compute it that way, and normalise each ``μ̄_j`` after
subtracting the largest exponent, so that an input far outside its universe saturates to the
edge set instead of giving 0/0.

Two structures of the ``n``-joint networks ``φ̂¹(q, q̇)`` and ``φ̂²(q, q̈)`` (eq. 11):

* ``coupled`` (the paper): every output ``i`` shares one basis of all ``2n`` inputs,
  ``L^(2n)`` rules; ``θ`` is ``(n, L^(2n))``.
* ``per_joint``: output ``i`` has its own basis of ``(q_i, x_i)``, ``L²`` rules; ``θ`` is
  ``(n, L²)`` and the cost grows linearly with ``n``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from .errors import InvalidInputError

try:  # einsum without its Python wrapper (~0.6 µs a call); the same C routine, same numbers
    from numpy._core.multiarray import c_einsum as _einsum
except ImportError:  # pragma: no cover - numpy < 2 or a future layout
    _einsum = np.einsum

__all__ = [
    "MAX_COUPLED_RULES",
    "FuzzyBank",
    "FuzzyNetwork",
    "Universe",
    "gaussian_memberships",
    "normalised_memberships",
    "rule_loop_basis",
]

Structure = Literal["coupled", "per_joint"]

#: Largest number of weights a ``coupled`` network may have (n · L^(2n)); beyond it we refuse.
MAX_COUPLED_RULES = 100_000

#: The paper's five sets NB, NS, ZO, PS, PB on every input [rad, rad/s, rad/s²].
PAPER_CENTRES = (-math.pi / 6, -math.pi / 12, 0.0, math.pi / 12, math.pi / 6)
#: The paper's Gaussian width π/24 (``μ = exp(−((x − c)/w)²)``).
PAPER_WIDTH = math.pi / 24


@dataclass(frozen=True)
class Universe:
    """Gaussian fuzzy sets for ``m`` inputs: ``L`` centres each and one width per input.

    Parameters
    ----------
    centres : array, shape (m, L)
        Set centres per input, increasing along each row.
    widths : array, shape (m,)
        Gaussian width ``w`` per input (``μ = exp(−((x − c)/w)²)``), > 0.
    """

    centres: np.ndarray
    widths: np.ndarray

    def __post_init__(self) -> None:
        c = np.array(self.centres, dtype=float)
        w = np.array(self.widths, dtype=float)
        if c.ndim != 2 or c.shape[1] < 1:
            raise InvalidInputError(f"Universe centres must have shape (m, L), got {c.shape}")
        if w.shape != (c.shape[0],):
            raise InvalidInputError(
                f"Universe widths must have shape ({c.shape[0]},) to match centres {c.shape}, "
                f"got {w.shape}"
            )
        if not (np.all(np.isfinite(c)) and np.all(np.isfinite(w)) and np.all(w > 0)):
            raise InvalidInputError(f"Universe needs finite centres and widths > 0, got {w}")
        c.setflags(write=False)
        w.setflags(write=False)
        object.__setattr__(self, "centres", c)
        object.__setattr__(self, "widths", w)

    @property
    def inputs(self) -> int:
        """Number of inputs ``m``."""
        return int(self.centres.shape[0])

    @property
    def sets(self) -> int:
        """Number of sets per input ``L``."""
        return int(self.centres.shape[1])

    @classmethod
    def paper(cls, inputs: int) -> Universe:
        """The paper's sets for ``inputs`` inputs: centres ±π/6, ±π/12, 0 and ``w = π/24``."""
        return cls(np.tile(PAPER_CENTRES, (inputs, 1)), np.full(inputs, PAPER_WIDTH))

    @classmethod
    def from_ranges(cls, lower: ArrayLike, upper: ArrayLike, sets: int = 5) -> Universe:
        """Evenly spaced sets over ``[lower_j, upper_j]`` per input, width = half the spacing.

        Half the spacing is the paper's ratio (spacing π/12, width π/24).
        """
        lo = np.asarray(lower, dtype=float)
        hi = np.asarray(upper, dtype=float)
        if lo.shape != hi.shape or lo.ndim != 1:
            raise InvalidInputError(
                f"lower and upper must be 1-D of equal shape, got {lo.shape} and {hi.shape}"
            )
        if sets < 2:
            raise InvalidInputError(f"A scaled universe needs at least 2 sets, got {sets}")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(hi > lo)):
            raise InvalidInputError(
                f"Universe ranges must be finite with upper > lower, got {lo} .. {hi}"
            )
        frac = np.linspace(0.0, 1.0, sets)
        centres = lo[:, None] + (hi - lo)[:, None] * frac[None, :]
        return cls(centres, 0.5 * (hi - lo) / (sets - 1))


def gaussian_memberships(x: np.ndarray, universe: Universe) -> np.ndarray:
    """Raw memberships ``μ_j^l(x_j) = exp(−((x_j − c_j^l)/w_j)²)``, ``(m, L)``."""
    z = (np.asarray(x, dtype=float)[:, None] - universe.centres) / universe.widths[:, None]
    return np.exp(-(z * z))


def normalised_memberships(x: np.ndarray, universe: Universe) -> np.ndarray:
    """Per-input normalised memberships ``μ̄_j = μ_j / Σ_l μ_j^l``, ``(m, L)``, rows sum to 1.

    Stable: the largest exponent is subtracted before ``exp``, so far outside the universe
    the row saturates to the nearest edge set instead of 0/0.
    """
    z = (np.asarray(x, dtype=float)[:, None] - universe.centres) / universe.widths[:, None]
    z = -(z * z)
    z -= z.max(axis=1, keepdims=True)
    mu = np.exp(z)
    mu /= mu.sum(axis=1, keepdims=True)
    return mu


def _normalise_sets(x: np.ndarray, centres_t: np.ndarray, inv_w: np.ndarray) -> np.ndarray:
    """Stable normalised memberships of ``x`` ``(m,)``, laid out ``(L, m)`` (sets first).

    The one implementation behind :meth:`FuzzyNetwork.basis` and :meth:`FuzzyBank.basis`:
    the exponent ``−((x − c)/w)²`` minus its largest value over the sets, ``exp``, divided by
    the sum over the sets (eq. 8). ``centres_t`` is ``(L, m)`` and ``inv_w`` ``(m,)``: with
    the sets along the first axis every operation is a contiguous row operation, which numpy
    does faster than the same reduction along short rows. The shifted exponent is computed
    as ``min_l z_l² − z²``, exactly ``−z² − max_l(−z_l²)`` in IEEE arithmetic (negation is
    exact), saving a pass; sums run over the sets in order, as a row sum would.
    """
    z = x - centres_t
    z *= inv_w
    z *= z
    np.subtract(np.minimum.reduce(z, axis=0), z, out=z)
    mu = np.exp(z, out=z)
    mu /= np.add.reduce(mu, axis=0)
    return mu


def rule_loop_basis(x: np.ndarray, universe: Universe) -> np.ndarray:
    """Eq. 8 evaluated naively, one rule at a time (slow; the reference for the tests).

    Rules are ordered with the first input varying slowest, as ``np.kron`` orders them.
    """
    mu = gaussian_memberships(x, universe)
    m, L = mu.shape
    products = np.empty(L**m)
    for r in range(L**m):
        idx = np.unravel_index(r, (L,) * m)
        products[r] = np.prod([mu[j, idx[j]] for j in range(m)])
    return products / products.sum()


class FuzzyNetwork:
    """One of the paper's two fuzzy approximators for ``n`` outputs (eq. 11).

    Network ``φ̂¹`` takes ``(q, q̇)``, ``φ̂²`` takes ``(q, q̈)``; here the second input is
    called ``x``. The weights start at zero (the paper's ``θ(0) = 0``).

    Parameters
    ----------
    n : int
        Number of joints (outputs).
    structure : {"coupled", "per_joint"}
        See the module docstring.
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
        if structure not in ("coupled", "per_joint"):
            raise InvalidInputError(
                f"structure must be 'coupled' or 'per_joint', got {structure!r}"
            )
        for label, uni in (("universe_q", universe_q), ("universe_x", universe_x)):
            if uni.inputs != n:
                raise InvalidInputError(f"{label} has {uni.inputs} inputs, expected n = {n}")
        self.n = n
        self.structure: Structure = structure
        self.universe = Universe(
            np.vstack([universe_q.centres, universe_x.centres])
            if universe_q.sets == universe_x.sets
            else _mismatch(universe_q, universe_x),
            np.concatenate([universe_q.widths, universe_x.widths]),
        )
        L = self.universe.sets
        if structure == "coupled":
            rules = L ** (2 * n)
            if n * rules > MAX_COUPLED_RULES:
                raise InvalidInputError(
                    f"A coupled network for n = {n} joints has {L}^{2 * n} = {rules:,} rules "
                    f"({n * rules:,} weights), more than the {MAX_COUPLED_RULES:,} allowed; use "
                    "structure='per_joint'"
                )
        else:
            rules = L * L
        self.rules = rules
        self._theta = np.zeros((n, rules))
        # Precomputed for the hot path: centres (2n, L), 1/w (2n, 1).
        self._c = np.ascontiguousarray(self.universe.centres)
        self._inv_w = (1.0 / self.universe.widths)[:, None]
        self._c_t = np.ascontiguousarray(self._c.T)  # (L, 2n), for _normalise_sets

    @property
    def theta(self) -> np.ndarray:
        """The adaptive weights ``(n, rules)``; assigning copies into the existing array."""
        return self._theta

    @theta.setter
    def theta(self, value: np.ndarray) -> None:
        arr = np.asarray(value, dtype=float)
        if arr.shape != self._theta.shape:
            raise InvalidInputError(f"theta must have shape {self._theta.shape}, got {arr.shape}")
        # In place: a FuzzyBank may hold this array as a slice of its own storage.
        self._theta[...] = arr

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
        n = self.n
        # (2n, L), C order: the products below, and einsum on them, depend on the layout.
        mu = np.ascontiguousarray(
            _normalise_sets(np.concatenate((q, x)), self._c_t, self._inv_w[:, 0]).T
        )
        if self.structure == "per_joint":
            return (mu[:n, :, None] * mu[n:, None, :]).reshape(n, -1)
        psi = mu[0]
        for j in range(1, 2 * n):
            psi = (psi[:, None] * mu[j][None, :]).ravel()
        return psi

    def output(self, psi: np.ndarray) -> np.ndarray:
        """``φ̂ = [θ_1ᵀψ_1, …, θ_nᵀψ_n]ᵀ`` (eq. 11), ``(n,)``."""
        if self.structure == "per_joint":
            return _einsum("ij,ij->i", self._theta, psi)
        return self._theta @ psi

    def adapt(self, rate: np.ndarray, psi: np.ndarray) -> None:
        """``θ_i += rate_i ψ_i`` (one forward-Euler step of eq. 26, ``rate = ±dt Γ⁻¹ s``)."""
        if self.structure == "per_joint":
            self._theta += rate[:, None] * psi
        else:
            self._theta += rate[:, None] * psi[None, :]


class FuzzyBank:
    r"""Networks that share the ``q`` universe, evaluated and adapted in one pass.

    The AFBDSC's :math:`\hat\varphi^1(q, \dot q)` and :math:`\hat\varphi^2(q, \ddot q)`
    see the same ``q`` through the same sets, so the memberships of ``q`` are computed once,
    the second inputs of all networks are normalised together, and the weights of all
    networks live in one array ``(m, n, rules)`` (each network's ``theta`` is a slice of it).
    Every number is computed by the same operations, in the same order, as each network's own
    :meth:`FuzzyNetwork.basis`, :meth:`~FuzzyNetwork.output` and :meth:`~FuzzyNetwork.adapt`
    (bit-for-bit here; ``tests/test_fuzzy_bank.py`` checks it); only the Python and numpy call
    overheads, which dominate at these sizes, are paid once instead of ``m`` times.

    Parameters
    ----------
    networks : sequence of FuzzyNetwork
        ``m >= 1`` networks with the same ``n``, structure, sets and ``q`` universe. Their
        current weights are copied into the bank, which then owns them.

    Attributes
    ----------
    theta : ndarray, shape (m, n, rules)
        All weights; ``theta[k]`` is ``networks[k].theta``.
    """

    def __init__(self, networks: Sequence[FuzzyNetwork]) -> None:
        nets = tuple(networks)
        if not nets:
            raise InvalidInputError("A FuzzyBank needs at least one network")
        first = nets[0]
        n, L = first.n, first.universe.sets
        for net in nets[1:]:
            same = (
                net.n == n
                and net.structure == first.structure
                and net.universe.sets == L
                and np.array_equal(net._c[:n], first._c[:n])
                and np.array_equal(net._inv_w[:n], first._inv_w[:n])
            )
            if not same:
                raise InvalidInputError(
                    "The networks of a FuzzyBank must have the same n, structure, sets and "
                    "q universe"
                )
        self.networks = nets
        self.n = n
        self.structure: Structure = first.structure
        self.rules = first.rules
        m = len(nets)
        self.theta = np.zeros((m, n, self.rules))
        for k, net in enumerate(nets):
            self.theta[k] = net._theta
            net._theta = self.theta[k]
        self._rows = self.theta.reshape(m * n, self.rules)  # a view, for per-row operations
        # Inputs [q, x_1, …, x_m] and their sets, stacked: ((1 + m) n,) and ((1 + m) n, L).
        self._x = np.empty((1 + m) * n)
        centres = np.vstack([first._c[:n], *(net._c[n:] for net in nets)])
        self._c_t = np.ascontiguousarray(centres.T)  # (L, (1 + m) n)
        self._inv_w = np.concatenate([first._inv_w[:n, 0], *(net._inv_w[n:, 0] for net in nets)])

    def reset(self) -> None:
        """Set every weight back to zero."""
        self.theta[:] = 0.0

    def basis(self, q: np.ndarray, *xs: np.ndarray) -> np.ndarray:
        """The bases of all networks (eq. 8): network ``k`` at ``(q, xs[k])``.

        Returns
        -------
        ndarray
            ``(m, rules)`` for ``coupled``, ``(m, n, rules)`` for ``per_joint``; row ``k`` is
            ``networks[k].basis(q, xs[k])``.
        """
        n = self.n
        x = self._x
        x[:n] = q
        for k, xk in enumerate(xs, start=1):
            x[k * n : (k + 1) * n] = xk
        # ((1 + m) n, L) in C order, as FuzzyNetwork.basis lays it out: numpy's products and
        # einsum pick their inner loops by memory layout, and the last bit follows.
        mu = np.ascontiguousarray(_normalise_sets(x, self._c_t, self._inv_w).T)
        m = len(xs)
        L = mu.shape[1]
        mu_q = mu[:n]
        mu_x = mu[n:].reshape(m, n, L)
        if self.structure == "per_joint":
            return (mu_q[None, :, :, None] * mu_x[:, :, None, :]).reshape(m, n, L * L)
        # coupled: the q part of the Kronecker product is shared, then each network's own x.
        psi = mu_q[0]
        for j in range(1, n):
            psi = (psi[:, None] * mu_q[j][None, :]).ravel()
        psi = psi[None, :]
        for j in range(n):
            psi = (psi[:, :, None] * mu_x[:, j, None, :]).reshape(m, -1)
        return psi

    def output(self, psi: np.ndarray) -> Sequence[np.ndarray]:
        """``φ̂`` of every network (eq. 11): item ``k`` is ``networks[k].output``, ``(n,)``.

        An ``(m, n)`` array for ``per_joint``; a list of ``m`` arrays for ``coupled``, one
        matrix-vector product per network, exactly as the network computes it (a stacked
        ``matmul`` may take another BLAS path and differ in the last bit).
        """
        theta = self.theta
        if self.structure == "per_joint":
            m = theta.shape[0]
            return _einsum("ij,ij->i", self._rows, psi.reshape(self._rows.shape)).reshape(m, self.n)
        return [theta[k] @ psi[k] for k in range(theta.shape[0])]

    def adapt(self, rates: np.ndarray, psi: np.ndarray) -> None:
        """``θ^k_i += rates[k, i] ψ^k_i`` for every network ``k`` (eq. 26, forward Euler)."""
        if self.structure == "per_joint":
            self.theta += rates[:, :, None] * psi
        else:
            self.theta += rates[:, :, None] * psi[:, None, :]


def _mismatch(a: Universe, b: Universe) -> np.ndarray:
    raise InvalidInputError(
        f"universe_q has {a.sets} sets per input and universe_x has {b.sets}; they must match"
    )
