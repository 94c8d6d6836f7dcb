"""References: exact derivatives where known, what a given q_d becomes, a warning at a jump."""

import numpy as np
import pytest

import afbdsc_nlink as A

#: Central differences with h = 1e-5 s on O(1) signals: error ~ h² f''' ≈ 1e-10, plus rounding.
TOL_FD = 1e-6


def finite_difference(ref, t, h=1e-5):
    return (ref(t + h).q - ref(t - h).q) / (2 * h), (ref(t + h).dq - ref(t - h).dq) / (2 * h)


@pytest.mark.parametrize(
    "ref",
    [
        A.SineReference([0.3, 0.5], [1.0, 2.0], [0.0, 0.3], [0.1, -0.2]),
        A.MinimumJerkReference([[0, 0], [1, -1], [0.5, 0.5]], [0.0, 1.0, 2.5]),
        A.SampledReference(np.linspace(0, 3, 61), np.sin(np.linspace(0, 3, 61))[:, None]),
    ],
)
def test_derivatives_are_consistent(ref):
    for t in (0.37, 1.3, 2.2):
        dq, ddq = finite_difference(ref, t)
        np.testing.assert_allclose(ref(t).dq, dq, atol=TOL_FD)
        np.testing.assert_allclose(ref(t).ddq, ddq, atol=TOL_FD)


def test_minimum_jerk_rests_at_waypoints():
    ref = A.MinimumJerkReference([[0.0], [1.0]], [0.0, 2.0])
    for t in (0.0, 2.0):
        assert ref(t).dq[0] == 0 and ref(t).ddq[0] == 0
    assert ref(1.0).q[0] == pytest.approx(0.5)


def test_callable_with_exact_derivatives_uses_them():
    ref = A.CallableReference(lambda t: [np.sin(t)], lambda t: [np.cos(t)], lambda t: [-np.sin(t)])
    assert ref(1.0).ddq[0] == -np.sin(1.0)


def test_callable_without_derivatives_differentiates():
    ref = A.CallableReference(lambda t: [np.sin(t), t**2])
    np.testing.assert_allclose(ref(1.0).dq, [np.cos(1.0), 2.0], atol=1e-7)
    np.testing.assert_allclose(ref(1.0).ddq, [-np.sin(1.0), 2.0], atol=1e-4)


def test_sampled_reference_rejects_nan():
    q = np.zeros((10, 2))
    q[4, 1] = np.nan
    with pytest.raises(A.InvalidInputError, match="first at sample 4, joint 1"):
        A.SampledReference(np.arange(10.0), q)


def test_reference_with_wrong_dof_refused(two_link):
    with pytest.raises(A.InvalidInputError, match="reference has 3 joints, the robot has 2"):
        A.track(two_link, A.SineReference([0.1, 0.2, 0.3]), 0.1)


def test_a_constant_two_joint_tuple_is_a_constant_reference(two_link):
    ref = A.sim.as_reference((0.1, 0.2), 2)
    assert isinstance(ref, A.SineReference)
    np.testing.assert_array_equal(ref(3.0).q, [0.1, 0.2])
    np.testing.assert_array_equal(ref(3.0).dq, [0.0, 0.0])


def test_samples_given_as_a_pair_are_still_samples():
    t = np.linspace(0, 1, 11)
    ref = A.sim.as_reference((t, np.column_stack([t, 2 * t])), 2)
    assert isinstance(ref, A.SampledReference)


def test_a_reference_that_jumps_warns_about_its_acceleration(two_link):
    import numpy as np
    import pytest

    import afbdsc_nlink as A

    def step(t):
        return np.array([0.0 if t < 0.5 else 0.1, 0.0])

    with pytest.warns(A.ReferenceAccelerationWarning, match="is q_d smooth"):
        A.track(two_link, step, 1.2, torque_limit=[1e6, 1e6])
