"""The fuzzy basis: non-negative, sums to one, factorised = naive rule loop, stable far out."""

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.fuzzy import PAPER_CENTRES, normalised_memberships
from oracles import rule_loop_basis

#: Products of a few O(1) floats, normalised: agreement to a few ulps.
TOL_BASIS = 1e-13


def paper_network(n, structure):
    u = A.Universe.paper(n)
    return A.FuzzyNetwork(n, structure, u, u)


def test_coupled_basis_has_625_rules_for_two_links():
    assert paper_network(2, "coupled").rules == 625


def test_per_joint_basis_has_25_rules_per_joint():
    net = paper_network(7, "per_joint")
    assert net.rules == 25 and net.theta.shape == (7, 25)


@pytest.mark.parametrize("structure", ["coupled", "per_joint"])
def test_basis_nonnegative_and_sums_to_one(structure, rng):
    net = paper_network(2, structure)
    for _ in range(50):
        psi = net.basis(rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2))
        assert np.all(psi >= 0)
        np.testing.assert_allclose(psi.sum(axis=-1), 1.0, rtol=0, atol=TOL_BASIS)


def test_coupled_basis_equals_naive_rule_loop(rng):
    net = paper_network(2, "coupled")
    for _ in range(10):
        q, x = rng.uniform(-0.6, 0.6, 2), rng.uniform(-0.6, 0.6, 2)
        naive = rule_loop_basis(np.concatenate([q, x]), net.universe)
        np.testing.assert_allclose(net.basis(q, x), naive, rtol=0, atol=TOL_BASIS)


def test_per_joint_basis_equals_naive_rule_loop_per_joint(rng):
    n = 4
    net = paper_network(n, "per_joint")
    q, x = rng.uniform(-0.6, 0.6, n), rng.uniform(-0.6, 0.6, n)
    psi = net.basis(q, x)
    for i in range(n):
        naive = rule_loop_basis(np.array([q[i], x[i]]), A.Universe.paper(2))
        np.testing.assert_allclose(psi[i], naive, rtol=0, atol=TOL_BASIS)


def test_far_outside_universe_saturates_to_edge_set():
    # exp(-((100 - π/6)/(π/24))²) underflows to 0 for every set; a naive 0/0 would be NaN.
    mu = normalised_memberships(np.array([100.0, -100.0]), A.Universe.paper(2))
    np.testing.assert_array_equal(mu[0], [0, 0, 0, 0, 1])
    np.testing.assert_array_equal(mu[1], [1, 0, 0, 0, 0])
    net = paper_network(2, "coupled")
    psi = net.basis(np.array([50.0, 0.0]), np.array([0.0, -50.0]))
    assert np.all(np.isfinite(psi)) and psi.sum() == pytest.approx(1.0)


def test_output_is_weighted_basis(rng):
    net = paper_network(3, "per_joint")
    net.theta[:] = rng.normal(size=net.theta.shape)
    psi = net.basis(rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 3))
    np.testing.assert_allclose(net.output(psi), (net.theta * psi).sum(axis=1))


def test_coupled_too_large_names_rule_count():
    with pytest.raises(A.InvalidInputError, match=r"5\^12 = 244,140,625 rules"):
        paper_network(6, "coupled")


def test_scaled_universe_spreads_sets_over_range():
    u = A.Universe.from_ranges([-2.0], [2.0])
    np.testing.assert_allclose(u.centres[0], [-2, -1, 0, 1, 2])
    np.testing.assert_allclose(u.widths, [0.5])  # half the spacing, as the paper's π/24 to π/12


def test_paper_universe_is_five_sets_with_width_pi_over_24():
    u = A.Universe.paper(1)
    np.testing.assert_allclose(u.centres[0], PAPER_CENTRES)
    np.testing.assert_allclose(u.widths, [np.pi / 24])


def test_universe_rejects_nonpositive_width():
    with pytest.raises(A.InvalidInputError, match="widths > 0"):
        A.Universe(np.zeros((1, 5)), np.array([0.0]))


def test_reference_universes_cover_the_reference(panda):
    ref = A.default_reference(panda)
    uq, udq, uddq = A.reference_universes(ref, 6.3)
    q = np.array([ref(t).q for t in np.linspace(0, 6.3, 100)])
    assert np.all(uq.centres[:, 0] < q.min(axis=0)) and np.all(uq.centres[:, -1] > q.max(axis=0))
    assert uq.inputs == udq.inputs == uddq.inputs == 7


def test_reference_universes_track_panda(panda):
    ref = A.default_reference(panda)
    settings = A.AfbdscSettings(universe=A.reference_universes(ref, 3.0))
    res = A.track(panda, ref, 3.0, settings=settings, model_error=0.2, disturbance=0.5)
    assert max(res.metrics["max_abs_error"]) < 2e-3
