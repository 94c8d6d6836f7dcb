"""References give exact derivatives where they know them."""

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
