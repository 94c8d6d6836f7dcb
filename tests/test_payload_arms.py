"""Payload arms stepped by stacked ABA calls: each arm's q̈ is its own model's, to the bit."""

import numpy as np
import pinocchio as pin
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.model import Payload
from afbdsc_nlink.model.batch import ABA_CONVENTION
from afbdsc_nlink.sim.payload_arms import STACK_ARMS, PayloadArms

#: RNEA's M0 a against crba's M0 times a: the same products summed in another order, for
#: entries of order 1 (Panda's inertias, |a| <= 1).
ROUNDING = 1e-12


@pytest.fixture(scope="module")
def panda() -> A.Robot:
    return A.load_robot("panda")


def _arms(robot: A.Robot, masses: np.ndarray) -> list[pin.Model]:
    return [robot.perturbed(1.0, Payload(float(m))).model for m in masses]


def _alone(models: list[pin.Model], q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
    rows = zip(models, q, dq, tau, strict=True)
    return np.array([pin.aba(m, m.createData(), *x, ABA_CONVENTION) for m, *x in rows])


def test_blocks_of_stacked_arms_give_each_arm_its_own_bits_from_strided_inputs(panda):
    # Two full blocks and one arm; the inputs are column views of a wider array (not
    # contiguous), which the flat slices of a block must read as the arm's own rows.
    rng = np.random.default_rng(3)
    count = 2 * STACK_ARMS + 1
    models = _arms(panda, rng.uniform(0.1, 3.0, count))
    arms = PayloadArms(models, [m.createData() for m in models])
    assert arms.stacks is not None and len(arms.stacks) == 3
    wide = rng.uniform(-1.0, 1.0, (3, count, 2 * panda.n))
    q, dq, tau = (w[:, ::2] for w in wide)
    assert not q.flags.c_contiguous
    out = arms.forward_dynamics(q, dq, tau)
    assert out.shape == (count, panda.n)
    assert np.array_equal(out, _alone(models, q, dq, tau))


def test_one_payload_arm_takes_its_own_aba_call(panda):
    rng = np.random.default_rng(4)
    models = _arms(panda, np.array([1.2]))
    arms = PayloadArms(models, [models[0].createData()])
    assert arms.stacks is None and len(arms) == 1
    q, dq, tau = (rng.uniform(-1.0, 1.0, (1, panda.n)) for _ in range(3))
    assert np.array_equal(arms.forward_dynamics(q, dq, tau), _alone(models, q, dq, tau))


def test_m0_times_a_of_one_state_is_the_batched_calls_bits(panda):
    # M0(q) a of a payload arm's disturbance: one state takes pin.rnea of the weightless model,
    # a batch rneaInParallel of its pool; each state's numbers are the same.
    from afbdsc_nlink.model.batch import BatchDynamics

    rng = np.random.default_rng(6)
    dyn = BatchDynamics(panda)
    q, a = (rng.uniform(-1.0, 1.0, (9, panda.n)) for _ in range(2))
    many = dyn.mass_times(q, a)
    for i in range(9):
        one = dyn.mass_times(q[i : i + 1].copy(), a[i : i + 1].copy())
        assert one.shape == (1, panda.n)
        assert np.array_equal(one[0], many[i])
    np.testing.assert_allclose(
        many[0], panda.mass_matrix(q[0]) @ a[0], rtol=ROUNDING, atol=ROUNDING
    )
