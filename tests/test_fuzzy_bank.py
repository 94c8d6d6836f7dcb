"""The fused bank of networks gives the same numbers as each network on its own."""

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.fuzzy import FuzzyBank

#: The bank runs the same operations in the same order: agreement to the last bit is expected;
#: allow a few ulps in case a BLAS groups the coupled matrix-vector products differently.
TOL = 1e-15


def networks(n, structure, m):
    uq = A.Universe.paper(n)
    ux = [A.Universe.from_ranges(-2 * np.ones(n), 3 * np.ones(n)), A.Universe.paper(n)]
    return [A.FuzzyNetwork(n, structure, uq, ux[k]) for k in range(m)]


@pytest.mark.parametrize(
    ("n", "structure", "m"),
    [(1, "coupled", 2), (2, "coupled", 1), (2, "coupled", 2), (2, "per_joint", 2),
     (7, "per_joint", 1), (7, "per_joint", 2)],
)  # fmt: skip
def test_bank_matches_each_network(n, structure, m, rng):
    alone, banked = networks(n, structure, m), networks(n, structure, m)
    for a, b in zip(alone, banked, strict=True):
        a.theta = rng.normal(size=a.theta.shape)
        b.theta = a.theta
    bank = FuzzyBank(banked)
    for _ in range(20):
        scale = 10 ** rng.uniform(-2, 2)  # also far outside the universe
        q = rng.normal(size=n) * scale
        xs = [rng.normal(size=n) * scale for _ in range(m)]
        rates = rng.normal(size=(m, n))
        psi = bank.basis(q, *xs)
        phi = bank.output(psi)
        bank.adapt(rates, psi)
        for k, net in enumerate(alone):
            psi_k = net.basis(q, xs[k])
            np.testing.assert_allclose(psi[k], psi_k, rtol=0, atol=TOL)
            np.testing.assert_allclose(phi[k], net.output(psi_k), rtol=TOL, atol=TOL)
            net.adapt(rates[k], psi_k)
            np.testing.assert_allclose(banked[k].theta, net.theta, rtol=TOL, atol=TOL)


def test_bank_owns_the_weights_of_its_networks():
    nets = networks(3, "per_joint", 2)
    bank = FuzzyBank(nets)
    bank.theta[1, 2, 4] = 7.0
    assert nets[1].theta[2, 4] == 7.0
    nets[0].theta = np.ones((3, 25))  # assignment writes into the bank's storage
    assert np.all(bank.theta[0] == 1.0)
    bank.reset()
    assert not nets[0].theta.any() and not nets[1].theta.any()


def test_bank_refuses_networks_with_different_q_universes():
    a = A.FuzzyNetwork(2, "per_joint", A.Universe.paper(2), A.Universe.paper(2))
    wide = A.Universe.from_ranges([-1.0, -1.0], [1.0, 1.0])
    b = A.FuzzyNetwork(2, "per_joint", wide, A.Universe.paper(2))
    with pytest.raises(A.InvalidInputError, match="q universe"):
        FuzzyBank([a, b])


def test_theta_assignment_checks_shape():
    net = A.FuzzyNetwork(2, "per_joint", A.Universe.paper(2), A.Universe.paper(2))
    with pytest.raises(A.InvalidInputError, match=r"shape \(2, 25\)"):
        net.theta = np.zeros((2, 24))
