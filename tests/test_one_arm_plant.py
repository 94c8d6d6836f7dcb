"""One arm of the pool steps by its own path (τ/c, d/c made once per step): a batch row's bits."""

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.sim.batch_plant import BatchPlant
from afbdsc_nlink.sim.uncertainty import PlantDraw


@pytest.fixture(scope="module")
def panda() -> A.Robot:
    return A.load_robot("panda")


class ReusedBuffer:
    """A user's d(t) that writes every value into one array it returns each time."""

    def __init__(self, n: int) -> None:
        self.out = np.empty(n)
        self.phase = np.linspace(0.0, 1.0, n)

    def __call__(self, t: float) -> np.ndarray:
        np.sin(3.0 * t + self.phase, out=self.out)
        return self.out


FRICTION = {"viscous_friction": 0.3, "coulomb_friction": 0.2}
#: Each case's draw and the plant's keywords (made anew for every plant).
CASES = {
    "scaled, the paper's sine": ({"inertia_scale": 1.3, "disturbance": 0.5}, dict),
    "unscaled, the paper's sine": ({"disturbance": 0.7}, dict),
    "scaled, a user's sine": (
        {"inertia_scale": 0.8, "disturbance": 0.4},
        lambda: {"disturbance": A.SineDisturbance(1.5, 3.0, n=7)},
    ),
    "a d(t) reusing its buffer": (
        {"inertia_scale": 1.2, "disturbance": 0.6},
        lambda: {"disturbance": ReusedBuffer(7)},
    ),
    "friction": ({"inertia_scale": 1.1, "disturbance": 0.5, **FRICTION}, dict),
    "friction, unit amplitude": ({"inertia_scale": 1.1, "disturbance": 1.0, **FRICTION}, dict),
    "torque level": (
        {"inertia_scale": 1.4, "disturbance": 2.0},
        lambda: {"disturbance_level": "torque"},
    ),
    "torque level, unit amplitude": (
        {"inertia_scale": 0.9, "disturbance": 1.0, **FRICTION},
        lambda: {"disturbance_level": "torque"},
    ),
    "no disturbance": ({"inertia_scale": 1.3}, dict),
}


@pytest.mark.parametrize("name", list(CASES))
def test_one_arm_steps_to_the_bits_of_the_same_arm_in_a_batch(panda, name):
    fields, keywords = CASES[name]
    draw = PlantDraw(**fields)
    one = BatchPlant(panda, [draw], **keywords())
    two = BatchPlant(panda, [draw, draw], **keywords())
    assert one._accel == one._one_acceleration and two._accel == two.acceleration
    q0 = np.asarray(A.default_reference(panda)(0.0).q, dtype=float)
    one.reset(q0[None], np.zeros((1, panda.n)))
    two.reset(np.tile(q0, (2, 1)), np.zeros((2, panda.n)))
    rng = np.random.default_rng(5)
    for k in range(20):  # a new τ each step, and τ held across a step's stages
        tau = rng.uniform(-5.0, 5.0, panda.n)
        one.step(k * 1e-3, tau[None], 1e-3)
        two.step(k * 1e-3, np.tile(tau, (2, 1)), 1e-3)
        assert np.array_equal(one.x[:, 0], two.x[:, 0]), k


def test_a_torque_buffer_written_in_place_between_steps_is_read_anew(panda):
    # The loop may hand the plant one array whose values change between steps: the force of
    # a step is made from that step's values, not remembered from the array's identity.
    draw = PlantDraw(inertia_scale=1.3, disturbance=0.5)
    one, fresh = BatchPlant(panda, [draw]), BatchPlant(panda, [draw])
    q0 = np.asarray(A.default_reference(panda)(0.0).q, dtype=float)[None]
    one.reset(q0, np.zeros_like(q0))
    fresh.reset(q0, np.zeros_like(q0))
    buffer = np.empty((1, panda.n))
    for k in range(5):
        buffer[...] = k + 1.0
        one.step(k * 1e-3, buffer, 1e-3)
        fresh.step(k * 1e-3, np.full((1, panda.n), k + 1.0), 1e-3)
        assert np.array_equal(one.x, fresh.x), k
