"""Naive oracles the tests check the library against (slow, written to be obviously right)."""

import numpy as np

from afbdsc_nlink.fuzzy import Universe


def gaussian_memberships(x: np.ndarray, universe: Universe) -> np.ndarray:
    """Raw memberships ``μ_j^l(x_j) = exp(−((x_j − c_j^l)/w_j)²)``, ``(m, L)``."""
    z = (np.asarray(x, dtype=float)[:, None] - universe.centres) / universe.widths[:, None]
    return np.exp(-(z * z))


def rule_loop_basis(x: np.ndarray, universe: Universe) -> np.ndarray:
    """Eq. 8 evaluated one rule at a time; rules ordered with the first input slowest."""
    mu = gaussian_memberships(x, universe)
    m, L = mu.shape
    products = np.empty(L**m)
    for r in range(L**m):
        idx = np.unravel_index(r, (L,) * m)
        products[r] = np.prod([mu[j, idx[j]] for j in range(m)])
    return products / products.sum()
