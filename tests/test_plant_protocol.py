"""The Plant protocol is checked by behaviour: plain attributes pass, a missing member is named."""

import numpy as np
import pytest

import afbdsc_nlink as A
from plants import EulerPlant

REF2 = A.SineReference([0.3, 0.5], 1.0)


#: The nominal arm by explicit Euler, ``n`` and ``state`` plain instance attributes.
AttributePlant = EulerPlant


class PropertyPlant(AttributePlant):
    """The same arm with ``state`` a property."""

    def __init__(self, model):
        self.model = model
        self.n = model.n
        self._x = np.zeros(2 * model.n)

    @property
    def state(self):
        return self._x

    def reset(self, q0, dq0):
        self._x = np.concatenate((q0, dq0))

    def step(self, t, tau, dt):
        n = self.n
        q, dq = self._x[:n], self._x[n:]
        ddq = self.model.forward_dynamics(q, dq, tau)
        self._x = np.concatenate((q + dt * dq, dq + dt * ddq))


class StateAtResetPlant(AttributePlant):
    """``state`` first set by ``reset``, as the loop calls it before any step."""

    def __init__(self, model):
        super().__init__(model)
        del self.state


def test_a_plain_attribute_state_runs_as_a_property_does(two_link):
    a = A.track(two_link, REF2, 0.2, plant=AttributePlant(two_link), controller="computed_torque")
    b = A.track(two_link, REF2, 0.2, plant=PropertyPlant(two_link), controller="computed_torque")
    assert np.array_equal(a.q, b.q) and np.array_equal(a.tau, b.tau)
    assert isinstance(AttributePlant(two_link), A.Plant)


def test_a_state_set_first_by_reset_is_accepted(two_link):
    res = A.track(two_link, REF2, 0.1, plant=StateAtResetPlant(two_link), controller="pd_gravity")
    assert res.q.shape == (101, 2)


def test_simulate_checks_the_plant_by_behaviour_too(two_link):
    ctrl = A.ComputedTorque(two_link)
    res = A.simulate(AttributePlant(two_link), ctrl, REF2, 0.1)
    assert res.q.shape == (101, 2)


@pytest.mark.parametrize("member", ["n", "reset", "step"])
def test_a_plant_missing_a_member_is_refused_naming_it(two_link, member):
    plant = AttributePlant(two_link)

    class Lacking:
        pass

    for name in ("n", "state", "reset", "step", "model"):
        if name != member:
            setattr(Lacking, name, getattr(plant, name))
    with pytest.raises(A.InvalidInputError, match=rf"Plant protocol.*Lacking has no {member}$"):
        A.track(two_link, REF2, 0.1, plant=Lacking())
    with pytest.raises(A.InvalidInputError, match=rf"Lacking has no {member}$"):
        A.simulate(Lacking(), A.ComputedTorque(two_link), REF2, 0.1)


def test_a_plant_without_state_is_refused_naming_it(two_link):
    class NoState(StateAtResetPlant):
        def reset(self, q0, dq0):
            pass

    with pytest.raises(A.InvalidInputError, match=r"NoState has no state after reset"):
        A.track(two_link, REF2, 0.1, plant=NoState(two_link))


def test_every_missing_member_is_named_at_once(two_link):
    class Empty:
        pass

    with pytest.raises(A.InvalidInputError, match=r"Empty has no n, reset, step, state$"):
        A.track(two_link, REF2, 0.1, plant=Empty())


def test_a_step_that_is_no_method_is_refused_naming_it(two_link):
    plant = AttributePlant(two_link)
    plant.step = 0.0
    with pytest.raises(A.InvalidInputError, match=r"EulerPlant its step is not a method"):
        A.track(two_link, REF2, 0.1, plant=plant)
