"""Controllers on a real arm are safe at every step: a bad sample raises, the state stays."""

import numpy as np
import pytest

import afbdsc_nlink as A

REF2 = A.SineReference([0.3, 0.5], 1.0)
NAN = float("nan")


def stepped(ctrl, k):
    """Step a controller k good samples along the paper's reference, starting near it."""
    for i in range(k):
        t = i * 1e-3
        r = REF2(t)
        ctrl.step(t, r.q + 0.01, r.dq, r)
    return ctrl


def snapshot(ctrl):
    return {k: np.array(v, copy=True) for k, v in vars(getattr(ctrl, "state", ctrl)).items()
            if isinstance(v, np.ndarray | int | float)}  # fmt: skip


def bad_inputs(r):
    """(label, q, dq, reference) with one thing wrong at a later step."""
    good_q, good_dq = r.q + 0.01, r.dq
    return [
        ("q-nan", np.array([NAN, 0.0]), good_dq, r, "q[0] = nan"),
        ("dq-inf", good_q, np.array([0.0, np.inf]), r, "dq[1] = inf"),
        ("q_d-nan", good_q, good_dq, (np.array([0.0, NAN]), r.dq, r.ddq), "q_d[1] = nan"),
        ("dq_d-nan", good_q, good_dq, (r.q, np.array([NAN, 0.0]), r.ddq), "dq_d[0] = nan"),
        ("ddq_d-inf", good_q, good_dq, (r.q, r.dq, np.array([-np.inf, 0.0])), "ddq_d[0]"),
        ("q-shape", np.zeros(3), good_dq, r, "q must be 2 real numbers"),
        ("dq-shape", good_q, np.zeros((2, 1)), r, "dq must be 2 real numbers"),
        ("q-strings", ["a", "b"], good_dq, r, "q must be 2 real numbers"),
        ("q-complex", np.array([1j, 0]), good_dq, r, "q must be 2 real numbers"),
        ("reference-pair", good_q, good_dq, (r.q, r.dq), "reference must be (q_d, dq_d, ddq_d)"),
        ("reference-none", good_q, good_dq, None, "reference must be (q_d, dq_d, ddq_d)"),
        ("q_d-shape", good_q, good_dq, (np.zeros(3), r.dq, r.ddq), "q_d must be 2 real numbers"),
    ]


CONTROLLERS = ["afbdsc", "bafc", "computed_torque", "pd_gravity"]
LABELS = [c[0] for c in bad_inputs(REF2(0.0))]


@pytest.mark.parametrize("name", CONTROLLERS)
@pytest.mark.parametrize("index", range(len(LABELS)), ids=LABELS)
def test_a_bad_sample_at_a_later_step_raises_and_leaves_the_state(name, index, two_link):
    ctrl = stepped(A.make_controller(name, two_link), 25)
    t = 25e-3
    label, q, dq, ref, piece = bad_inputs(REF2(t))[index]
    before = snapshot(ctrl)
    with pytest.raises(A.InvalidInputError, match=None) as info:
        ctrl.step(t, q, dq, ref)
    assert piece in str(info.value), str(info.value)
    after = snapshot(ctrl)
    assert before.keys() == after.keys()
    for key in before:
        assert np.array_equal(before[key], after[key]), key


@pytest.mark.parametrize("name", CONTROLLERS)
def test_after_a_bad_sample_the_next_good_one_gives_the_same_torque(name, two_link):
    clean = stepped(A.make_controller(name, two_link), 25)
    hit = stepped(A.make_controller(name, two_link), 25)
    r = REF2(25e-3)
    with pytest.raises(A.InvalidInputError):
        hit.step(25e-3, np.array([NAN, 0.0]), r.dq, r)
    for i in range(25, 30):
        t = i * 1e-3
        r = REF2(t)
        a = clean.step(t, r.q + 0.01, r.dq, r)
        b = hit.step(t, r.q + 0.01, r.dq, r)
        assert np.all(np.isfinite(b)) and np.array_equal(a, b)


def test_lists_and_integers_work_at_any_step(two_link):
    ctrl = stepped(A.AFBDSC(two_link), 10)
    r = REF2(10e-3)
    tau = ctrl.step(10e-3, [0, 0], [0, 0], (list(r.q), [0, 0], [0, 0]))
    assert tau.shape == (2,) and np.all(np.isfinite(tau))


def test_an_initial_state_outside_the_bound_is_bad_input_not_divergence(two_link):
    with pytest.raises(A.InvalidInputError, match="q0"):
        A.track(two_link, REF2, 0.1, q0=[2e4, 0.0])


def test_a_disturbance_that_returns_nan_is_named(two_link):
    def d(t):
        return np.array([np.nan if t > 0.02 else 0.0, 0.0])

    with pytest.raises(A.InvalidInputError, match="disturbance"):
        A.track(two_link, REF2, 0.1, disturbance=d)
