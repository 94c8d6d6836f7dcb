"""One evaluator: m networks together, and B runs together, give each one's numbers exactly."""

import copy
import pickle

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.fuzzy import adapt, bases, memberships, outputs
from afbdsc_nlink.fuzzy.basis import stacked_sets

#: The same operations in the same order: agreement to the last bit.
TOL = 0.0


def universes(n, m):
    uq = A.Universe.paper(n)
    ux = [A.Universe.from_ranges(-2 * np.ones(n), 3 * np.ones(n)), A.Universe.paper(n)]
    return uq, ux[:m]


@pytest.mark.parametrize(
    ("n", "structure", "m"),
    [(1, "coupled", 2), (2, "coupled", 1), (2, "coupled", 2), (2, "per_joint", 2),
     (7, "per_joint", 1), (7, "per_joint", 2)],
)  # fmt: skip
def test_networks_together_match_each_network(n, structure, m, rng):
    uq, ux = universes(n, m)
    alone = [A.FuzzyNetwork(n, structure, uq, u) for u in ux]
    centres_t, inv_w = stacked_sets(uq, *ux)
    theta = rng.normal(size=(m, n, alone[0].rules))
    for k, net in enumerate(alone):
        net.theta = theta[k]
    for _ in range(20):
        scale = 10 ** rng.uniform(-2, 2)  # also far outside the universe
        q = rng.normal(size=n) * scale
        xs = [rng.normal(size=n) * scale for _ in range(m)]
        rates = rng.normal(size=(m, n))
        psi = bases(memberships(np.concatenate([q, *xs]), centres_t, inv_w), n, structure)
        phi = outputs(theta, psi, structure)
        adapt(theta, rates, psi, structure)
        for k, net in enumerate(alone):
            psi_k = net.basis(q, xs[k])
            np.testing.assert_allclose(psi[k], psi_k, rtol=0, atol=TOL)
            np.testing.assert_allclose(phi[k], net.output(psi_k), rtol=0, atol=TOL)
            net.adapt(rates[k], psi_k)
            np.testing.assert_allclose(theta[k], net.theta, rtol=0, atol=TOL)


@pytest.mark.parametrize(("n", "structure"), [(2, "coupled"), (7, "per_joint")])
def test_a_batch_of_runs_matches_each_run_bit_for_bit(n, structure, rng):
    uq, ux = universes(n, 2)
    centres_t, inv_w = stacked_sets(uq, *ux)
    B = 5
    x = rng.normal(size=(B, 3 * n))
    rules = 5 ** (2 * n) if structure == "coupled" else 25
    theta = rng.normal(size=(B, 2, n, rules))
    psi = bases(memberships(x, centres_t, inv_w), n, structure)
    phi = outputs(theta, psi, structure)
    for b in range(B):
        psi_b = bases(memberships(x[b], centres_t, inv_w), n, structure)
        assert np.array_equal(psi[b], psi_b)
        assert np.array_equal(phi[b], outputs(theta[b], psi_b, structure))


def test_a_copied_controller_keeps_its_weights(two_link):
    ctrl = A.AFBDSC(two_link)
    ref = A.SineReference([0.3, 0.5], 1.0)
    for k in range(5):
        ctrl.step(k * 1e-3, np.array([0.01, 0.02]), np.array([0.1, 0.2]), ref(k * 1e-3))
    norm = ctrl.theta_norm()
    assert norm > 0
    for clone in (copy.copy(ctrl), copy.deepcopy(ctrl), pickle.loads(pickle.dumps(ctrl))):
        assert clone.theta_norm() == norm
        assert np.array_equal(clone.theta1, ctrl.theta1)


def test_theta_assignment_checks_shape():
    net = A.FuzzyNetwork(2, "per_joint", A.Universe.paper(2), A.Universe.paper(2))
    with pytest.raises(A.InvalidInputError, match=r"shape \(2, 25\)"):
        net.theta = np.zeros((2, 24))


def test_networks_with_different_set_counts_are_refused():
    three = A.Universe.from_ranges([-1.0, -1.0], [1.0, 1.0], sets=3)
    with pytest.raises(A.InvalidInputError, match="sets per input"):
        A.FuzzyNetwork(2, "per_joint", A.Universe.paper(2), three)
