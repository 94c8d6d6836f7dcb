"""References evaluated a block at a time give the numbers of one call per time."""

import math

import numpy as np
import pytest

import afbdsc_nlink as A

TIMES = np.arange(0, 1500) * 1e-3


def per_call(ref, times):
    rows = [ref(float(t)) for t in times]
    return tuple(np.array([r[k] for r in rows]) for k in range(3))


@pytest.mark.parametrize(
    "ref",
    [
        A.SineReference([0.3, 0.5], 1.0, [0.0, 0.7], [0.1, -0.2]),
        A.CallableReference(lambda t: np.stack([0.3 * np.sin(t), 0.5 * np.cos(2 * t)]), n=2),
        A.CallableReference(lambda t: [0.3 * math.sin(t), 0.5 * math.cos(2 * t)], n=2),
        A.CallableReference(lambda t: [0.3 * np.sin(t), 0.1 if np.all(t < 0.7) else 0.2], n=2),
        A.MinimumJerkReference([[0.0, 0.0], [0.5, -0.5], [0.2, 0.1]], [0.0, 0.6, 1.2]),
    ],
    ids=["sine", "numpy-function", "math-function", "branching-function", "minimum-jerk"],
)
def test_a_block_equals_one_call_per_time(ref):
    block = ref.samples(TIMES)
    for a, b in zip(block, per_call(ref, TIMES), strict=True):
        assert np.array_equal(a, b)


def test_a_numpy_function_is_evaluated_once_per_block():
    calls = []

    def q_d(t):
        calls.append(np.ndim(t))
        return np.stack([0.3 * np.sin(t), 0.5 * np.sin(t)])

    ref = A.CallableReference(q_d, n=2)
    calls.clear()
    ref.samples(TIMES)
    assert calls.count(1) == 3  # q_d(t), q_d(t + h), q_d(t − h) on the whole block


def test_a_plain_function_tracks_like_the_same_sine(two_link):
    sine = A.SineReference([0.3, 0.5], 1.0)
    plain = A.track(two_link, lambda t: [0.3 * np.sin(t), 0.5 * np.sin(t)], 1.5)
    exact = A.track(two_link, sine, 1.5)
    # Central differences (h = 1e-4 s) instead of exact derivatives: O(h²) apart.
    np.testing.assert_allclose(plain.q, exact.q, rtol=0, atol=1e-6)


def test_a_function_of_the_wrong_arity_is_named():
    with pytest.raises(A.InvalidInputError, match="q_d must be a function of one argument"):
        A.CallableReference(lambda t, u: [t, u], n=2)


def test_a_function_returning_strings_is_named():
    with pytest.raises(A.InvalidInputError, match="q_d.*real numbers"):
        A.CallableReference(lambda t: ["a", "b"], n=2)
