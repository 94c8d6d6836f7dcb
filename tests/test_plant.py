"""The uncertain plant: the paper's scaled nominal is the same arm with inertias scaled."""

import numpy as np
import pytest

import afbdsc_nlink as A

TOL = 1e-10


def test_equal_scaling_is_inertia_scaled_urdf(two_link, rng):
    scaled = A.UncertainPlant(two_link, 0.2, 0.2)
    heavy = A.UncertainPlant(two_link, true_model=two_link.perturbed(1.2))
    for _ in range(10):
        q, dq, tau = rng.normal(size=2), rng.normal(size=2), rng.normal(size=2) * 10
        np.testing.assert_allclose(scaled.acceleration(0.0, q, dq, tau),
                                   heavy.acceleration(0.0, q, dq, tau), atol=TOL)  # fmt: skip


def test_scaled_plant_satisfies_eq2(two_link, rng):
    # (1+δM) M0 q̈ + (1+δh) h0 = τ + M0 d  with δM ≠ δh.
    d = A.SineDisturbance(0.5, 2.0, n=2)
    plant = A.UncertainPlant(two_link, 0.4, 0.1, disturbance=d)
    for _ in range(10):
        t, q, dq, tau = (
            rng.uniform(0, 5),
            rng.normal(size=2),
            rng.normal(size=2),
            rng.normal(size=2),
        )
        ddq = plant.acceleration(t, q, dq, tau)
        M, h = two_link.mass_matrix(q), two_link.nonlinear_effects(q, dq)
        np.testing.assert_allclose(1.4 * M @ ddq + 1.1 * h, tau + M @ d(t), atol=TOL)


def test_torque_level_disturbance(two_link, rng):
    d = A.SineDisturbance([1.0, -2.0], 3.0)
    plant = A.UncertainPlant(two_link, disturbance=d, disturbance_level="torque")
    q, dq, tau = rng.normal(size=2), rng.normal(size=2), rng.normal(size=2)
    expected = two_link.forward_dynamics(q, dq, tau + d(0.7))
    np.testing.assert_allclose(plant.acceleration(0.7, q, dq, tau), expected, atol=TOL)


def test_printed_model_forward_inverts_inverse(rng):
    model = A.PrintedTwoLink()
    q, dq, ddq = rng.normal(size=2), rng.normal(size=2), rng.normal(size=2)
    tau = model.inverse_dynamics(q, dq, ddq)
    np.testing.assert_allclose(model.forward_dynamics(q, dq, tau), ddq, atol=TOL)


def test_plant_rejects_impossible_error(two_link):
    import pytest

    with pytest.raises(A.InvalidInputError, match="delta_m must be a finite number > -1"):
        A.UncertainPlant(two_link, -1.5)


def test_a_plant_simulated_again_after_a_divergence_has_its_arm_back(two_link):
    ref = A.default_reference(two_link)
    plant = A.UncertainPlant(two_link, 0.3, 0.3)
    with pytest.raises(A.DivergenceError):
        A.simulate(plant, A.make_controller("computed_torque", two_link, kp=1e9, kd=0.0), ref, 0.3)
    again = A.simulate(plant, A.make_controller("computed_torque", two_link), ref, 1.2)
    fresh = A.simulate(
        A.UncertainPlant(two_link, 0.3, 0.3),
        A.make_controller("computed_torque", two_link),
        ref,
        1.2,
    )
    assert again.metrics == fresh.metrics


@pytest.mark.parametrize("name", ["panda", "two_link", "z1"])
def test_arms_stacked_in_one_model_keep_their_own_bits(name, rng):
    # Panda's URDF has fixed bodies that appendModel merges again in another order, the
    # two-link arm has the paper's g = 9.8 where appendModel gives 9.81, and z1 names a joint's
    # frame as a body's: the stack keeps each arm's inertias and gravity and makes every frame
    # name its own, so each arm's q̈ is its model's to the last bit.
    import pinocchio as pin

    from afbdsc_nlink.model import Payload
    from afbdsc_nlink.model.batch import ABA_CONVENTION
    from afbdsc_nlink.sim.payload_arms import stacked_model

    robot = A.load_robot(name)
    models = [robot.perturbed(1.0, Payload(m)).model for m in (0.3, 1.7, 2.9)]
    model, data = stacked_model(models)
    assert model.nv == 3 * robot.n
    q, dq, tau = (rng.uniform(-1.0, 1.0, (3, robot.n)) for _ in range(3))
    rows = zip(models, q, dq, tau, strict=True)
    alone = [pin.aba(m, m.createData(), *x, ABA_CONVENTION) for m, *x in rows]
    stacked = pin.aba(model, data, q.ravel(), dq.ravel(), tau.ravel(), ABA_CONVENTION)
    assert np.array_equal(stacked.reshape(3, robot.n), np.array(alone))


def test_a_payload_row_of_a_batch_is_the_arm_alone(panda):
    from afbdsc_nlink.sim.batch_plant import BatchPlant
    from afbdsc_nlink.sim.uncertainty import PlantDraw

    draws = [PlantDraw(inertia_scale=1.3, payload=2.0, disturbance=0.5),
             PlantDraw(inertia_scale=1.0, payload=0.0), PlantDraw(payload=0.7)]  # fmt: skip
    batch = BatchPlant(panda, draws)
    q0 = np.tile(np.asarray(A.default_reference(panda)(0.0).q, dtype=float), (3, 1))
    batch.reset(q0, np.zeros_like(q0))
    tau = np.full((3, panda.n), 2.0)
    for k in range(5):
        batch.step(k * 1e-3, tau, 1e-3)
    for i, draw in enumerate(draws):
        one = BatchPlant(panda, [draw])
        one.reset(q0[i : i + 1], np.zeros((1, panda.n)))
        for k in range(5):
            one.step(k * 1e-3, tau[i : i + 1], 1e-3)
        assert np.array_equal(one.x[:, 0], batch.x[:, i])


def test_payload_arms_beyond_one_stack_are_stepped_in_blocks_each_with_its_own_bits(panda, rng):
    # More payload arms than one stack holds (two full blocks and one arm): every block is
    # its own stacked model, of at most STACK_ARMS arms, and every arm's q̈ is its own.
    import pinocchio as pin

    from afbdsc_nlink.model import Payload
    from afbdsc_nlink.model.batch import ABA_CONVENTION
    from afbdsc_nlink.sim.batch_plant import BatchPlant
    from afbdsc_nlink.sim.payload_arms import STACK_ARMS
    from afbdsc_nlink.sim.uncertainty import PlantDraw

    count = 2 * STACK_ARMS + 1
    masses = rng.uniform(0.1, 3.0, count)
    batch = BatchPlant(panda, [PlantDraw(payload=float(m)) for m in masses])
    stacks = batch._payload_arms.stacks
    assert stacks is not None
    assert [r.stop - r.start for r, _, _ in stacks] == [STACK_ARMS, STACK_ARMS, 1]
    assert all(model.nv <= STACK_ARMS * panda.n for _, model, _ in stacks)
    q, dq, tau = (rng.uniform(-1.0, 1.0, (count, panda.n)) for _ in range(3))
    models = [panda.perturbed(1.0, Payload(float(m))).model for m in masses]
    rows = zip(models, q, dq, tau, strict=True)
    alone = [pin.aba(m, m.createData(), *x, ABA_CONVENTION) for m, *x in rows]
    assert np.array_equal(batch.acceleration(0.0, q, dq, tau), np.array(alone))
