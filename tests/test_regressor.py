"""The inertial-parameter regressor: Y_r θ against Pinocchio's M, C, g; the projection."""

import pickle

import numpy as np
import pinocchio as pin
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.model.regressor import (
    PSEUDO_INERTIA_FLOOR,
    Regressor,
    from_pseudo_inertia,
    project_consistent,
    pseudo_inertia,
)

#: Y_r θ against M q̈_r + C q̇_r + g, relative to the largest torque: the two sides are different
#: algorithms (three regressors against CRBA, the Coriolis matrix and the gravity), both exact,
#: so only rounding separates them (2e-16 measured; 1e-10 leaves six decades).
RELATIVE = 1e-10


def _state(robot, rng):
    q = rng.uniform(-1.5, 1.5, robot.n)
    dq, dq_r, ddq_r = rng.normal(scale=2.0, size=(3, robot.n))
    return q, dq, dq_r, ddq_r


def _slotine_li_terms(robot, q, dq, dq_r, ddq_r):
    """``M q̈_r + C(q, q̇) q̇_r + g`` from crba, computeCoriolisMatrix, computeGeneralizedGravity."""
    model, data = robot.model, robot.model.createData()
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    C = pin.computeCoriolisMatrix(model, data, q, dq)
    g = pin.computeGeneralizedGravity(model, data, q)
    return M @ ddq_r + C @ dq_r + g


@pytest.mark.parametrize("name", ["panda", "two_link"])
@pytest.mark.parametrize("seed", range(5))
def test_y_r_theta_is_m_ddq_r_plus_c_dq_r_plus_g(name, seed):
    robot = A.load_robot(name)
    regressor = Regressor(robot)
    q, dq, dq_r, ddq_r = _state(robot, np.random.default_rng(seed))
    want = _slotine_li_terms(robot, q, dq, dq_r, ddq_r)
    got = regressor.reference(q, dq, dq_r, ddq_r) @ regressor.theta
    assert np.max(np.abs(got - want)) <= RELATIVE * np.max(np.abs(want))


def test_the_regressor_at_the_reference_velocity_is_the_known_mistake(panda):
    # Y(q, q̇_r, q̈_r) θ has C(q, q̇_r) q̇_r, not C(q, q̇) q̇_r: far from the law's term.
    regressor = Regressor(panda)
    q, dq, dq_r, ddq_r = _state(panda, np.random.default_rng(7))
    want = _slotine_li_terms(panda, q, dq, dq_r, ddq_r)
    wrong = regressor.torque(q, dq_r, ddq_r) @ regressor.theta
    assert np.max(np.abs(wrong - want)) > 1e3 * RELATIVE * np.max(np.abs(want))


def test_pinocchio_coriolis_is_symmetric_in_its_two_velocities(panda, rng):
    # The identity the polarization relies on: C(q, a) b = C(q, b) a (Christoffel C).
    model, data = panda.model, panda.model.createData()
    q = rng.uniform(-1.5, 1.5, 7)
    a, b = rng.normal(size=(2, 7))
    ca = pin.computeCoriolisMatrix(model, data, q, a).copy()
    cb = pin.computeCoriolisMatrix(model, data, q, b).copy()
    assert np.max(np.abs(ca @ b - cb @ a)) <= RELATIVE * np.max(np.abs(ca @ b))


def test_theta_is_the_urdf_parameters_in_pinocchio_order(panda):
    regressor = Regressor(panda)
    assert regressor.theta.shape == (70,) and not regressor.theta.flags.writeable
    assert regressor.theta[0] == panda.model.inertias[1].mass
    assert regressor.names()[:2] == ["panda_joint1.m", "panda_joint1.mc_x"]


def test_pseudo_inertia_is_pinocchios_and_inverts(panda):
    theta = Regressor(panda).theta
    J = pseudo_inertia(theta)
    for body in range(7):
        mine = J[body]
        pins = pin.PseudoInertia.FromDynamicParameters(theta[10 * body : 10 * body + 10])
        np.testing.assert_allclose(mine, pins.toMatrix(), rtol=0, atol=1e-15)
    np.testing.assert_allclose(from_pseudo_inertia(J), theta, rtol=0, atol=1e-15)


def test_the_projection_makes_every_pseudo_inertia_positive_definite(panda, rng):
    theta = np.array(Regressor(panda).theta)
    bad = theta + rng.normal(scale=2.0, size=(20, theta.size))  # negative masses, bad inertias
    assert np.any(np.linalg.eigvalsh(pseudo_inertia(bad))[..., 0] < 0)
    J = pseudo_inertia(project_consistent(bad))
    smallest = np.linalg.eigvalsh(J)[..., 0]
    rounding = 64 * np.finfo(float).eps * np.linalg.norm(J, axis=(-2, -1))  # V Λ Vᵀ rebuilt
    assert np.all(smallest > 0) and np.all(smallest >= PSEUDO_INERTIA_FLOOR - rounding)


def test_the_projection_leaves_consistent_parameters_bit_for_bit(panda):
    theta = np.array(Regressor(panda).theta)
    assert np.array_equal(project_consistent(theta), theta)


def test_a_model_without_parameters_is_refused():
    with pytest.raises(A.InvalidInputError, match="needs a Robot on Pinocchio"):
        Regressor(A.PrintedTwoLink())


def test_the_regressor_pickles(two_link, rng):
    regressor = Regressor(two_link)
    copy = pickle.loads(pickle.dumps(regressor))
    q, dq, dq_r, ddq_r = _state(two_link, rng)
    assert np.array_equal(
        copy.reference(q, dq, dq_r, ddq_r), regressor.reference(q, dq, dq_r, ddq_r)
    )
