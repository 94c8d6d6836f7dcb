"""Every controller knows its actuators: what it returns is within ``torque_limit``."""

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.control.batch import batched
from afbdsc_nlink.model.batch import BatchDynamics

NAMES = ("afbdsc", "bafc", "computed_torque", "pd_gravity")
#: Below what each of them asks 5 cm off the two-link reference.
LIMIT = (5.0, 1.0)


def _far_sample(robot):
    ref = A.default_reference(robot)(0.0)
    ref = A.ReferenceSample(np.asarray(ref.q), np.asarray(ref.dq), np.asarray(ref.ddq))
    return ref.q + np.array([-0.05, 0.05]), ref.dq - 1.0, ref


@pytest.mark.parametrize("name", NAMES)
def test_step_returns_a_torque_within_the_limits(two_link, name):
    q, dq, ref = _far_sample(two_link)
    free = A.make_controller(name, two_link).step(0.0, q, dq, ref)
    assert np.any(np.abs(free) > LIMIT)  # the sample does ask for more
    ctrl = A.make_controller(name, two_link, torque_limit=LIMIT)
    tau = ctrl.step(0.0, q, dq, ref)
    np.testing.assert_array_equal(tau, np.clip(free, -np.array(LIMIT), LIMIT))


@pytest.mark.parametrize("name", NAMES)
def test_the_batched_form_clips_each_run_as_alone(two_link, name):
    q, dq, ref = _far_sample(two_link)
    ctrl = A.make_controller(name, two_link, torque_limit=LIMIT)
    many = batched(ctrl, BatchDynamics(two_link))
    many.reset(3)
    Q = q + np.array([[0.0, 0.0], [0.01, -0.02], [-0.3, 0.1]])
    DQ = np.repeat(dq[None], 3, axis=0)
    tau = many.torque(0.0, Q, DQ, *ref)
    for i in range(3):
        one = A.make_controller(name, two_link, torque_limit=LIMIT)
        assert np.array_equal(one.step(0.0, Q[i], DQ[i], ref), tau[i])
    assert np.all(np.abs(tau) <= LIMIT)


def test_urdf_takes_the_effort_limits(panda):
    ctrl = A.AFBDSC(panda, torque_limit="urdf")
    np.testing.assert_array_equal(ctrl.torque_limit, panda.effort_limit)
    assert not ctrl.torque_limit.flags.writeable


@pytest.mark.parametrize(
    ("value", "words"),
    [("max", "'urdf' or None"), ((5.0, -1.0), "values > 0"), ((1.0, 2.0, 3.0), "shape")],
)
def test_bad_limits_are_refused_by_name(two_link, value, words):
    for name in NAMES:
        with pytest.raises(A.InvalidInputError, match=words):
            A.make_controller(name, two_link, torque_limit=value)


def test_track_hands_its_limit_to_the_controller(two_link):
    result = A.track(two_link, None, 0.3, torque_limit=LIMIT, t_settle=0.1)
    assert result.info["torque_limit"] == list(LIMIT)
    assert np.all(np.abs(result.tau) <= LIMIT)
    assert np.max(result.metrics["saturated_fraction"]) > 0.0  # the loop still counts it


def test_a_controller_objects_limits_are_the_runs(two_link):
    ctrl = A.AFBDSC(two_link, torque_limit=LIMIT)
    result = A.track(two_link, None, 0.3, controller=ctrl, t_settle=0.1)
    assert result.info["torque_limit"] == list(LIMIT)
    assert result.saturated is not None and result.saturated.any()
